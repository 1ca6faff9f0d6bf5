// PCD v0.7 loading without PCL (ascii, binary, and binary_compressed through
// liblzf): the header (pcd_header.cpp) is checked against the bytes present
// before anything is allocated, then the body is decoded straight into the
// cloud's arrays, binary ones here and text in pcd_ascii.cpp. The fields
// docs/format.md "Clouds" allows are converted: x y z; rgb | rgba packed as
// float or uint32 bits | separate r g b; optional label; other fields are
// ignored.
#include <lzf.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "cutpoint/io/cloud_io.h"
#include "cutpoint/io/cloud_io_detail.h"
#include "cutpoint/io/errors.h"
#include "cutpoint/io/pcd_format.h"

namespace cutpoint {
namespace fs = std::filesystem;
using namespace pcd;

namespace {

// Binary bodies: `base` holds the points either interleaved (binary: point i
// at i * point_step) or one field after another (binary_compressed: field
// f's block at n * f.offset, PCL's layout). Either way a field is a start and
// a stride, and each array of the cloud is filled in one pass of its own
// (but for the common interleaved layout, all arrays in one pass).
struct Column {
  const unsigned char* start;
  std::size_t stride;
  const PcdField* field;
  const unsigned char* at(std::size_t i) const { return start + i * stride; }
  double value(std::size_t i) const { return detail::scalar(at(i), field->type, field->size); }
  bool isFloat32() const { return field->type == 'F' && field->size == 4; }
};

// Decodes a binary body a piece at a time: points [first, first + n) from
// `base`, which holds just those points (interleaved) or the whole body
// (by field). Separate float colours are scaled once all are read (finish).
class BinaryDecoder {
 public:
  BinaryDecoder(const PcdHeader& h, const PcdFields& f, Cloud& cloud) : h_(h), f_(f), cloud_(cloud) {
    if (!f.packed && separateFloatColor(f)) floats_.values.resize(3 * h.points);
  }

  void decode(const unsigned char* base, std::size_t first, std::size_t n, bool by_field) {
    auto column = [&](const PcdField* field) {
      return by_field ? Column{base + h_.points * field->offset, field->bytes(), field}
                      : Column{base + field->offset, h_.point_step, field};
    };
    Cloud& cloud = cloud_;
    const Column x = column(f_.x), y = column(f_.y), z = column(f_.z);
    if (!by_field && x.isFloat32() && y.isFloat32() && z.isFloat32() && f_.packed &&
        (!f_.label || (f_.label->type == 'U' && f_.label->size == 2))) {
      // The layout our writer, PCL's and Open3D's write: every array in one
      // pass over the buffer.
      const unsigned char* p = base;
      const std::size_t step = h_.point_step, ox = f_.x->offset, oy = f_.y->offset, oz = f_.z->offset,
                        oc = f_.packed->offset, ol = f_.label ? f_.label->offset : 0;
      Eigen::Vector3f* points = cloud.points.data() + first;
      Rgb* colors = cloud.colors.data() + first;
      std::uint16_t* labels = f_.label ? cloud.labels.data() + first : nullptr;
      for (std::size_t i = 0; i < n; ++i, p += step) {
        points[i] =
            Eigen::Vector3f(detail::load<float>(p + ox), detail::load<float>(p + oy), detail::load<float>(p + oz));
        colors[i] = unpack(detail::load<std::uint32_t>(p + oc));
        if (labels) labels[i] = detail::load<std::uint16_t>(p + ol);
      }
      return;
    }
    if (x.isFloat32() && y.isFloat32() && z.isFloat32()) {  // what every tool writes: no conversion
      for (std::size_t i = 0; i < n; ++i)
        cloud.points[first + i] =
            Eigen::Vector3f(detail::load<float>(x.at(i)), detail::load<float>(y.at(i)), detail::load<float>(z.at(i)));
    } else {
      for (std::size_t i = 0; i < n; ++i)
        cloud.points[first + i] =
            Eigen::Vector3f(detail::toFloat(x.value(i)), detail::toFloat(y.value(i)), detail::toFloat(z.value(i)));
    }
    if (f_.packed) {
      const Column c = column(f_.packed);
      for (std::size_t i = 0; i < n; ++i) cloud.colors[first + i] = unpack(detail::load<std::uint32_t>(c.at(i)));
    } else {
      const Column r = column(f_.r), g = column(f_.g), b = column(f_.b);
      if (!floats_.values.empty()) {
        for (std::size_t i = 0; i < n; ++i) floats_.set(first + i, r.value(i), g.value(i), b.value(i));
      } else {
        for (std::size_t i = 0; i < n; ++i)
          cloud.colors[first + i] = {detail::colorByte(r.value(i)), detail::colorByte(g.value(i)),
                                     detail::colorByte(b.value(i))};
      }
    }
    if (f_.label) {
      const Column l = column(f_.label);
      if (l.field->type == 'U' && l.field->size == 2) {
        for (std::size_t i = 0; i < n; ++i) cloud.labels[first + i] = detail::load<std::uint16_t>(l.at(i));
      } else {
        for (std::size_t i = 0; i < n; ++i) cloud.labels[first + i] = toLabel(l.value(i));
      }
    }
  }

