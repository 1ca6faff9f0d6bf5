// PCD v0.7 headers: every count checked, and the fields the cloud is made of
// picked, before the body is touched.
#include <string>

#include "cutpoint/io/errors.h"
#include "cutpoint/io/pcd_format.h"

namespace cutpoint::pcd {

namespace {

// Bounds the point size (fields x 8 bytes x COUNT 1024) so that no product
// of the header's numbers overflows.
constexpr std::size_t kMaxFields = 1024;

unsigned long long parseCount(std::string_view token, const std::string& file, const std::string& key) {
  if (token.empty() || token.find_first_not_of("0123456789") != std::string::npos || token.size() > 18)
    throw InputError(file, "header " + key + " is not a valid count: '" + std::string(token) + "'");
  return std::stoull(std::string(token));
}

}  // namespace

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

}  // namespace cutpoint::pcd
