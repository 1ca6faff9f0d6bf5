#include "cutpoint/studio/image_view.h"

#include <GL/gl.h>

#include <algorithm>

#include "cutpoint/pipeline/trace.h"

namespace cutpoint::studio {

ImageView::~ImageView() {
  if (texture_) glDeleteTextures(1, &texture_);
}

void ImageView::setTrace(std::shared_ptr<const Trace> trace, const std::string& capture_file) {
  const bool same_cloud = trace_ && trace && trace_->cloud == trace->cloud && image_;
  trace_ = std::move(trace);
  texture_dirty_ = true;
  if (same_cloud) return;  // a re-run: the image, its labels and the viewport stay
  image_.reset();
  error_.clear();
  fit_pending_ = true;
  if (!trace_ || !trace_->cloud) return;
  image_ = scene::captureImageOf(trace_->cloud);
  if (!image_) {
    error_ = "no image: the capture is an unorganized cloud";
    return;
  }
  depth_range_ = scene::depthRangeOf(*image_);
  try {
    if (const std::string organs = scene::organLabelsFileFor(capture_file); !organs.empty())
      scene::loadOrganLabels(*image_, organs);
  } catch (const std::exception& e) {
    error_ = e.what();  // the image still shows, without organ labels
  }
}

void ImageView::layout(float x, float y, float w, float h) {
  // A fitted image stays fitted when the panel changes size (layout switch, window resize).
  if (fitted_ && (std::max(1.f, w) != viewport_.w || std::max(1.f, h) != viewport_.h)) fit_pending_ = true;
  viewport_.x = x;
  viewport_.y = y;
  viewport_.w = std::max(1.f, w);
  viewport_.h = std::max(1.f, h);
  if (fit_pending_ && image_) fit();
}

void ImageView::fit() {
  if (!image_) return;
  viewport_.zoom =
      std::min(viewport_.w / static_cast<float>(image_->width), viewport_.h / static_cast<float>(image_->height));
  viewport_.center = Eigen::Vector2d(image_->width * 0.5 - 0.5, image_->height * 0.5 - 0.5);
  fit_pending_ = false;
  fitted_ = true;
}

void ImageView::setZoom(double zoom, const Eigen::Vector2d& center) {
  viewport_.zoom = std::clamp(zoom, 1e-3, settings_.max_zoom);
  viewport_.center = center;
  fit_pending_ = fitted_ = false;
}

void ImageView::zoomAbout(double factor, double wx, double wy) {
  if (!image_) return;
  const Eigen::Vector2d before = viewport_.toImage(wx, wy);
  const double min_zoom =
      0.5 * std::min(viewport_.w / static_cast<float>(image_->width), viewport_.h / static_cast<float>(image_->height));
  viewport_.zoom = std::clamp(viewport_.zoom * factor, min_zoom, settings_.max_zoom);
  const Eigen::Vector2d after = viewport_.toImage(wx, wy);
  viewport_.center += before - after;
  fit_pending_ = fitted_ = false;
}

void ImageView::pan(double dx_window, double dy_window) {
  viewport_.center -= Eigen::Vector2d(dx_window, dy_window) / viewport_.zoom;
  fit_pending_ = fitted_ = false;
}

unsigned ImageView::texture() {
  if (!image_) return 0;
  if (!texture_dirty_ && texture_) return texture_;
  const scene::RgbBuffer rgb = scene::composeImage(*image_, trace_.get(), layers_);
  if (!texture_) glGenTextures(1, &texture_);
  glBindTexture(GL_TEXTURE_2D, texture_);
  // Nearest when magnified: zoomed in, every image pixel is a crisp square.
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB, rgb.width, rgb.height, 0, GL_RGB, GL_UNSIGNED_BYTE, rgb.pixels.data());
  glBindTexture(GL_TEXTURE_2D, 0);
  texture_dirty_ = false;
  return texture_;
}

}  // namespace cutpoint::studio
