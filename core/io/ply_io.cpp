// PLY 1.0 loading (ascii and binary_little_endian) from the mapped file:
// vertex x y z (any scalar type) and red green blue (uchar, or float on a
// 0..1 or 0..255 scale decided once per file); other properties and
// elements are skipped. Every count is checked against the bytes actually
// present, and a binary body must be exactly as long as the header says.
#include <cmath>
#include <cstring>
#include <filesystem>

#include "cutpoint/io/cloud_io.h"
#include "cutpoint/io/cloud_io_detail.h"
#include "cutpoint/io/errors.h"

namespace cutpoint {
namespace fs = std::filesystem;

namespace {

struct PlyProperty {
  std::string name;
  int size = 0;     // bytes of the value (or of the list's items)
  char type = 'F';  // 'I' signed, 'U' unsigned, 'F' float (as PCD spells them)
  bool is_list = false;
  int count_size = 0;
};
struct PlyElement {
  std::string name;
  unsigned long long count = 0;
  std::vector<PlyProperty> props;
  bool hasList() const {
    for (const auto& p : props)
      if (p.is_list) return true;
    return false;
  }
  unsigned long long fixedSize() const {
    unsigned long long s = 0;
    for (const auto& p : props) s += static_cast<unsigned long long>(p.size);
    return s;
  }
};

bool typeOf(std::string_view t, int& size, char& type) {
  static const struct {
    const char* name;
    int size;
    char type;
  } table[] = {{"char", 1, 'I'},  {"int8", 1, 'I'},    {"uchar", 1, 'U'},  {"uint8", 1, 'U'},
               {"short", 2, 'I'}, {"int16", 2, 'I'},   {"ushort", 2, 'U'}, {"uint16", 2, 'U'},
               {"int", 4, 'I'},   {"int32", 4, 'I'},   {"uint", 4, 'U'},   {"uint32", 4, 'U'},
               {"float", 4, 'F'}, {"float32", 4, 'F'}, {"double", 8, 'F'}, {"float64", 8, 'F'}};
  for (const auto& e : table)
    if (t == e.name) {
      size = e.size;
      type = e.type;
      return true;
    }
  return false;
}

struct PlyHeader {
  bool binary = false;
  std::vector<PlyElement> elements;
  std::size_t body_offset = 0;
  std::size_t header_lines = 0;  // the end_header line's number
};

PlyHeader readPlyHeader(std::string_view text, const std::string& file) {
  detail::LineReader lines{text};
  std::string_view line;
  if (!lines.next(line) || line != "ply") throw InputError(file, "not a PLY file (no 'ply' magic)");
  PlyHeader h;
  bool have_format = false, have_end = false;
  for (int n = 0; n < 1000 && lines.next(line); ++n) {
    std::size_t pos = 0;
    const std::string_view key = detail::nextToken(line, pos);
    if (key == "format") {
      const std::string_view fmt = detail::nextToken(line, pos);
      if (fmt == "ascii")
        h.binary = false;
      else if (fmt == "binary_little_endian")
        h.binary = true;
      else
        throw InputError(file,
                         "PLY format '" + std::string(fmt) + "' is not supported (ascii or binary_little_endian)");
      have_format = true;
    } else if (key == "element") {
      PlyElement e;
      e.name = std::string(detail::nextToken(line, pos));
      const std::string_view count = detail::nextToken(line, pos);
      if (count.empty() || count.find_first_not_of("0123456789") != std::string::npos || count.size() > 18)
        throw InputError(file, "PLY element '" + e.name + "' has an invalid count");
      e.count = std::stoull(std::string(count));
      if (e.count > detail::kMaxPoints) throw InputError(file, "PLY element '" + e.name + "' claims an absurd count");
      h.elements.push_back(e);
    } else if (key == "property") {
      if (h.elements.empty()) throw InputError(file, "PLY property before any element");
      PlyProperty p;
      const std::string_view type = detail::nextToken(line, pos);
      if (type == "list") {
        const std::string_view count_type = detail::nextToken(line, pos), item_type = detail::nextToken(line, pos);
        p.name = std::string(detail::nextToken(line, pos));
        char ck;
        if (!typeOf(count_type, p.count_size, ck) || ck == 'F' || !typeOf(item_type, p.size, p.type))
          throw InputError(file, "PLY list property '" + p.name + "' has an unknown type");
        p.is_list = true;
      } else {
        p.name = std::string(detail::nextToken(line, pos));
        if (!typeOf(type, p.size, p.type))
          throw InputError(file, "PLY property '" + p.name + "' has unknown type '" + std::string(type) + "'");
      }
      h.elements.back().props.push_back(p);
    } else if (key == "end_header") {
      have_end = true;
      break;
    } else if (key != "comment" && key != "obj_info" && !key.empty()) {
      throw InputError(file, "PLY header has an unexpected line '" + std::string(line.substr(0, 40)) + "'");
    }
  }
  if (!have_format || !have_end) throw InputError(file, "PLY header is incomplete (no format or end_header)");
  h.body_offset = lines.pos;
  h.header_lines = lines.line_number;
  return h;
}

// Binary elements other than the vertices, skipped by arithmetic on the
// mapped bytes, each step checked against the end of the file.
std::size_t skipBinary(const detail::MappedFile& map, std::size_t pos, const PlyElement& element,
                       const std::string& file) {
  auto truncated = [&] { return InputError(file, "truncated in element '" + element.name + "'"); };
  const std::size_t size = map.size();
  if (!element.hasList()) {
    const unsigned long long fixed = element.fixedSize();
    if (pos > size || (fixed > 0 && (size - pos) / fixed < element.count)) throw truncated();
    return pos + static_cast<std::size_t>(fixed * element.count);
  }
  for (unsigned long long k = 0; k < element.count; ++k) {
    for (const auto& p : element.props) {
      std::size_t bytes = static_cast<std::size_t>(p.size);
      if (p.is_list) {
        if (size - pos < static_cast<std::size_t>(p.count_size)) throw truncated();
        const double items = detail::scalar(map.data() + pos, 'U', p.count_size);
        pos += static_cast<std::size_t>(p.count_size);
        bytes = static_cast<std::size_t>(items) * static_cast<std::size_t>(p.size);
      }
      if (size - pos < bytes) throw truncated();
      pos += bytes;
    }
  }
  return pos;
}

struct VertexLayout {
  int x = -1, y = -1, z = -1, r = -1, g = -1, b = -1, label = -1;
  std::vector<std::size_t> offsets;
  std::size_t size = 0;
  bool float_color = false;
};

VertexLayout vertexLayout(const PlyElement& vertex, const std::string& file) {
  VertexLayout v;
  for (int i = 0; i < static_cast<int>(vertex.props.size()); ++i) {
    const auto& p = vertex.props[i];
    if (p.is_list) throw InputError(file, "PLY vertex list properties are not supported");
    v.offsets.push_back(v.size);
    v.size += static_cast<std::size_t>(p.size);
    if (p.name == "x")
      v.x = i;
    else if (p.name == "y")
      v.y = i;
    else if (p.name == "z")
      v.z = i;
    else if (p.name == "red" || p.name == "r")
      v.r = i;
    else if (p.name == "green" || p.name == "g")
      v.g = i;
    else if (p.name == "blue" || p.name == "b")
      v.b = i;
    else if (p.name == "label")
      v.label = i;
  }
  if (v.x < 0 || v.y < 0 || v.z < 0) throw InputError(file, "PLY vertices have no x y z properties");
  if (v.r < 0 || v.g < 0 || v.b < 0) throw InputError(file, "no colour (PLY vertices need red green blue properties)");
  v.float_color = vertex.props[v.r].type == 'F' || vertex.props[v.g].type == 'F' || vertex.props[v.b].type == 'F';
  return v;
}

// Writes one vertex's values into the cloud; float colours wait in
// `floats` until the file's scale is known.
struct VertexSink {
  const VertexLayout& layout;
  Cloud& cloud;
  std::vector<float> floats;
  double max_color = -std::numeric_limits<double>::infinity();

