// PCD ascii bodies, row by row, value by value; errors name the line.
#include <charconv>
#include <cmath>
#include <string>

#include "cutpoint/io/errors.h"
#include "cutpoint/io/pcd_format.h"

namespace cutpoint::pcd {

namespace {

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

void readAsciiBody(std::string_view text, const PcdHeader& h, const PcdFields& f, const std::string& file,
                   Cloud& cloud) {
  AsciiRows rows(h, f, file, cloud);
  rows.read(text);
}

}  // namespace cutpoint::pcd
