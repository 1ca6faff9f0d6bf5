// PCD v0.7 loading, header and body, without PCL: the file is mapped and
// decoded straight into the cloud's arrays (ascii, binary, and
// binary_compressed through liblzf). Every count in the header is checked
// against the bytes present before anything is allocated, and then the
// fields docs/format.md "Clouds" allows are converted: x y z; rgb | rgba packed as float or
// uint32 bits | separate r g b; optional label; other fields are ignored.
#include <lzf.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "cutpoint/io/cloud_io.h"
#include "cutpoint/io/cloud_io_detail.h"
#include "cutpoint/io/errors.h"

namespace cutpoint {
namespace fs = std::filesystem;

namespace {

struct PcdField {
  std::string name;
  int size = 4;
  char type = 'F';
  int count = 1;
  std::size_t offset = 0;  // bytes from the start of a point (binary) or of the field's block (compressed)
  std::size_t bytes() const { return static_cast<std::size_t>(size) * count; }
};

struct PcdHeader {
  std::vector<PcdField> fields;
  unsigned long long width = 0, height = 0, points = 0;
  std::string data;
  std::size_t data_offset = 0;   // first byte after the DATA line
  std::size_t header_lines = 0;  // the DATA line's number; text rows follow it
  std::size_t point_step = 0;
  const PcdField* find(const char* name) const {
    for (const auto& f : fields)
      if (f.name == name) return &f;
    return nullptr;
  }
};

// Bounds the point size (fields x 8 bytes x COUNT 1024) so that no product
// of the header's numbers overflows.
constexpr std::size_t kMaxFields = 1024;

unsigned long long parseCount(std::string_view token, const std::string& file, const std::string& key) {
  if (token.empty() || token.find_first_not_of("0123456789") != std::string::npos || token.size() > 18)
    throw InputError(file, "header " + key + " is not a valid count: '" + std::string(token) + "'");
  return std::stoull(std::string(token));
}

PcdHeader readPcdHeader(std::string_view text, const std::string& file) {
  PcdHeader h;
  std::vector<std::string> names;
  std::vector<int> sizes, counts;
  std::vector<char> types;
  bool has_points = false, have_data = false;
  detail::LineReader lines{text};
  std::string_view line;
  for (int n = 0; n < 64 && lines.next(line);) {
    ++n;
    if (detail::isBlank(line) || line[0] == '#') continue;
    std::size_t pos = 0;
    const std::string key(detail::nextToken(line, pos));
    std::vector<std::string_view> values;
    for (std::string_view v = detail::nextToken(line, pos); !v.empty(); v = detail::nextToken(line, pos))
      values.push_back(v);
    if (key == "VERSION" || key == "VIEWPOINT") continue;
    if (key == "FIELDS") {
      for (auto v : values) names.emplace_back(v);
    } else if (key == "SIZE") {
      for (auto v : values) sizes.push_back(static_cast<int>(parseCount(v, file, key)));
    } else if (key == "TYPE") {
      for (auto v : values) types.push_back(v.size() == 1 ? v[0] : '?');
    } else if (key == "COUNT") {
      for (auto v : values) counts.push_back(static_cast<int>(parseCount(v, file, key)));
    } else if (key == "WIDTH" && values.size() == 1) {
      h.width = parseCount(values[0], file, key);
    } else if (key == "HEIGHT" && values.size() == 1) {
      h.height = parseCount(values[0], file, key);
    } else if (key == "POINTS" && values.size() == 1) {
      h.points = parseCount(values[0], file, key);
      has_points = true;
    } else if (key == "DATA" && values.size() == 1) {
      h.data = std::string(values[0]);
      have_data = true;
      break;
    } else {
      throw InputError(file, "not a PCD file (unexpected header line '" + std::string(line.substr(0, 40)) + "')");
    }
  }
  if (!have_data) throw InputError(file, "not a PCD file (no DATA line in the header)");
  h.data_offset = lines.pos;
  h.header_lines = lines.line_number;
  if (names.empty()) throw InputError(file, "PCD header has no FIELDS");
  if (names.size() > kMaxFields)
    throw InputError(file, "PCD header declares " + std::to_string(names.size()) + " fields, more than " +
                               std::to_string(kMaxFields));
  if (counts.empty()) counts.assign(names.size(), 1);
  if (sizes.size() != names.size() || types.size() != names.size() || counts.size() != names.size())
    throw InputError(file, "PCD header FIELDS, SIZE, TYPE and COUNT disagree in length");
  for (std::size_t i = 0; i < names.size(); ++i) {
    const int s = sizes[i];
    const char t = types[i];
    if ((t != 'I' && t != 'U' && t != 'F') || (s != 1 && s != 2 && s != 4 && s != 8) || (t == 'F' && s < 4) ||
        counts[i] < 1 || counts[i] > 1024)
      throw InputError(file, "PCD field '" + names[i] + "' has an invalid SIZE/TYPE/COUNT");
    PcdField f;
    f.name = names[i];
    f.size = s;
    f.type = t;
    f.count = counts[i];
    f.offset = h.point_step;
    h.point_step += f.bytes();
    h.fields.push_back(f);
  }
  if (h.height == 0) h.height = 1;
  if (h.width > detail::kMaxPoints || h.height > detail::kMaxPoints || h.width * h.height > detail::kMaxPoints)
    throw InputError(
        file, "PCD header claims an absurd size (" + std::to_string(h.width) + " x " + std::to_string(h.height) + ")");
  if (!has_points) h.points = h.width * h.height;
  if (h.points != h.width * h.height)
    throw InputError(file, "PCD header POINTS " + std::to_string(h.points) + " != WIDTH x HEIGHT " +
                               std::to_string(h.width * h.height));
  if (h.points == 0) throw InputError(file, "has zero valid points (the header declares no points)");
  return h;
}

// Which fields make the cloud, checked before the body is touched.
struct PcdFields {
  const PcdField *x = nullptr, *y = nullptr, *z = nullptr;
  const PcdField* packed = nullptr;  // rgb or rgba
  const PcdField *r = nullptr, *g = nullptr, *b = nullptr;
  const PcdField* label = nullptr;
};

PcdFields pickFields(const PcdHeader& h, const std::string& file) {
  PcdFields f;
  f.x = h.find("x"), f.y = h.find("y"), f.z = h.find("z");
  if (!f.x || !f.y || !f.z) throw InputError(file, "no x y z fields");
  f.packed = h.find("rgb");
  if (!f.packed) f.packed = h.find("rgba");
  f.r = h.find("r"), f.g = h.find("g"), f.b = h.find("b");
  if (!f.packed && !(f.r && f.g && f.b))
    throw InputError(file, "no colour (need an rgb or rgba field, or r g b fields)");
  if (f.packed && f.packed->size != 4) throw InputError(file, "packed colour field must be 4 bytes (float or uint32)");
  f.label = h.find("label");
  return f;
}

Rgb unpack(std::uint32_t bits) {
  return {static_cast<std::uint8_t>((bits >> 16) & 0xff), static_cast<std::uint8_t>((bits >> 8) & 0xff),
          static_cast<std::uint8_t>(bits & 0xff)};
}

std::uint16_t toLabel(double l) { return std::isfinite(l) && l >= 0 && l <= 65535 ? static_cast<std::uint16_t>(l) : 0; }

// Separate float r g b channels are kept until the whole file is read, so
// the 0..1 or 0..255 scale is decided once for the file.
struct FloatColors {
  std::vector<float> values;  // 3 per point
  double max_value = -std::numeric_limits<double>::infinity();
  void set(std::size_t i, double r, double g, double b) {
    values[3 * i] = static_cast<float>(r);
    values[3 * i + 1] = static_cast<float>(g);
    values[3 * i + 2] = static_cast<float>(b);
    for (const double v : {r, g, b})
      if (std::isfinite(v)) max_value = std::max(max_value, v);
  }
  void apply(Cloud& cloud) const {
    const double scale = detail::floatColorScale(max_value);
    for (std::size_t i = 0; i < cloud.size(); ++i)
      cloud.colors[i] = {detail::colorByte(values[3 * i] * scale), detail::colorByte(values[3 * i + 1] * scale),
                         detail::colorByte(values[3 * i + 2] * scale)};
  }
};

Cloud emptyCloud(const PcdHeader& h, const PcdFields& f, const std::string& file) {
  Cloud cloud;
  cloud.source = file;
  cloud.width = static_cast<int>(h.width);
  cloud.height = static_cast<int>(h.height);
  cloud.points.resize(h.points);
  cloud.colors.resize(h.points);
  if (f.label) cloud.labels.resize(h.points);
  return cloud;
}

bool separateFloatColor(const PcdFields& f) {
  return !f.packed && (f.r->type == 'F' || f.g->type == 'F' || f.b->type == 'F');
}

// Binary bodies: `base` holds the points either interleaved (binary: point i
// at i * point_step) or one field after another (binary_compressed: field
// f's block at n * f.offset, PCL's layout). Either way a field is a start and
// a stride, and each array of the cloud is filled in one pass of its own.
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
  const std::uint32_t packed = detail::load<std::uint32_t>(map.data() + h.data_offset);
  std::vector<unsigned char> block(packed);
  map.read(h.data_offset + 8, packed, block.data());
  std::vector<unsigned char> body(h.points * h.point_step);
  const unsigned int got = lzf_decompress(block.data(), packed, body.data(), static_cast<unsigned int>(body.size()));
  if (got != body.size())
    throw InputError(file, "the compressed block is corrupt (LZF unpacked " + bytesText(got) + " of " +
                               bytesText(body.size()) + ")");
  BinaryDecoder decoder(h, f, cloud);
  decoder.decode(body.data(), 0, h.points, true);
  decoder.finish();
}

// One ascii row, value by value, into the cloud; errors name the line.
class AsciiRows {
 public:
  AsciiRows(const PcdHeader& h, const PcdFields& f, const std::string& file, Cloud& cloud)
      : h_(h), f_(f), file_(file), cloud_(cloud) {
    for (const auto& field : h.fields) values_ += static_cast<std::size_t>(field.count);
    row_.resize(values_);
    float_color_ = separateFloatColor(f);
    if (float_color_) floats_.values.resize(3 * h.points);
  }