  void put(std::size_t i, const double* values) {
    cloud.points[i] = Eigen::Vector3f(detail::toFloat(values[layout.x]), detail::toFloat(values[layout.y]),
                                      detail::toFloat(values[layout.z]));
    const double r = values[layout.r], g = values[layout.g], b = values[layout.b];
    if (layout.float_color)
      putColor(i, r, g, b);
    else
      cloud.colors[i] = {detail::colorByte(r), detail::colorByte(g), detail::colorByte(b)};
    if (layout.label >= 0) putLabel(i, values[layout.label]);
  }
  void putColor(std::size_t i, double r, double g, double b) {  // float colours only
    floats[3 * i] = static_cast<float>(r);
    floats[3 * i + 1] = static_cast<float>(g);
    floats[3 * i + 2] = static_cast<float>(b);
    for (const double c : {r, g, b})
      if (std::isfinite(c)) max_color = std::max(max_color, c);
  }
  void putLabel(std::size_t i, double l) {
    cloud.labels[i] = std::isfinite(l) ? static_cast<std::uint16_t>(std::clamp(l, 0.0, 65535.0)) : 0;
  }
  void finish() {
    if (!layout.float_color) return;
    const double scale = detail::floatColorScale(max_color);
    for (std::size_t i = 0; i < cloud.size(); ++i)
      cloud.colors[i] = {detail::colorByte(floats[3 * i] * scale), detail::colorByte(floats[3 * i + 1] * scale),
                         detail::colorByte(floats[3 * i + 2] * scale)};
  }
};

// Binary vertices [first, first + n), held in `records`, one pass per array
// of the cloud; the layouts every tool writes (float x y z, uchar colours)
// are copied without conversion.
void decodeBinaryVertices(const unsigned char* records, std::size_t first, std::size_t n, const PlyElement& vertex,
                          const VertexLayout& layout, VertexSink& sink) {
  Cloud& cloud = sink.cloud;
  const std::size_t step = layout.size;
  auto at = [&](int k, std::size_t i) { return records + i * step + layout.offsets[k]; };
  auto value = [&](int k, std::size_t i) {
    return detail::scalar(at(k, i), vertex.props[k].type, vertex.props[k].size);
  };
  auto is = [&](int k, char type, int size) { return vertex.props[k].type == type && vertex.props[k].size == size; };
  if (is(layout.x, 'F', 4) && is(layout.y, 'F', 4) && is(layout.z, 'F', 4)) {
    for (std::size_t i = 0; i < n; ++i)
      cloud.points[first + i] =
          Eigen::Vector3f(detail::load<float>(at(layout.x, i)), detail::load<float>(at(layout.y, i)),
                          detail::load<float>(at(layout.z, i)));
  } else {
    for (std::size_t i = 0; i < n; ++i)
      cloud.points[first + i] =
          Eigen::Vector3f(detail::toFloat(value(layout.x, i)), detail::toFloat(value(layout.y, i)),
                          detail::toFloat(value(layout.z, i)));
  }
  if (is(layout.r, 'U', 1) && is(layout.g, 'U', 1) && is(layout.b, 'U', 1)) {
    for (std::size_t i = 0; i < n; ++i)
      cloud.colors[first + i] = {*at(layout.r, i), *at(layout.g, i), *at(layout.b, i)};
  } else if (layout.float_color) {
    for (std::size_t i = 0; i < n; ++i)
      sink.putColor(first + i, value(layout.r, i), value(layout.g, i), value(layout.b, i));
  } else {
    for (std::size_t i = 0; i < n; ++i)
      cloud.colors[first + i] = {detail::colorByte(value(layout.r, i)), detail::colorByte(value(layout.g, i)),
                                 detail::colorByte(value(layout.b, i))};
  }
  if (layout.label >= 0)
    for (std::size_t i = 0; i < n; ++i) sink.putLabel(first + i, value(layout.label, i));
}

}  // namespace

Cloud loadPly(const std::string& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw InputError(file, "no such file");
  const detail::MappedFile map(file);
  const PlyHeader header = readPlyHeader(map.view(), file);
  const std::vector<PlyElement>& elements = header.elements;

  std::size_t vertex_element = elements.size();
  for (std::size_t i = 0; i < elements.size(); ++i)
    if (elements[i].name == "vertex") vertex_element = i;
  if (vertex_element == elements.size()) throw InputError(file, "PLY file has no vertex element");
  const PlyElement& vertex = elements[vertex_element];
  const VertexLayout layout = vertexLayout(vertex, file);
  if (vertex.count == 0) throw InputError(file, "has zero valid points (the header declares no vertices)");

  const std::string_view text = map.view();
  detail::LineReader lines{text, header.body_offset, header.header_lines};
  std::string_view line;
  std::size_t pos = header.body_offset;
  for (std::size_t e = 0; e < vertex_element; ++e) {
    if (header.binary) {
      pos = skipBinary(map, pos, elements[e], file);
    } else {
      for (unsigned long long k = 0; k < elements[e].count; ++k)
        if (!lines.next(line)) throw InputError(file, "truncated in element '" + elements[e].name + "'");
    }
  }
  if (!header.binary) pos = lines.pos;

  const std::size_t n = vertex.count;
  {
    // Text needs a character and a separator per value at least: bounds what
    // a short file can make us reserve.
    const unsigned long long need = header.binary ? n * layout.size : n * 2 * vertex.props.size();
    const std::size_t size = map.size();
    if (size < pos || size - pos < need)
      throw InputError(file, "truncated: the header declares " + std::to_string(n) + " vertices (" +
                                 std::to_string(need) + (header.binary ? " bytes" : " bytes of text at least") +
                                 ") but only " + std::to_string(size > pos ? size - pos : 0) + " bytes follow");
  }
  Cloud cloud;
  cloud.source = file;
  cloud.points.resize(n);
  cloud.colors.resize(n);
  if (layout.label >= 0) cloud.labels.resize(n);
  cloud.width = static_cast<int>(n);
  cloud.height = 1;
  VertexSink sink{layout, cloud, {}};
  if (layout.float_color) sink.floats.resize(3 * n);
  std::vector<double> values(vertex.props.size());
  const std::size_t props = vertex.props.size();

  detail::FiniteTally tally;  // binary: counted piece by piece as they are read
  if (header.binary) {
    map.forEachRecords(pos, n, layout.size, [&](const unsigned char* records, std::size_t first, std::size_t count) {
      decodeBinaryVertices(records, first, count, vertex, layout, sink);
      tally.add(cloud.points.data() + first, count);
    });
    pos += n * layout.size;
    for (std::size_t e = vertex_element + 1; e < elements.size(); ++e) pos = skipBinary(map, pos, elements[e], file);
    if (pos != map.size()) {
      const std::size_t body = map.size() - header.body_offset, declared = pos - header.body_offset;
      throw InputError(file, "the binary body is " + std::to_string(body) + " bytes but the header declares " +
                                 std::to_string(declared) + " (" + std::to_string(n) + " vertices of " +
                                 std::to_string(layout.size) + " bytes and the other elements)");
    }
  } else {
    for (std::size_t v = 0; v < n; ++v) {
      if (!lines.next(line))
        throw InputError(file, "truncated: the header declares " + std::to_string(n) + " vertices but only " +
                                   std::to_string(v) + " lines follow");
      const std::string where = "line " + std::to_string(lines.line_number) + ": ";
      std::size_t at = 0, k = 0;
      for (std::string_view token = detail::nextToken(line, at); !token.empty();
           token = detail::nextToken(line, at), ++k) {
        if (k >= props) continue;
        if (!detail::parseNumber(token, values[k]))
          throw InputError(file, where + "value " + std::to_string(k + 1) + " " + detail::quoted(token) +
                                     " of property '" + vertex.props[k].name + "' is not a number");
      }
      if (k != props)
        throw InputError(file, where + "vertex " + std::to_string(v) + " has " + std::to_string(k) +
                                   " values, but the header's properties need " + std::to_string(props));
      sink.put(v, values.data());
    }
  }
  sink.finish();
  if (header.binary)
    detail::checkLoadedCloud(cloud, file, tally);
  else
    detail::checkLoadedCloud(cloud, file);
  return cloud;
}

}  // namespace cutpoint
