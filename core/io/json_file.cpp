#include "cutpoint/io/json_file.h"

#include <charconv>
#include <cmath>
#include <string_view>

#include "cutpoint/io/atomic_file.h"
#include "cutpoint/io/errors.h"

namespace cutpoint {

nlohmann::json readJsonFile(const std::string& file) {
  const std::string text = readFileText(file);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file, std::string("not valid JSON: ") + e.what());
  }
}

nlohmann::json readJsonObject(const std::string& file, const std::string& what) {
  nlohmann::json j = readJsonFile(file);
  if (!j.is_object()) throw InputError(file, what + " must be a JSON object");
  return j;
}

nlohmann::json jsonNumber(float v) {
  if (!std::isfinite(v)) return nullptr;
  // to_chars without a precision gives the shortest text that reads back as
  // this float; from_chars gives the double nearest that text, which
  // nlohmann then writes in its own shortest form: the same text.
  char text[64];
  const auto written = std::to_chars(text, text + sizeof text, v);
  double d = 0;
  const auto read = std::from_chars(text, written.ptr, d);
  if (written.ec != std::errc() || read.ec != std::errc()) return static_cast<double>(v);
  return d;
}

nlohmann::json jsonNumber(double v) {
  if (!std::isfinite(v)) return nullptr;
  return v;
}

nlohmann::json jsonArray(const Eigen::Vector3f& v) {
  return nlohmann::json::array({jsonNumber(v.x()), jsonNumber(v.y()), jsonNumber(v.z())});
}

nlohmann::json jsonArray(const Eigen::Vector3d& v) {
  return nlohmann::json::array({jsonNumber(v.x()), jsonNumber(v.y()), jsonNumber(v.z())});
}

namespace {

// nlohmann's own number output (Grisu2) is shortest for most doubles but
// not all (0.02010026 comes out 0.020100259999999998); std::to_chars is
// shortest always. Everything else is written as nlohmann writes it.
void writeNumber(std::string& out, double v) {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  char text[64];
  const auto r = std::to_chars(text, text + sizeof text, v);
  const std::string_view s(text, static_cast<std::size_t>(r.ptr - text));
  out += s;
  if (s.find_first_of(".e") == std::string_view::npos) out += ".0";  // stays a float when read back
}

void write(std::string& out, const nlohmann::json& j, int indent, int depth) {
  const auto newline = [&](int level) {
    if (indent < 0) return;
    out += '\n';
    out.append(static_cast<std::size_t>(indent * level), ' ');
  };
  if (j.is_object() && !j.empty()) {
    out += '{';
    bool first = true;
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (!first) out += ',';
      first = false;
      newline(depth + 1);
      out += nlohmann::json(it.key()).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
      out += indent < 0 ? ":" : ": ";
      write(out, it.value(), indent, depth + 1);
    }
    newline(depth);
    out += '}';
  } else if (j.is_array() && !j.empty()) {
    out += '[';
    for (std::size_t i = 0; i < j.size(); ++i) {
      if (i) out += ',';
      newline(depth + 1);
      write(out, j[i], indent, depth + 1);
    }
    newline(depth);
    out += ']';
  } else if (j.is_number_float()) {
    writeNumber(out, j.get<double>());
  } else {
    out += j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  }
}

}  // namespace

std::string dumpJson(const nlohmann::json& j, int indent) {
  std::string out;
  write(out, j, indent, 0);
  return out + "\n";
}

}  // namespace cutpoint
