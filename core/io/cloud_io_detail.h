// Shared between the loader files; not part of the public API.
#pragma once
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "cutpoint/io/cloud.h"

namespace cutpoint::detail {
// Finite points, and whether any coordinate is infinite, counted a piece of
// the cloud at a time: a binary loader counts each piece while it is still
// in cache, instead of a pass of its own over the whole cloud.
struct FiniteTally {
  std::size_t finite = 0;
  bool infinite = false;
  void add(const Eigen::Vector3f* points, std::size_t n);
};
// Throws if a loaded cloud has infinite coordinates or no finite point;
// sets its finite_count. The first form tallies the whole cloud.
void checkLoadedCloud(Cloud& cloud, const std::string& file);
void checkLoadedCloud(Cloud& cloud, const std::string& file, const FiniteTally& tally);
// A double coordinate as float: beyond float range it becomes +-inf (which
// checkLoadedCloud rejects) instead of the undefined behaviour of a cast.
inline float toFloat(double v) {
  constexpr float inf = std::numeric_limits<float>::infinity();
  if (std::abs(v) > std::numeric_limits<float>::max()) return v > 0 ? inf : -inf;
  return static_cast<float>(v);  // NaN stays NaN
}
// Largest point count a header may claim (a 16k x 16k organized cloud).
constexpr unsigned long long kMaxPoints = 16384ULL * 16384ULL;

// A whole file mapped read-only, for headers and text bodies, which the
// loaders parse straight from it. Binary bodies are read instead with pread,
// a buffer of whole records at a time, and decoded from that buffer into the
// cloud's arrays: reading a page-cache file through a mapping cost 5x a copy
// into a cache-sized buffer on our VMs (1.1 against 0.2 ms for 3.8 MB, the
// mapping's page-table work), and the buffer is never a second copy of the
// file. Throws InputError naming the file.
class MappedFile {
 public:
  explicit MappedFile(const std::string& file);
  ~MappedFile();
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  const unsigned char* data() const { return data_; }
  std::size_t size() const { return size_; }
  std::string_view view() const { return {reinterpret_cast<const char*>(data_), size_}; }

  // `length` bytes from `offset` into `out`; throws if the file is shorter.
  void read(std::size_t offset, std::size_t length, unsigned char* out) const;
  // `count` records of `step` bytes from `offset`, handed on a buffer at a
  // time: fn(records, index of the first, how many).
  template <class Fn>
  void forEachRecords(std::size_t offset, std::size_t count, std::size_t step, Fn&& fn) const {
    const std::size_t per_buffer = std::max<std::size_t>(1, kReadBufferBytes / step);
    std::vector<unsigned char> buffer(std::min(count, per_buffer) * step);
    for (std::size_t first = 0; first < count; first += per_buffer) {
      const std::size_t n = std::min(per_buffer, count - first);
      read(offset + first * step, n * step, buffer.data());
      fn(static_cast<const unsigned char*>(buffer.data()), first, n);
    }
  }

 private:
  // Small enough to stay in a core's L2 between the read and the decode.
  static constexpr std::size_t kReadBufferBytes = 256 * 1024;
  std::string file_;
  int fd_ = -1;
  const unsigned char* data_ = nullptr;
  std::size_t size_ = 0;
};

// Sends a warning about `file` to the handler set by setLoadWarningHandler.
void warn(const std::string& file, const std::string& message);

template <class T>
inline T load(const unsigned char* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// One little-endian scalar of `size` bytes; `type` is 'F' float, 'I'
// signed, 'U' unsigned (PCD's letters; PLY's kinds map onto them).
inline double scalar(const unsigned char* p, char type, int size) {
  switch (type) {
    case 'F':
      return size == 4 ? double(load<float>(p)) : load<double>(p);
    case 'I':
      return size == 1   ? double(load<std::int8_t>(p))
             : size == 2 ? double(load<std::int16_t>(p))
             : size == 4 ? double(load<std::int32_t>(p))
                         : double(load<std::int64_t>(p));
    default:
      return size == 1   ? double(load<std::uint8_t>(p))
             : size == 2 ? double(load<std::uint16_t>(p))
             : size == 4 ? double(load<std::uint32_t>(p))
                         : double(load<std::uint64_t>(p));
  }
}

// A text token as a number: the whole token must be one (no trailing
// letters); "nan" and "inf" are numbers; beyond double range gives +-inf.
inline bool parseNumber(std::string_view token, double& out) {
  const char* b = token.data();
  const char* e = b + token.size();
  if (b != e && *b == '+') {
    ++b;
    if (b != e && (*b == '-' || *b == '+')) return false;
  }
  if (b == e) return false;
  const auto r = std::from_chars(b, e, out);
  if (r.ptr != e) return false;
  if (r.ec == std::errc::result_out_of_range) {
    out = std::strtod(std::string(b, e).c_str(), nullptr);  // +-HUGE_VAL or 0, as the text says
    return true;
  }
  return r.ec == std::errc();
}

// True when the token is a plain non-negative integer ("4278190080").
inline bool isIntegerText(std::string_view token) {
  if (!token.empty() && token[0] == '+') token.remove_prefix(1);
  return !token.empty() && token.size() <= 20 && token.find_first_not_of("0123456789") == std::string_view::npos;
}

// Float colour channels follow one rule per file, decided over all its
// values: if none exceeds 1.0 the file is on a 0..1 scale, else on 0..255.
// Deciding per value would read (200, 1, 30) as (200, 255, 30).
inline double floatColorScale(double max_value) { return max_value <= 1.0 ? 255.0 : 1.0; }

inline std::uint8_t colorByte(double v) {
  if (!std::isfinite(v)) return 0;
  return static_cast<std::uint8_t>(std::clamp(std::lround(std::clamp(v, -1.0, 512.0)), 0L, 255L));
}

// Splits text into lines; tracks 1-based line numbers for messages.
struct LineReader {
  std::string_view text;
  std::size_t pos = 0;
  std::size_t line_number = 0;  // of the line last returned
  bool next(std::string_view& line) {
    if (pos >= text.size()) return false;
    const std::size_t end = text.find('\n', pos);
    const std::size_t stop = end == std::string_view::npos ? text.size() : end;
    line = text.substr(pos, stop - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos = end == std::string_view::npos ? text.size() : end + 1;
    ++line_number;
    return true;
  }
};

// Next whitespace-separated token of `line` from `pos`; empty at the end.
inline std::string_view nextToken(std::string_view line, std::size_t& pos) {
  while (pos < line.size() && (line[pos] == ' ' || line[pos] == '\t' || line[pos] == '\r')) ++pos;
  const std::size_t start = pos;
  while (pos < line.size() && line[pos] != ' ' && line[pos] != '\t' && line[pos] != '\r') ++pos;
  return line.substr(start, pos - start);
}

inline bool isBlank(std::string_view line) { return line.find_first_not_of(" \t\r") == std::string_view::npos; }

// "'banana'" for a message, cut short when long.
inline std::string quoted(std::string_view token) {
  return "'" + std::string(token.substr(0, 40)) + (token.size() > 40 ? "...'" : "'");
}

}  // namespace cutpoint::detail
