// PNG and JPEG colour, depth and label images (core/io/image_file). What
// decodes must be a non-empty image of a type the callers handle.
#include "cutpoint/io/image_file.h"
#include "fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cutpoint;
  const std::string file = fuzz::writeInputFile(data, size, ".png");
  for (const ImageRead mode : {ImageRead::Unchanged, ImageRead::Color}) {
    cv::Mat image;
    if (!fuzz::loadsOrNamesTheFile(file, [&] { image = readImageFile(file, mode); })) continue;
    if (image.empty()) fuzz::contractBroken("an image decoded with no pixels");
    if (image.depth() != CV_8U && image.depth() != CV_16U) fuzz::contractBroken("an image decoded with an odd depth");
    if (image.channels() < 1 || image.channels() > 4) fuzz::contractBroken("an image decoded with 0 or >4 channels");
    if (mode == ImageRead::Color && image.type() != CV_8UC3) fuzz::contractBroken("Color did not give 8-bit BGR");
  }
  return 0;
}
