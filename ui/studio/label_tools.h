// The labelling tools' geometry, free of ImGui so tests can
// call it: snapping a cursor to the cloud point under it, the points a brush
// or a rectangle covers, and a label started from a detection.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "cutpoint/io/cloud.h"
#include "cutpoint/labels/annotation.h"
#include "cutpoint/pipeline/trace.h"
#include "cutpoint/scene/camera.h"

namespace cutpoint::studio {

enum class LabelTool { None, FruitTop, Centerline, Width, CuttingPoint, Brush, Rectangle };
const char* labelToolName(LabelTool tool);

struct ViewGeometry {
  scene::Camera camera;
  int width = 0, height = 0;  // view pixels
};

struct SnapSettings {
  double tolerance_px = 8;  // farther from the cursor than this: no point
  double tie_px = 1.5;      // points this close to the best are "under the cursor" too;
                            // of those the nearest to the camera wins
};

// The cloud point under view pixel (px, py): nearest to the cursor, and of
// those about as near, the one in front. nullopt if none within tolerance.
std::optional<LabelPoint> snapToCloud(const Cloud& cloud, const ViewGeometry& view, double px, double py,
                                      const SnapSettings& settings = {});

// What you see is what you select: a point counts only if no other point
// drawn over its pixel is nearer than it by more than the tolerance.
struct VisibilitySettings {
  int splat_px = 3;                  // a point hides what lies behind it this many pixels around, so
                                     // a zoomed-in surface still hides the background through its gaps
  double depth_tolerance_m = 0.005;  // plus depth_tolerance_rel * depth
  double depth_tolerance_rel = 0.01;
};

// Indices of visible finite points whose projection lies within `radius_px`
// of (px, py) (brush), or inside the rectangle (x0, y0)-(x1, y1).
std::vector<std::uint32_t> pointsInCircle(const Cloud& cloud, const ViewGeometry& view, double px, double py,
                                          double radius_px, const VisibilitySettings& visibility = {});
std::vector<std::uint32_t> pointsInRectangle(const Cloud& cloud, const ViewGeometry& view, double x0, double y0,
                                             double x1, double y1, const VisibilitySettings& visibility = {});

// A labelled target from what the core found for trace target `t`: its fruit
// top, the kept path's node centres from the fruit side to the stem as the
// centreline, the chosen node's width across the width axis, the cutting
// point; every point snapped to its nearest cloud point. The user corrects it.
LabelledTarget labelFromDetection(const Trace& trace, int t);

// The nearest cloud point to `p` (index and position); brute force.
LabelPoint nearestCloudPoint(const Cloud& cloud, const Eigen::Vector3d& p);

}  // namespace cutpoint::studio
