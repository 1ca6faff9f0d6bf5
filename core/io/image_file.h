#pragma once
// PNG and JPEG images read and written with libpng and libjpeg directly.
// OpenCV's imgcodecs would do the same, but it loads about 140 shared
// libraries into every process (GDAL, OpenEXR, ...) and its libpng prints
// to stderr; here every problem becomes an InputError naming the file.
// Images are cv::Mat in OpenCV's channel order (B, G, R[, A]) so the rest of
// the code reads them as it read cv::imread's.

#include <opencv2/core/mat.hpp>
#include <string>

namespace cutpoint {

enum class ImageRead {
  Color,      // always 8-bit, 3 channels B, G, R: grey is spread, alpha dropped, 16-bit scaled
  Unchanged,  // the file's own channels (1 grey, 2 grey+alpha, 3 BGR, 4 BGRA) and depth (8 or 16 bit)
};

// Reads a PNG or JPEG (told apart by their first bytes, not the name).
// Throws InputError(file, reason) when the file is missing, truncated or not
// such an image.
cv::Mat readImageFile(const std::string& file, ImageRead mode);

// The same from bytes already in memory; `origin` names them in errors.
cv::Mat decodeImage(const std::string& bytes, ImageRead mode, const std::string& origin);

// PNG bytes of an 8-bit 1/3/4-channel (grey, BGR, BGRA) or 16-bit 1-channel
// image. Throws InputError(origin, ...) for any other type.
std::string encodePng(const cv::Mat& image, const std::string& origin);

}  // namespace cutpoint
