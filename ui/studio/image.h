// An 8-bit RGB image, rows top to bottom, and its PNG output.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace cutpoint::studio {

struct RgbImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;  // width * height * 3, row 0 at the top

  bool empty() const { return width <= 0 || height <= 0; }
  std::array<std::uint8_t, 3> at(int x, int y) const {
    const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 3;
    return {pixels[i], pixels[i + 1], pixels[i + 2]};
  }
};

// Bottom-up RGBA rows (glReadPixels) to a top-down RGB image.
RgbImage fromGlRgba(int width, int height, const std::vector<std::uint8_t>& rgba);
// Writes atomically; throws InputError naming `file`.
void savePng(const RgbImage& image, const std::string& file);

}  // namespace cutpoint::studio
