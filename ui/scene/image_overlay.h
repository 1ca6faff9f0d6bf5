// The 2D image of a capture and what the pipeline found, projected onto it:
// a plain model (no GUI, no VTK) shared by the studio's image panel and
// `cutpoint render --stage image`, so both show the same pixels and markers.
//
// Any organized capture has an image: an RGB-D pair (one cloud point per
// pixel, NaN where there was no depth) or an organized PCD/PLY. The pinhole
// intrinsics are fitted to the organized cloud itself (exact for RGB-D pairs,
// which were back-projected through them), so the model needs no file.
#pragma once
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cutpoint/io/cloud.h"
#include "cutpoint/labels/annotation.h"
#include "cutpoint/scene/scene.h"

namespace cutpoint {
struct Trace;
struct GroundTruth;
}  // namespace cutpoint

namespace cutpoint::scene {

struct Pinhole {
  double fx = 0, fy = 0, cx = 0, cy = 0;
};

// Least-squares fit of u = fx * x / z + cx, v = fy * y / z + cy over the
// finite points of an organized cloud; nullopt if it is not organized or
// has too few points to fit.
std::optional<Pinhole> fitPinhole(const Cloud& cloud);

// Organ label classes of a `label.png` (docs/format.md "RGB-D pairs"): 0 none, 1 stem,
// 2 fruit, 3 leaf, 4 flower.
inline constexpr int kOrganClasses = 5;
const char* organName(int label);
Color organColor(int label);

struct CaptureImage {
  std::shared_ptr<const Cloud> cloud;  // organized: point y * width + x is pixel (x, y)
  int width = 0, height = 0;
  Pinhole k;
  std::vector<std::uint8_t> organ_labels;  // width * height, or empty
  std::string organ_labels_file;           // where they came from

  bool contains(int x, int y) const { return x >= 0 && y >= 0 && x < width && y < height; }
  std::size_t index(int x, int y) const { return static_cast<std::size_t>(y) * width + x; }
  bool hasDepth(int x, int y) const;
  // Pixel (x right, y down; pixel centres at integers) of a camera-frame point.
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p) const;
  // The camera-frame point seen at pixel (x, y) at depth z.
  Eigen::Vector3d backProject(double x, double y, double z) const;
  // The pixel of cloud point `index`.
  Eigen::Vector2i pixelOf(std::size_t index) const {
    return {static_cast<int>(index % width), static_cast<int>(index / width)};
  }
};

// nullopt for an unorganized cloud (no image).
std::optional<CaptureImage> captureImageOf(std::shared_ptr<const Cloud> cloud);

// The organ label image of a capture file, if one lies beside it: the
// manifest's "label" key, else `<stem>.label.png`, else `label.png` in the
// capture's folder. Empty when there is none; InputError naming the file if
// it is there but unreadable or of another size than the capture.
std::string organLabelsFileFor(const std::string& capture_file);
void loadOrganLabels(CaptureImage& image, const std::string& file);

// --- Points from pixels (labelling on the image) ---------------------------------
struct ImageDepthSettings {
  int search_radius_px =
      16;  // a pixel without depth looks this far for the nearest valid one (real frames: 20-27 % have depth)
  double foreground_band_m = 0.03;  // along a drawn line: depths within this of the nearest count
};

// The 3D point a click at pixel (x, y) stands for: the cloud point of that
// pixel when it has depth; else the pixel back-projected at the depth of the
// nearest pixel with depth within the search radius, marked estimated
// (index -1). nullopt outside the image or with no depth near.
std::optional<LabelPoint> pointAtPixel(const CaptureImage& image, double x, double y,
                                       const ImageDepthSettings& settings = {});

// The foreground depth along the segment a-b: the pixels on it with depth,
// nearest first; the median of those within foreground_band_m of the
// nearest. A thin peduncle is in front of what it is seen against, so its
// edges' pixels often carry the background's depth: both ends of a width
// drawn across it take this one depth. nullopt when no pixel on it has depth.
std::optional<double> foregroundDepthAlong(const CaptureImage& image, const Eigen::Vector2d& a,
                                           const Eigen::Vector2d& b, const ImageDepthSettings& settings = {});

// Both ends of a width pair drawn on the image, at the segment's foreground
// depth (no pixel on it with depth: the nearest pixel with depth to its
// middle, within the search radius); an end is marked estimated when its own pixel's depth was not that
// depth (within the band), and snapped to its cloud point otherwise.
std::optional<std::pair<LabelPoint, LabelPoint>> widthOnImage(const CaptureImage& image, const Eigen::Vector2d& a,
                                                              const Eigen::Vector2d& b,
                                                              const ImageDepthSettings& settings = {});

// A point clicked at `at`, continuing a line from `from` (a centreline): its
// own depth if it has one, else the nearest valid depth along from-at, else
// its neighbours' (estimated).
std::optional<LabelPoint> pointOnLine(const CaptureImage& image, const Eigen::Vector2d& from, const Eigen::Vector2d& at,
                                      const ImageDepthSettings& settings = {});

// Cloud points (indices, with depth) under a brush circle or in a rectangle.
std::vector<std::uint32_t> pixelsInCircle(const CaptureImage& image, double x, double y, double radius);
std::vector<std::uint32_t> pixelsInRectangle(const CaptureImage& image, double x0, double y0, double x1, double y1);

