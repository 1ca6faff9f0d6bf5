// PNG in and out, and the figure sheet (tiles with caption strips).
#include <algorithm>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "cutpoint/io/atomic_file.h"
#include "cutpoint/io/errors.h"
#include "cutpoint/io/image_file.h"
#include "cutpoint/render/offscreen.h"

namespace cutpoint::scene {

namespace {
std::uint8_t byte(float v) { return static_cast<std::uint8_t>(std::clamp(v, 0.f, 1.f) * 255.f + 0.5f); }

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}
bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}
}  // namespace

bool isVectorFile(const std::string& file) {
  const std::string f = lower(file);
  return endsWith(f, ".svg") || endsWith(f, ".pdf") || endsWith(f, ".eps") || endsWith(f, ".ps");
}

void writePng(const Image& image, const std::string& file) {
  if (image.empty()) throw InputError(file, "nothing to write: the image is empty");
  cv::Mat rgb(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  writeFileAtomic(file, encodePng(bgr, file));
}

Image readPng(const std::string& file) {
  const cv::Mat bgr = readImageFile(file, ImageRead::Color);
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  Image image;
  image.width = rgb.cols;
  image.height = rgb.rows;
  image.rgb.assign(rgb.data, rgb.data + rgb.total() * 3);
  return image;
}

Image tileImages(const std::vector<Image>& tiles, const std::vector<std::string>& captions,
                 const SheetOptions& options) {
  if (tiles.empty()) return {};
  const int columns = std::max(1, std::min<int>(options.columns, static_cast<int>(tiles.size())));
  const int rows = (static_cast<int>(tiles.size()) + columns - 1) / columns;
  int tw = 0, th = 0;
  for (const Image& t : tiles) {
    tw = std::max(tw, t.width);
    th = std::max(th, t.height);
  }
  const int cell_h = th + options.caption_height;
  Image sheet;
  sheet.width = columns * tw + (columns + 1) * options.gap;
  sheet.height = rows * cell_h + (rows + 1) * options.gap;
  cv::Mat out(sheet.height, sheet.width, CV_8UC3,
              cv::Scalar(byte(options.background.r), byte(options.background.g), byte(options.background.b)));
  const double lum = 0.299 * options.background.r + 0.587 * options.background.g + 0.114 * options.background.b;
  const cv::Scalar ink = lum > 0.5 ? cv::Scalar(0, 0, 0) : cv::Scalar(255, 255, 255);
  for (std::size_t i = 0; i < tiles.size(); ++i) {
    const int col = static_cast<int>(i) % columns, row = static_cast<int>(i) / columns;
    const int x = options.gap + col * (tw + options.gap), y = options.gap + row * (cell_h + options.gap);
    const Image& t = tiles[i];
    if (!t.empty()) {
      cv::Mat src(t.height, t.width, CV_8UC3, const_cast<std::uint8_t*>(t.rgb.data()));
      src.copyTo(out(cv::Rect(x, y, t.width, t.height)));
    }
    if (options.caption_height > 0 && i < captions.size()) {
      const double scale = options.caption_height / 40.0;
      int baseline = 0;
      const cv::Size size = cv::getTextSize(captions[i], cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline);
      cv::putText(out, captions[i], cv::Point(x + std::max(0, (tw - size.width) / 2), y + th + size.height + 4),
                  cv::FONT_HERSHEY_SIMPLEX, scale, ink, 1, cv::LINE_AA);
    }
  }
  sheet.rgb.assign(out.data, out.data + out.total() * 3);
  return sheet;
}

}  // namespace cutpoint::scene