  void finish() {
    if (!floats_.values.empty()) floats_.apply(cloud_);
  }

 private:
  const PcdHeader& h_;
  const PcdFields& f_;
  Cloud& cloud_;
  FloatColors floats_;
};

std::string bytesText(unsigned long long n) { return std::to_string(n) + " bytes"; }

// PCL's writers extend binary PCDs with zero bytes past the data; anything
// else there means the header and the body disagree.
bool allZero(const unsigned char* p, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i)
    if (p[i] != 0) return false;
  return true;
}

// Every size the header implies against the bytes present, before the
// cloud's arrays are allocated.
void checkBody(const detail::MappedFile& map, const PcdHeader& h, const std::string& file) {
  const std::size_t available = map.size() - h.data_offset;
  const unsigned long long need = h.points * h.point_step;
  if (h.data == "ascii") {
    // Each value takes a character and a separator at least: bounds the
    // memory a short file can make us reserve.
    unsigned long long values = 0;
    for (const auto& f : h.fields) values += static_cast<unsigned long long>(f.count);
    if (available / 2 < h.points * values)
      throw InputError(file, "truncated: the header declares " + std::to_string(h.points) + " points of " +
                                 std::to_string(values) + " values, more than " + std::to_string(available) +
                                 " bytes of text can hold");
  } else if (h.data == "binary") {
    if (available < need)
      throw InputError(file, "truncated: the header declares " + std::to_string(h.points) + " points (" +
                                 bytesText(need) + ") but only " + bytesText(available) + " of data follow");
    if (available > need && !allZero(map.data() + h.data_offset + need, available - need))
      throw InputError(file, "the binary body is " + bytesText(available) + " but the header declares " +
                                 std::to_string(h.points) + " points of " + bytesText(h.point_step) + " (" +
                                 bytesText(need) + ")");
  } else if (h.data == "binary_compressed") {
    if (available < 8) throw InputError(file, "truncated: no compressed data block");
    const unsigned char* block = map.data() + h.data_offset;
    const std::uint32_t packed = detail::load<std::uint32_t>(block);
    const std::uint32_t unpacked = detail::load<std::uint32_t>(block + 4);
    // LZF turns 3 bytes into at most 264, so a block claiming more is a lie
    // that would make us allocate gigabytes for a few bytes of file.
    if (unpacked / 88 > packed + 8ULL)
      throw InputError(file, "the compressed block of " + std::to_string(packed) + " bytes claims to unpack to " +
                                 bytesText(unpacked) + ", more than LZF can");
    if (unpacked != need)
      throw InputError(file, "the header declares " + std::to_string(h.points) + " points (" + bytesText(need) +
                                 ") but the compressed block unpacks to " + bytesText(unpacked));
    if (packed > available - 8)
      throw InputError(file, "truncated: compressed block of " + bytesText(packed) + ", only " +
                                 std::to_string(available - 8) + " present");
    if (packed < available - 8 && !allZero(block + 8 + packed, available - 8 - packed))
      throw InputError(file, "the compressed block is " + bytesText(packed) + " but " + bytesText(available - 8) +
                                 " follow the header");
  } else {
    throw InputError(file, "unknown PCD DATA encoding '" + h.data + "' (expected ascii, binary or binary_compressed)");
  }
}

void readCompressed(const detail::MappedFile& map, const PcdHeader& h, const PcdFields& f, const std::string& file,
                    Cloud& cloud) {
  // LZF reads the block once, in order: straight from the mapping.
  const unsigned char* block = map.data() + h.data_offset;
  const std::uint32_t packed = detail::load<std::uint32_t>(block);
  std::vector<unsigned char> body(h.points * h.point_step);
  const unsigned int got = lzf_decompress(block + 8, packed, body.data(), static_cast<unsigned int>(body.size()));
  if (got != body.size())
    throw InputError(file, "the compressed block is corrupt (LZF unpacked " + bytesText(got) + " of " +
                               bytesText(body.size()) + ")");
  BinaryDecoder decoder(h, f, cloud);
  decoder.decode(body.data(), 0, h.points, true);
  decoder.finish();
}

}  // namespace

Cloud loadPcd(const std::string& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw InputError(file, "no such file");
  const detail::MappedFile map(file);
  const PcdHeader header = readPcdHeader(map.view(), file);
  const PcdFields fields = pickFields(header, file);
  checkBody(map, header, file);
  Cloud cloud = emptyCloud(header, fields, file);
  if (header.data == "ascii") {
    readAsciiBody(map.view().substr(header.data_offset), header, fields, file, cloud);
    detail::checkLoadedCloud(cloud, file);
  } else if (header.data == "binary") {
    BinaryDecoder decoder(header, fields, cloud);
    detail::FiniteTally tally;
    map.forEachRecords(header.data_offset, header.points, header.point_step,
                       [&](const unsigned char* points, std::size_t first, std::size_t n) {
                         decoder.decode(points, first, n, false);
                         tally.add(cloud.points.data() + first, n);
                       });
    decoder.finish();
    detail::checkLoadedCloud(cloud, file, tally);
  } else {
    readCompressed(map, header, fields, file, cloud);
    detail::checkLoadedCloud(cloud, file);
  }
  return cloud;
}

}  // namespace cutpoint
