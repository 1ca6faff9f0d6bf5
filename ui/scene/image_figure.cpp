// The image figure of `cutpoint render --stage image`, drawn with OpenCV
// from the same overlay model the studio's image panel draws with ImGui.
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "cutpoint/scene/image_overlay.h"

namespace cutpoint::scene {

namespace {
constexpr double kReferenceWidth = 1280.0;  // marker sizes are given for this width
constexpr double kFontScale = 0.45;
constexpr int kLegendPad = 8, kLegendSwatch = 12, kScaleBarLength = 160, kScaleBarHeight = 10;

cv::Scalar bgr(const Color& c) { return cv::Scalar(c.b * 255.0, c.g * 255.0, c.r * 255.0); }

cv::Point at(const Eigen::Vector2d& p, double sx, double sy) {
  // Pixel centres are at integers in the model; at another size they scale about the pixel edges.
  return {static_cast<int>(std::lround((p.x() + 0.5) * sx - 0.5)),
          static_cast<int>(std::lround((p.y() + 0.5) * sy - 0.5))};
}

void text(cv::Mat& m, const std::string& s, cv::Point p, const Color& c, double scale) {
  cv::putText(m, s, p, cv::FONT_HERSHEY_SIMPLEX, kFontScale * scale, cv::Scalar(0, 0, 0),
              std::max(1, static_cast<int>(std::lround(3 * scale))), cv::LINE_AA);
  cv::putText(m, s, p, cv::FONT_HERSHEY_SIMPLEX, kFontScale * scale, bgr(c),
              std::max(1, static_cast<int>(std::lround(scale))), cv::LINE_AA);
}
}  // namespace

RgbBuffer renderImageFigure(const CaptureImage& image, const Trace* trace, const CaptureLabels* labels,
                            const GroundTruth* ground_truth, const ImageLayerSettings& layers,
                            const ImageFigureOptions& options) {
  const RgbBuffer base = composeImage(image, trace, layers);
  const int w = options.width > 0 ? options.width : image.width;
  const int h = options.height > 0 ? options.height : image.height;
  cv::Mat rgb(base.height, base.width, CV_8UC3, const_cast<std::uint8_t*>(base.pixels.data()));
  cv::Mat m;
  cv::cvtColor(rgb, m, cv::COLOR_RGB2BGR);
  if (w != base.width || h != base.height)
    cv::resize(m, m, cv::Size(w, h), 0, 0, w > base.width ? cv::INTER_NEAREST : cv::INTER_AREA);
  const double sx = static_cast<double>(w) / image.width, sy = static_cast<double>(h) / image.height;
  const double scale = options.marker_scale * std::max(0.5, w / kReferenceWidth);

  const ImageOverlay overlay = buildImageOverlay(image, trace, labels, ground_truth, layers);
  for (const ImagePolyline& line : overlay.lines) {
    std::vector<cv::Point> pts;
    for (const auto& p : line.pixels) pts.push_back(at(p, sx, sy));
    const int thick = std::max(1, static_cast<int>(std::lround(line.width_px * scale)));
    cv::polylines(m, pts, false, bgr(line.color), thick, cv::LINE_AA);
    if (!line.text.empty() && !pts.empty()) text(m, line.text, pts.back() + cv::Point(6, -6), line.color, scale);
  }
  // Dimmed markers first, so accepted ones are drawn over them.
  std::vector<const ImageMarker*> order;
  for (const auto& mk : overlay.markers) order.push_back(&mk);
  std::stable_sort(order.begin(), order.end(),
                   [](const ImageMarker* a, const ImageMarker* b) { return a->dimmed > b->dimmed; });
  for (const ImageMarker* mk : order) {
    const cv::Point c = at(mk->pixel, sx, sy);
    const int r = std::max(2, static_cast<int>(std::lround(mk->radius_px * scale)));
    const int thick = std::max(1, static_cast<int>(std::lround((mk->bold ? 3.0 : 1.5) * scale)));
    if (mk->cross) {
      cv::line(m, c + cv::Point(-r, -r), c + cv::Point(r, r), bgr(mk->color), thick, cv::LINE_AA);
      cv::line(m, c + cv::Point(-r, r), c + cv::Point(r, -r), bgr(mk->color), thick, cv::LINE_AA);
    } else if (mk->bold) {
      cv::circle(m, c, r + thick, cv::Scalar(255, 255, 255), thick, cv::LINE_AA);  // a halo on any colour
      cv::circle(m, c, r, bgr(mk->color), thick, cv::LINE_AA);
      cv::circle(m, c, std::max(1, r / 3), bgr(mk->color), cv::FILLED, cv::LINE_AA);
    } else {
      cv::circle(m, c, r, bgr(mk->color), thick, cv::LINE_AA);
    }
    if (!mk->text.empty()) text(m, mk->text, c + cv::Point(r + 3, -r - 2), mk->color, scale);
  }

  if (options.legend) {
    int y = kLegendPad + kLegendSwatch;
    if (layers.enabled(ImageLayer::Organs) && !image.organ_labels.empty())
      for (int k = 1; k < kOrganClasses; ++k) {
        cv::rectangle(m, cv::Rect(kLegendPad, y - kLegendSwatch, kLegendSwatch, kLegendSwatch), bgr(organColor(k)),
                      cv::FILLED);
        text(m, organName(k), cv::Point(kLegendPad + kLegendSwatch + 4, y - 1), Color{1, 1, 1}, 1.0);
        y += kLegendSwatch + 4;
      }
    if (layers.enabled(ImageLayer::Depth)) {
      const DepthRange range = depthRangeOf(image);
      y += 4;
      for (int i = 0; i < kScaleBarLength; ++i) {
        const double z = range.near_m + (range.far_m - range.near_m) * i / (kScaleBarLength - 1);
        cv::line(m, cv::Point(kLegendPad + i, y), cv::Point(kLegendPad + i, y + kScaleBarHeight),
                 bgr(depthColor(z, range)));
      }
      char lo[32], hi[32];
      std::snprintf(lo, sizeof lo, "%.2f m", range.near_m);
      std::snprintf(hi, sizeof hi, "%.2f m", range.far_m);
      text(m, lo, cv::Point(kLegendPad, y + kScaleBarHeight + 14), Color{1, 1, 1}, 1.0);
      text(m, hi, cv::Point(kLegendPad + kScaleBarLength - 40, y + kScaleBarHeight + 14), Color{1, 1, 1}, 1.0);
    }
  }

  RgbBuffer out;
  out.width = w;
  out.height = h;
  cv::Mat out_rgb;
  cv::cvtColor(m, out_rgb, cv::COLOR_BGR2RGB);
  out.pixels.assign(out_rgb.data, out_rgb.data + static_cast<std::size_t>(w) * h * 3);
  return out;
}

}  // namespace cutpoint::scene
