#include "cutpoint/io/image_file.h"

// clang-format off
#include <cstdio>   // jpeglib.h needs FILE and size_t declared first
#include <jpeglib.h>
#include <jerror.h>
// clang-format on
#include <png.h>

#include <csetjmp>
#include <cstring>
#include <fstream>
#include <iterator>
#include <vector>

#include "cutpoint/io/errors.h"

namespace cutpoint {
namespace {

// Both libraries report a fatal error by calling a handler that must not
// return; ours keeps the message and longjmps back to the stage that called
// the library. Each stage below is a function holding no C++ object with a
// destructor, so the jump skips nothing; buffers live in the caller.
// Far beyond any camera: a corrupt header must not make us allocate gigabytes.
constexpr unsigned kMaxImageSide = 1u << 15;
constexpr double kMaxImagePixels = double(1u << 26);

void checkSize(double width, double height, const std::string& origin) {
  if (width * height > kMaxImagePixels)
    throw InputError(origin, "the image claims " + std::to_string(static_cast<long long>(width)) + "x" +
                                 std::to_string(static_cast<long long>(height)) +
                                 " pixels, more than any capture this tool reads");
}

struct ErrorSink {
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX > 200 ? JMSG_LENGTH_MAX : 200] = "";
};

// --- PNG --------------------------------------------------------------------

struct PngSource {
  const unsigned char* data;
  std::size_t size, offset;
};

struct PngReader {
  png_structp png = nullptr;
  png_infop info = nullptr;
  ErrorSink sink;
  PngSource source{};
};

[[noreturn]] void pngError(png_structp png, png_const_charp message) {
  auto* sink = static_cast<ErrorSink*>(png_get_error_ptr(png));
  std::snprintf(sink->message, sizeof sink->message, "%s", message);
  std::longjmp(sink->jump, 1);
}

// Warnings (an odd sRGB profile, say) do not stop the read; they are the
// file's business, not the user's.
void pngWarning(png_structp, png_const_charp) {}

void pngRead(png_structp png, png_bytep out, png_size_t length) {
  auto* source = static_cast<PngSource*>(png_get_io_ptr(png));
  if (source->size - source->offset < length) png_error(png, "the file is truncated");
  std::memcpy(out, source->data + source->offset, length);
  source->offset += length;
}

struct PngShape {
  png_uint_32 width = 0, height = 0;
  int channels = 0, bit_depth = 0;
};

// Reads the header and sets the transformations: BGR order, palette and
// low-bit grey expanded, 16-bit samples in host order (or scaled to 8 bits
// for Color).
bool pngStart(PngReader& r, ImageRead mode, PngShape& shape) {
  if (setjmp(r.sink.jump)) return false;
  png_set_read_fn(r.png, &r.source, pngRead);
  png_read_info(r.png, r.info);
  const int color_type = png_get_color_type(r.png, r.info);
  if (color_type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(r.png);
  if (color_type == PNG_COLOR_TYPE_GRAY && png_get_bit_depth(r.png, r.info) < 8) png_set_expand_gray_1_2_4_to_8(r.png);
  if (png_get_valid(r.png, r.info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(r.png);
  if (mode == ImageRead::Color) {
    png_set_strip_16(r.png);
    png_set_strip_alpha(r.png);
    png_set_gray_to_rgb(r.png);
  } else if (png_get_bit_depth(r.png, r.info) == 16) {
    png_set_swap(r.png);  // PNG stores 16-bit samples big-endian
  }
  png_set_bgr(r.png);
  png_set_interlace_handling(r.png);
  png_read_update_info(r.png, r.info);
  shape.width = png_get_image_width(r.png, r.info);
  shape.height = png_get_image_height(r.png, r.info);
  shape.channels = png_get_channels(r.png, r.info);
  shape.bit_depth = png_get_bit_depth(r.png, r.info);
  return true;
}

bool pngRows(PngReader& r, png_bytepp rows) {
  if (setjmp(r.sink.jump)) return false;
  png_read_image(r.png, rows);
  png_read_end(r.png, nullptr);
  return true;
}

cv::Mat decodePng(const std::string& bytes, ImageRead mode, const std::string& origin) {
  PngReader r;
  r.source = {reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(), 0};
  r.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &r.sink, pngError, pngWarning);
  if (r.png) r.info = png_create_info_struct(r.png);
  if (!r.png || !r.info) {
    png_destroy_read_struct(&r.png, &r.info, nullptr);
    throw InputError(origin, "out of memory reading the PNG");
  }
  struct Destroy {
    PngReader& r;
    ~Destroy() { png_destroy_read_struct(&r.png, &r.info, nullptr); }
  } destroy{r};
  png_set_user_limits(r.png, kMaxImageSide, kMaxImageSide);
  PngShape shape;
  if (!pngStart(r, mode, shape)) throw InputError(origin, std::string("not a readable PNG: ") + r.sink.message);
  checkSize(shape.width, shape.height, origin);
  const int depth = shape.bit_depth == 16 ? CV_16U : CV_8U;
  cv::Mat image(static_cast<int>(shape.height), static_cast<int>(shape.width), CV_MAKETYPE(depth, shape.channels));
  std::vector<png_bytep> rows(shape.height);
  for (png_uint_32 y = 0; y < shape.height; ++y) rows[y] = image.ptr<png_byte>(static_cast<int>(y));
  if (!pngRows(r, rows.data())) throw InputError(origin, std::string("not a readable PNG: ") + r.sink.message);
  return image;
}

void pngWrite(png_structp png, png_bytep data, png_size_t length) {
  static_cast<std::string*>(png_get_io_ptr(png))->append(reinterpret_cast<const char*>(data), length);
}

void pngFlush(png_structp) {}

bool pngEncodeRows(png_structp png, png_infop info, const cv::Mat& image, int color_type, png_bytepp rows,
                   std::string* out, ErrorSink& sink) {
  if (setjmp(sink.jump)) return false;
  png_set_write_fn(png, out, pngWrite, pngFlush);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.cols), static_cast<png_uint_32>(image.rows),
               static_cast<int>(image.elemSize1() * 8), color_type, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  // zlib's fastest level: pictures and captures are written often and read
  // rarely, and level 1 is what cv::imencode used.
  png_set_compression_level(png, 1);
  png_write_info(png, info);
  if (image.channels() >= 3) png_set_bgr(png);
  if (image.depth() == CV_16U) png_set_swap(png);
  png_write_image(png, rows);
  png_write_end(png, info);
  return true;
}

// --- JPEG -------------------------------------------------------------------

struct JpegErrors {
  jpeg_error_mgr manager;  // first, so libjpeg's pointer to it is ours too
  ErrorSink sink;
  bool truncated = false;
};

[[noreturn]] void jpegError(j_common_ptr cinfo) {
  auto* errors = reinterpret_cast<JpegErrors*>(cinfo->err);
  char text[JMSG_LENGTH_MAX];
  (*cinfo->err->format_message)(cinfo, text);
  std::snprintf(errors->sink.message, sizeof errors->sink.message, "%s", text);
  std::longjmp(errors->sink.jump, 1);
}

// libjpeg only warns when the data ends early and fills the rest grey; a
// half-copied capture must not pass for a picture, so that warning counts as
// an error. Other warnings (a corrupt-but-decodable stream) are not printed.
void jpegMessage(j_common_ptr cinfo, int level) {
  if (level < 0 && cinfo->err->msg_code == JWRN_JPEG_EOF) reinterpret_cast<JpegErrors*>(cinfo->err)->truncated = true;
}

bool jpegStart(jpeg_decompress_struct& cinfo, JpegErrors& errors, const std::string& bytes, ImageRead mode) {
  if (setjmp(errors.sink.jump)) return false;
  jpeg_create_decompress(&cinfo);
  jpeg_mem_src(&cinfo, reinterpret_cast<const unsigned char*>(bytes.data()), static_cast<unsigned long>(bytes.size()));
  jpeg_read_header(&cinfo, TRUE);
  if (mode == ImageRead::Color || cinfo.num_components != 1) cinfo.out_color_space = JCS_EXT_BGR;
  jpeg_start_decompress(&cinfo);
  return true;
}

bool jpegRows(jpeg_decompress_struct& cinfo, JpegErrors& errors, cv::Mat& image) {
  if (setjmp(errors.sink.jump)) return false;
  while (cinfo.output_scanline < cinfo.output_height) {
    JSAMPROW row = image.ptr<JSAMPLE>(static_cast<int>(cinfo.output_scanline));
    jpeg_read_scanlines(&cinfo, &row, 1);
  }
  jpeg_finish_decompress(&cinfo);
  return true;
}

cv::Mat decodeJpeg(const std::string& bytes, ImageRead mode, const std::string& origin) {
  jpeg_decompress_struct cinfo{};
  JpegErrors errors;
  cinfo.err = jpeg_std_error(&errors.manager);
  errors.manager.error_exit = jpegError;
  errors.manager.emit_message = jpegMessage;
  struct Destroy {
    jpeg_decompress_struct& cinfo;
    ~Destroy() { jpeg_destroy_decompress(&cinfo); }
  } destroy{cinfo};
  if (!jpegStart(cinfo, errors, bytes, mode))
    throw InputError(origin, std::string("not a readable JPEG: ") + errors.sink.message);
  checkSize(cinfo.output_width, cinfo.output_height, origin);
  cv::Mat image(static_cast<int>(cinfo.output_height), static_cast<int>(cinfo.output_width),
                CV_8UC(cinfo.output_components));
  if (!jpegRows(cinfo, errors, image))
    throw InputError(origin, std::string("not a readable JPEG: ") + errors.sink.message);
  if (errors.truncated) throw InputError(origin, "not a readable JPEG: the file is truncated");
  return image;
}

}  // namespace

cv::Mat decodeImage(const std::string& bytes, ImageRead mode, const std::string& origin) {
  static const unsigned char kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (bytes.size() >= 8 && std::memcmp(bytes.data(), kPngSignature, 8) == 0) return decodePng(bytes, mode, origin);
  if (bytes.size() >= 3 && static_cast<unsigned char>(bytes[0]) == 0xff &&
      static_cast<unsigned char>(bytes[1]) == 0xd8 && static_cast<unsigned char>(bytes[2]) == 0xff)
    return decodeJpeg(bytes, mode, origin);
  throw InputError(origin, bytes.empty() ? "the file is empty, not a PNG or JPEG image" : "not a PNG or JPEG image");
}

cv::Mat readImageFile(const std::string& file, ImageRead mode) {
  std::ifstream in(file, std::ios::binary | std::ios::ate);
  if (!in) throw InputError(file, "cannot open the image");
  // One read of the whole file into a buffer of its size: a character
  // iterator grows the string by doubling, copying the file over again.
  const std::streamoff size = in.tellg();
  std::string bytes;
  if (size >= 0) {
    bytes.resize(static_cast<std::size_t>(size));
    in.seekg(0);
    in.read(bytes.data(), size);
    if (in.gcount() != size) throw InputError(file, "cannot read the image");
  } else {  // not seekable
    in.clear();
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  if (in.bad()) throw InputError(file, "cannot read the image");
  return decodeImage(bytes, mode, file);
}

std::string encodePng(const cv::Mat& image, const std::string& origin) {
  int color_type = -1;
  if (image.depth() == CV_8U && image.channels() == 1) color_type = PNG_COLOR_TYPE_GRAY;
  if (image.depth() == CV_8U && image.channels() == 3) color_type = PNG_COLOR_TYPE_RGB;
  if (image.depth() == CV_8U && image.channels() == 4) color_type = PNG_COLOR_TYPE_RGB_ALPHA;
  if (image.depth() == CV_16U && image.channels() == 1) color_type = PNG_COLOR_TYPE_GRAY;
  if (color_type < 0 || image.empty())
    throw InputError(origin, "cannot encode this image as PNG: it must be 8-bit grey/BGR/BGRA or 16-bit grey");
  ErrorSink sink;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &sink, pngError, pngWarning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  struct Destroy {
    png_structp& png;
    png_infop& info;
    ~Destroy() { png_destroy_write_struct(&png, &info); }
  } destroy{png, info};
  if (!png || !info) throw InputError(origin, "out of memory encoding the PNG");
  std::vector<png_bytep> rows(static_cast<std::size_t>(image.rows));
  for (int y = 0; y < image.rows; ++y)
    rows[static_cast<std::size_t>(y)] = const_cast<png_bytep>(image.ptr<png_byte>(y));
  std::string out;
  if (!pngEncodeRows(png, info, image, color_type, rows.data(), &out, sink))
    throw InputError(origin, std::string("PNG encoding failed: ") + sink.message);
  return out;
}

}  // namespace cutpoint
