// Screen-space placement of text labels so that no two overlap: each label
// tries spots right of, left of, above and below its anchor, then further
// out on rings around it (joined to the anchor by a leader line); a label
// with no free spot in the image is left out rather than drawn over another.
// Both backends (VTK and SVG) place the labels of Structures with
// `place_labels` through placeSceneLabels with the camera they draw with,
// so the studio, PNG and SVG agree.
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

#include "cutpoint/scene/camera.h"
#include "cutpoint/scene/scene.h"

namespace cutpoint::scene {

// Image pixels, y down (as Projection::pixel).
struct LabelBox {
  double x = 0, y = 0, w = 0, h = 0;  // top-left corner and size
  bool intersects(const LabelBox& o) const { return x < o.x + o.w && o.x < x + w && y < o.y + o.h && o.y < y + h; }
  Eigen::Vector2d center() const { return {x + w * 0.5, y + h * 0.5}; }
};

struct LabelPlacementOptions {
  double gap = 6;               // pixels between an anchor and a label next to it
  double keep_out = 9;          // pixels around every anchor no label may cover (the marker)
  double ring_step = 18;        // pixels between rings of candidate spots
  int ring_directions = 16;     // candidate spots per ring
  double margin = 2;            // pixels kept free at the image border
  double leader_distance = 14;  // a label further than this from its anchor gets a leader line
  double char_width = 0.62;     // text box estimate: character width, in font sizes (DejaVu Sans is ~0.55-0.6)
  double line_height = 1.3;     // and height, in font sizes
  double padding = 3;           // pixels of backing box around the text
};

struct PlacedLabel {
  bool shown = false;            // false: no free spot (or the anchor is behind the camera)
  LabelBox box;                  // backing box, text centred in it
  Eigen::Vector2d anchor{0, 0};  // projected anchor
  bool leader = false;           // draw a line from the anchor to the box
};

// The backing box size of `text` at `font_px`.
Eigen::Vector2d labelSize(const std::string& text, double font_px, const LabelPlacementOptions& options = {});

// Places boxes of the given sizes near their anchors, in order (earlier ones
// get the better spots), inside a width x height image.
std::vector<PlacedLabel> placeLabels(const std::vector<Eigen::Vector2d>& anchors,
                                     const std::vector<Eigen::Vector2d>& sizes, int width, int height,
                                     const LabelPlacementOptions& options = {});
// Likewise, keeping clear of `obstacles` (the legend, the caption).
std::vector<PlacedLabel> placeLabelsAvoiding(const std::vector<Eigen::Vector2d>& anchors,
                                             const std::vector<Eigen::Vector2d>& sizes,
                                             const std::vector<LabelBox>& obstacles, int width, int height,
                                             const LabelPlacementOptions& options = {});

// Every Text structure with place_labels, placed together (no box of one
// overlaps a box of another, the legend, the caption, or the outlines drawn
// on top such as the cut ring). One entry per such structure, in scene order,
// each with one PlacedLabel per text.
struct StructureLabels {
  std::string structure;
  std::vector<PlacedLabel> labels;
};
std::vector<StructureLabels> placeSceneLabels(const Scene& scene, const Camera& camera, int width, int height,
                                              const LabelPlacementOptions& options = {});

// The box of the legend (bottom left) and its rows, shared by the backends.
struct LegendLayout {
  LabelBox box;
  std::vector<LabelBox> swatches, texts;  // one per entry
  double font_px = 13;
};
LegendLayout layoutLegend(const Scene& scene, int width, int height, const LabelPlacementOptions& options = {});

}  // namespace cutpoint::scene