  void read(std::string_view text) {
    detail::LineReader lines{text};
    lines.line_number = h_.header_lines;
    std::size_t rows = 0;
    std::string_view line;
    while (lines.next(line)) {
      if (detail::isBlank(line)) continue;
      if (rows == h_.points)
        throw InputError(file_, "line " + std::to_string(lines.line_number) + ": more data rows than the header's " +
                                    std::to_string(h_.points) + " POINTS");
      row(line, lines.line_number, rows++);
    }
    if (rows < h_.points)
      throw InputError(file_, "truncated: the header declares " + std::to_string(h_.points) + " points but only " +
                                  std::to_string(rows) + " data lines follow");
    if (float_color_) floats_.apply(cloud_);
    if (!packed_as_integer_.empty())
      detail::warn(file_, "field '" + f_.packed->name + "' is declared TYPE F but holds integer text (" +
                              detail::quoted(packed_as_integer_) +
                              "); read as packed 0xAARRGGBB integers, which is what that text means");
  }

 private:
  [[noreturn]] void fail(std::size_t line, const std::string& problem) const {
    throw InputError(file_, "line " + std::to_string(line) + ": " + problem);
  }

  void row(std::string_view line, std::size_t line_number, std::size_t i) {
    std::size_t pos = 0, k = 0;
    std::uint32_t packed_bits = 0;
    for (const auto& field : h_.fields) {
      for (int c = 0; c < field.count; ++c, ++k) {
        const std::string_view token = detail::nextToken(line, pos);
        if (token.empty())
          fail(line_number, std::to_string(k) + " values, but the header's fields need " + std::to_string(values_));
        if (&field == f_.packed && c == 0) {
          packed_bits = packedColor(token, field, line_number);
          continue;
        }
        if (!detail::parseNumber(token, row_[k]))
          fail(line_number, "value " + std::to_string(k + 1) + " " + detail::quoted(token) + " of field '" +
                                field.name + "' is not a number");
      }
    }
    if (!detail::nextToken(line, pos).empty()) {
      std::size_t extra = 1;
      while (!detail::nextToken(line, pos).empty()) ++extra;
      fail(line_number,
           std::to_string(values_ + extra) + " values, but the header's fields need " + std::to_string(values_));
    }
    auto v = [&](const PcdField* field) { return row_[valueIndex(field)]; };
    cloud_.points[i] = Eigen::Vector3f(detail::toFloat(v(f_.x)), detail::toFloat(v(f_.y)), detail::toFloat(v(f_.z)));
    if (f_.packed)
      cloud_.colors[i] = unpack(packed_bits);
    else if (float_color_)
      floats_.set(i, v(f_.r), v(f_.g), v(f_.b));
    else
      cloud_.colors[i] = {detail::colorByte(v(f_.r)), detail::colorByte(v(f_.g)), detail::colorByte(v(f_.b))};
    if (f_.label) cloud_.labels[i] = toLabel(v(f_.label));
  }

