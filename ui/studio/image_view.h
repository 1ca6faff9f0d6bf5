// The studio's image panel state: the capture's image model (ui/scene's
// image_overlay.h), its layers, the zoom/pan viewport and the OpenGL texture
// the composed image is uploaded to. The mapping between window and image
// pixels is plain arithmetic, so tests and scripts use it without a frame.
#pragma once
#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>

#include "cutpoint/scene/image_overlay.h"

namespace cutpoint {
struct Trace;
}

namespace cutpoint::studio {

// Where the image lies in a window rectangle: `zoom` window pixels per image
// pixel, and the image point shown at the rectangle's centre.
struct ImageViewport {
  double zoom = 1;
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  // image coordinates (pixel centres at integers)
  float x = 0, y = 0, w = 1, h = 1;                  // the window rectangle it was laid out in

  Eigen::Vector2d toImage(double wx, double wy) const {
    return {(wx - (x + w * 0.5)) / zoom + center.x(), (wy - (y + h * 0.5)) / zoom + center.y()};
  }
  Eigen::Vector2d toWindow(double ix, double iy) const {
    return {(ix - center.x()) * zoom + x + w * 0.5, (iy - center.y()) * zoom + y + h * 0.5};
  }
};

struct ImageViewSettings {
  double max_zoom = 64;  // window pixels per image pixel: single pixels are big squares
  double zoom_per_notch = 1.25;
  double pick_tolerance_px = 7;  // window pixels: a click this near a marker picks it
};

class ImageView {
 public:
  ~ImageView();
  // A new trace (or none). The image exists for organized captures only;
  // organ labels are read from beside `capture_file` (error() says why not).
  void setTrace(std::shared_ptr<const Trace> trace, const std::string& capture_file);
  bool available() const { return image_.has_value(); }
  const scene::CaptureImage* image() const { return image_ ? &*image_ : nullptr; }
  const std::string& error() const { return error_; }
  const scene::DepthRange& depthRange() const { return depth_range_; }

  scene::ImageLayerSettings& layers() { return layers_; }
  void layersChanged() { texture_dirty_ = true; }

  ImageViewport& viewport() { return viewport_; }
  const ImageViewport& viewport() const { return viewport_; }
  // Lays the viewport out in a window rectangle; the first time (or after
  // fit()) the whole image fits in it.
  void layout(float x, float y, float w, float h);
  void fit();
  void zoomAbout(double factor, double wx, double wy);  // keeps the image point under (wx, wy) there
  void setZoom(double zoom, const Eigen::Vector2d& center);
  void pan(double dx_window, double dy_window);
  const ImageViewSettings& settings() const { return settings_; }

  // The GL texture of the composed image, uploaded again when layers changed.
  unsigned texture();

 private:
  std::shared_ptr<const Trace> trace_;
  std::optional<scene::CaptureImage> image_;
  std::string error_;
  scene::DepthRange depth_range_;
  scene::ImageLayerSettings layers_;
  ImageViewport viewport_;
  ImageViewSettings settings_;
  bool fit_pending_ = true;
  bool fitted_ = false;  // the zoom is the fit, not the user's
  bool texture_dirty_ = true;
  unsigned texture_ = 0;
};

}  // namespace cutpoint::studio
