// PCD's header, and what the body decoders share, inside the loader
// (pcd_header.cpp, pcd_ascii.cpp, pcd_io.cpp); not part of the public API.
#pragma once
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "cutpoint/io/cloud.h"
#include "cutpoint/io/cloud_io_detail.h"

namespace cutpoint::pcd {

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

// The header at the start of `text`; throws InputError naming `file`.
PcdHeader readPcdHeader(std::string_view text, const std::string& file);

// Which fields make the cloud, checked before the body is touched.
struct PcdFields {
  const PcdField *x = nullptr, *y = nullptr, *z = nullptr;
  const PcdField* packed = nullptr;  // rgb or rgba
  const PcdField *r = nullptr, *g = nullptr, *b = nullptr;
  const PcdField* label = nullptr;
};

PcdFields pickFields(const PcdHeader& h, const std::string& file);

inline Rgb unpack(std::uint32_t bits) {
  return {static_cast<std::uint8_t>((bits >> 16) & 0xff), static_cast<std::uint8_t>((bits >> 8) & 0xff),
          static_cast<std::uint8_t>(bits & 0xff)};
}

inline std::uint16_t toLabel(double l) {
  return std::isfinite(l) && l >= 0 && l <= 65535 ? static_cast<std::uint16_t>(l) : 0;
}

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

// The cloud's arrays sized by the header, ready for a body to fill.
Cloud emptyCloud(const PcdHeader& h, const PcdFields& f, const std::string& file);
// Colour in separate r g b fields, one of them float: scaled once per file.
bool separateFloatColor(const PcdFields& f);

// An ascii body (`text`, the bytes after the DATA line) into `cloud`; errors
// name the line.
void readAsciiBody(std::string_view text, const PcdHeader& h, const PcdFields& f, const std::string& file,
                   Cloud& cloud);

}  // namespace cutpoint::pcd
