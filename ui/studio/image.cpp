#include "cutpoint/studio/image.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "cutpoint/io/atomic_file.h"
#include "cutpoint/io/errors.h"
#include "cutpoint/io/image_file.h"

namespace cutpoint::studio {

RgbImage fromGlRgba(int width, int height, const std::vector<std::uint8_t>& rgba) {
  RgbImage image;
  image.width = width;
  image.height = height;
  image.pixels.resize(static_cast<std::size_t>(width) * height * 3);
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* src = rgba.data() + static_cast<std::size_t>(height - 1 - y) * width * 4;
    std::uint8_t* dst = image.pixels.data() + static_cast<std::size_t>(y) * width * 3;
    for (int x = 0; x < width; ++x) {
      dst[3 * x] = src[4 * x];
      dst[3 * x + 1] = src[4 * x + 1];
      dst[3 * x + 2] = src[4 * x + 2];
    }
  }
  return image;
}

void savePng(const RgbImage& image, const std::string& file) {
  if (image.empty()) throw InputError(file, "nothing to save: the image is empty");
  const cv::Mat rgb(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.pixels.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  writeFileAtomic(file, encodePng(bgr, file));
}

}  // namespace cutpoint::studio