// --- Layers ----------------------------------------------------------------------------
enum class ImageLayer : std::uint8_t {
  Color,
  Depth,
  Organs,     // label.png
  SvmMask,    // the SVM's tomato class per pixel (its sparse voxel's label)
  Clusters,   // tomato clusters, one colour each
  Expanded,   // each target's expanded dense voxels
  FruitTops,  // markers
  DagNodes,   // the chosen direction's node centres, coloured by role
  KeptPath,   // the kept path's node centres as a polyline
  CuttingPoints,
  Labels,       // the capture's labels
  GroundTruth,  // a ground truth (docs/format.md), if any
};
inline constexpr int kImageLayerCount = 12;
const char* imageLayerName(ImageLayer layer);  // "colour", "depth", ... (script and --with names)
std::optional<ImageLayer> imageLayerFromName(const std::string& name);
bool isPixelLayer(ImageLayer layer);  // drawn as a full image (Colour .. Expanded)

struct ImageLayerSettings {
  std::array<bool, kImageLayerCount> on{};
  std::array<float, kImageLayerCount> opacity{};
  // The colour layer with each channel's levels stretched (its 1st..99th
  // percentile over the image to 0..255): a greenhouse frame is soft and
  // dark, and a thin stalk against leaves stands out only then.
  bool stretch_color = false;
  ImageLayerSettings();  // colour, fruit tops, cutting points and labels on; all opaque but the masks
  bool& enabled(ImageLayer l) { return on[static_cast<int>(l)]; }
  bool enabled(ImageLayer l) const { return on[static_cast<int>(l)]; }
  float& alpha(ImageLayer l) { return opacity[static_cast<int>(l)]; }
  float alpha(ImageLayer l) const { return opacity[static_cast<int>(l)]; }
};

struct DepthRange {
  double near_m = 0, far_m = 1;  // the colour map's ends (2nd and 98th percentile of valid depth)
};
DepthRange depthRangeOf(const CaptureImage& image);
Color depthColor(double z, const DepthRange& range);  // turbo-like: near blue .. far red

// Per channel (r, g, b), the 8-bit levels mapped to 0 and 255 by the stretch.
struct ColorLevels {
  std::array<std::uint8_t, 3> low{0, 0, 0}, high{255, 255, 255};
};
ColorLevels colorLevelsOf(const CaptureImage& image);

// RGB, 8 bit, rows top to bottom.
struct RgbBuffer {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;  // width * height * 3
  std::array<std::uint8_t, 3> at(int x, int y) const {
    const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 3;
    return {pixels[i], pixels[i + 1], pixels[i + 2]};
  }
};

// The pixel layers that are on, blended in order over black with their
// opacities. `trace` may be null (colour, depth and organs only).
RgbBuffer composeImage(const CaptureImage& image, const Trace* trace, const ImageLayerSettings& layers);

// --- Markers and lines (drawn over the image, crisp at any zoom) -----------------
struct ImageMarker {
  ImageLayer layer = ImageLayer::CuttingPoints;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  Color color;
  float radius_px = 4.f;
  bool bold = false;    // accepted cutting points
  bool dimmed = false;  // rejected targets
  bool cross = false;   // drawn as an X (ground truth cuts), else a ring
  std::string text;     // drawn beside it ("T3")
  std::string tooltip;  // on hover (a rejected target's reason)
  PickId pick;          // what it stands for in the trace
};
struct ImagePolyline {
  ImageLayer layer = ImageLayer::KeptPath;
  std::vector<Eigen::Vector2d> pixels;
  Color color;
  float width_px = 2.f;
  std::string text;
};
struct ImageOverlay {
  std::vector<ImageMarker> markers;
  std::vector<ImagePolyline> lines;
};

// The marker layers that are on, from the trace (may be null), the labels and
// a ground truth (either may be null).
ImageOverlay buildImageOverlay(const CaptureImage& image, const Trace* trace, const CaptureLabels* labels,
                               const GroundTruth* ground_truth, const ImageLayerSettings& layers);

// The marker nearest pixel (x, y) within `tolerance_px` (image pixels), or -1.
int markerAt(const ImageOverlay& overlay, double x, double y, double tolerance_px);

// What a click on the image selects: the marker under it, else the cloud
// point of the pixel (PickKind::Point) if it has depth.
PickId pickOnImage(const CaptureImage& image, const ImageOverlay& overlay, double x, double y, double tolerance_px);

// What the image shows under the cursor, for the hover read-out.
struct PixelInfo {
  int x = 0, y = 0;
  Rgb color{0, 0, 0};
  std::optional<double> depth_m;
  int organ = -1;  // -1: no label image
  std::optional<Eigen::Vector3d> point;
};
std::optional<PixelInfo> pixelInfo(const CaptureImage& image, double x, double y);

}  // namespace cutpoint::scene

namespace cutpoint::scene {

// `cutpoint render --stage image`: the composed image at `width` x `height`
// (0: the capture's native size), the overlay drawn over it (markers and
// their ids, lines, lengths), with OpenCV. Accepted cutting points are bold,
// rejected fruit tops dimmed.
struct ImageFigureOptions {
  int width = 0, height = 0;
  float marker_scale = 1.f;  // markers and text grow with it (1 at 1280 px wide)
  bool legend = true;        // organ legend / depth scale bar when those layers are on
};
RgbBuffer renderImageFigure(const CaptureImage& image, const Trace* trace, const CaptureLabels* labels,
                            const GroundTruth* ground_truth, const ImageLayerSettings& layers,
                            const ImageFigureOptions& options = {});

}  // namespace cutpoint::scene