  std::size_t valueIndex(const PcdField* field) const {
    std::size_t k = 0;
    for (const auto& f : h_.fields) {
      if (&f == field) return k;
      k += static_cast<std::size_t>(f.count);
    }
    return 0;
  }

  // A packed colour as text: TYPE U/I hold the integer; TYPE F holds the
  // float whose bits are the colour, except that integer text in a TYPE F
  // field ("4278190080", as some writers print it) is the integer itself.
  std::uint32_t packedColor(std::string_view token, const PcdField& field, std::size_t line_number) {
    const bool integer_text = detail::isIntegerText(token);
    if (field.type != 'F' || integer_text) {
      double v = 0;
      if (!detail::parseNumber(token, v) || v != std::floor(v) || v < -2147483648.0 || v > 4294967295.0)
        fail(line_number,
             "colour " + detail::quoted(token) + " of field '" + field.name + "' is not a packed 32-bit integer");
      if (field.type == 'F' && v != 0 && packed_as_integer_.empty()) packed_as_integer_ = std::string(token);
      return v < 0 ? static_cast<std::uint32_t>(static_cast<std::int32_t>(v)) : static_cast<std::uint32_t>(v);
    }
    float f = 0;
    const auto r = std::from_chars(token.data(), token.data() + token.size(), f);
    if (r.ptr != token.data() + token.size() || r.ec != std::errc())
      fail(line_number, "colour " + detail::quoted(token) + " of field '" + field.name + "' is not a number");
    std::uint32_t bits;
    std::memcpy(&bits, &f, 4);
    return bits;
  }

  const PcdHeader& h_;
  const PcdFields& f_;
  const std::string& file_;
  Cloud& cloud_;
  std::size_t values_ = 0;
  std::vector<double> row_;
  bool float_color_ = false;
  FloatColors floats_;
  std::string packed_as_integer_;  // first such token, for the warning
};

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
    AsciiRows rows(header, fields, file, cloud);
    rows.read(map.view().substr(header.data_offset));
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
