// PLY 1.0 loading (ascii and binary_little_endian): vertex x y z (float or
// double) and red green blue (uchar); other properties and elements are
// skipped. Every count is checked against the bytes actually present.
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cutpoint/io/cloud_io.h"
#include "cutpoint/io/cloud_io_detail.h"
#include "cutpoint/io/errors.h"

namespace cutpoint {
namespace fs = std::filesystem;

namespace {

struct PlyProperty {
  std::string name;
  int size = 0;     // bytes of the value (or of the list's items)
  char kind = 'f';  // 'i' signed, 'u' unsigned, 'f' float
  bool is_list = false;
  int count_size = 0;
};
struct PlyElement {
  std::string name;
  unsigned long long count = 0;
  std::vector<PlyProperty> props;
};

bool typeOf(const std::string& t, int& size, char& kind) {
  static const struct {
    const char* name;
    int size;
    char kind;
  } table[] = {{"char", 1, 'i'},  {"int8", 1, 'i'},    {"uchar", 1, 'u'},  {"uint8", 1, 'u'},
               {"short", 2, 'i'}, {"int16", 2, 'i'},   {"ushort", 2, 'u'}, {"uint16", 2, 'u'},
               {"int", 4, 'i'},   {"int32", 4, 'i'},   {"uint", 4, 'u'},   {"uint32", 4, 'u'},
               {"float", 4, 'f'}, {"float32", 4, 'f'}, {"double", 8, 'f'}, {"float64", 8, 'f'}};
  for (const auto& e : table)
    if (t == e.name) {
      size = e.size;
      kind = e.kind;
      return true;
    }
  return false;
}

double decode(const char* p, int size, char kind) {
  switch (kind) {
    case 'f':
      if (size == 4) {
        float v;
        std::memcpy(&v, p, 4);
        return v;
      } else {
        double v;
        std::memcpy(&v, p, 8);
        return v;
      }
    case 'i': {
      if (size == 1) return static_cast<std::int8_t>(*p);
      if (size == 2) {
        std::int16_t v;
        std::memcpy(&v, p, 2);
        return v;
      }
      std::int32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    default: {
      if (size == 1) return static_cast<std::uint8_t>(*p);
      if (size == 2) {
        std::uint16_t v;
        std::memcpy(&v, p, 2);
        return v;
      }
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
}

std::uint8_t toByte(double v, char kind) {
  if (!std::isfinite(v)) return 0;
  if (kind == 'f' && v <= 1.0) v *= 255.0;  // float colours are 0..1 by convention
  return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
}

}  // namespace

Cloud loadPly(const std::string& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw InputError(file, "no such file");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file, "cannot open for reading");
  std::string line;
  if (!std::getline(in, line) || (line != "ply" && line != "ply\r"))
    throw InputError(file, "not a PLY file (no 'ply' magic)");
  bool binary = false, have_format = false, have_end = false;
  std::vector<PlyElement> elements;
  for (int lines = 0; lines < 1000 && std::getline(in, line); ++lines) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ss(line);
    std::string key;
    ss >> key;
    if (key == "format") {
      std::string fmt, ver;
      ss >> fmt >> ver;
      if (fmt == "ascii")
        binary = false;
      else if (fmt == "binary_little_endian")
        binary = true;
      else
        throw InputError(file, "PLY format '" + fmt + "' is not supported (ascii or binary_little_endian)");
      have_format = true;
    } else if (key == "element") {
      PlyElement e;
      std::string count;
      ss >> e.name >> count;
      if (count.empty() || count.find_first_not_of("0123456789") != std::string::npos || count.size() > 18)
        throw InputError(file, "PLY element '" + e.name + "' has an invalid count");
      e.count = std::stoull(count);
      if (e.count > detail::kMaxPoints) throw InputError(file, "PLY element '" + e.name + "' claims an absurd count");
      elements.push_back(e);
    } else if (key == "property") {
      if (elements.empty()) throw InputError(file, "PLY property before any element");
      PlyProperty p;
      std::string type;
      ss >> type;
      if (type == "list") {
        std::string count_type, item_type;
        ss >> count_type >> item_type >> p.name;
        char ck;
        if (!typeOf(count_type, p.count_size, ck) || ck == 'f' || !typeOf(item_type, p.size, p.kind))
          throw InputError(file, "PLY list property '" + p.name + "' has an unknown type");
        p.is_list = true;
      } else {
        ss >> p.name;
        if (!typeOf(type, p.size, p.kind))
          throw InputError(file, "PLY property '" + p.name + "' has unknown type '" + type + "'");
      }
      elements.back().props.push_back(p);
    } else if (key == "end_header") {
      have_end = true;
      break;
    } else if (key != "comment" && key != "obj_info" && !key.empty()) {
      throw InputError(file, "PLY header has an unexpected line '" + line.substr(0, 40) + "'");
    }
  }
  if (!have_format || !have_end) throw InputError(file, "PLY header is incomplete (no format or end_header)");

  std::size_t vertex_element = elements.size();
  for (std::size_t i = 0; i < elements.size(); ++i)
    if (elements[i].name == "vertex") vertex_element = i;
  if (vertex_element == elements.size()) throw InputError(file, "PLY file has no vertex element");
  const PlyElement& vertex = elements[vertex_element];
  int ix = -1, iy = -1, iz = -1, ir = -1, ig = -1, ib = -1, il = -1;
  std::size_t vertex_size = 0;
  for (int i = 0; i < static_cast<int>(vertex.props.size()); ++i) {
    const auto& p = vertex.props[i];
    if (p.is_list) throw InputError(file, "PLY vertex list properties are not supported");
    vertex_size += p.size;
    if (p.name == "x")
      ix = i;
    else if (p.name == "y")
      iy = i;
    else if (p.name == "z")
      iz = i;
    else if (p.name == "red" || p.name == "r")
      ir = i;
    else if (p.name == "green" || p.name == "g")
      ig = i;
    else if (p.name == "blue" || p.name == "b")
      ib = i;
    else if (p.name == "label")
      il = i;
  }
  if (ix < 0 || iy < 0 || iz < 0) throw InputError(file, "PLY vertices have no x y z properties");
  if (ir < 0 || ig < 0 || ib < 0) throw InputError(file, "no colour (PLY vertices need red green blue properties)");
  if (vertex.count == 0) throw InputError(file, "has zero valid points (the header declares no vertices)");

  // Skip elements stored before the vertices. Seeking past the end does not
  // fail a stream, so every skip is checked against the file size (fuzz_ply:
  // 26 M entries of a 2-byte element seeked one by one for half a minute).
  const auto file_size = static_cast<unsigned long long>(fs::file_size(file));
  auto truncatedIn = [&](const PlyElement& e) { return InputError(file, "truncated in element '" + e.name + "'"); };
  for (std::size_t e = 0; e < vertex_element; ++e) {
    const PlyElement& element = elements[e];
    if (!binary) {
      for (unsigned long long k = 0; k < element.count; ++k)
        if (!std::getline(in, line)) throw truncatedIn(element);
      continue;
    }
    unsigned long long fixed_size = 0;
    bool has_list = false;
    for (const auto& p : element.props) fixed_size += p.size, has_list = has_list || p.is_list;
    if (!has_list) {  // one seek for the whole element
      const auto pos = static_cast<unsigned long long>(in.tellg());
      if (pos > file_size || (fixed_size > 0 && (file_size - pos) / fixed_size < element.count))
        throw truncatedIn(element);
      in.seekg(static_cast<std::streamoff>(fixed_size * element.count), std::ios::cur);
      continue;
    }
    for (unsigned long long k = 0; k < element.count; ++k) {
      for (const auto& p : element.props) {
        std::size_t bytes = p.size;
        if (p.is_list) {
          char buf[8] = {0};
          if (!in.read(buf, p.count_size)) throw truncatedIn(element);
          bytes = static_cast<std::size_t>(decode(buf, p.count_size, 'u')) * p.size;
        }
        in.seekg(static_cast<std::streamoff>(bytes), std::ios::cur);
      }
      if (!in || static_cast<unsigned long long>(in.tellg()) > file_size) throw truncatedIn(element);
    }
  }

  Cloud cloud;
  cloud.source = file;
  const std::size_t n = vertex.count;
  {
    const auto pos = static_cast<unsigned long long>(in.tellg());
    const auto size = file_size;
    // Text needs a character and a separator per value at least: bounds what
    // a short file can make us reserve.
    const unsigned long long need = binary ? n * vertex_size : n * 2 * vertex.props.size();
    if (size < pos || size - pos < need)
      throw InputError(file, "truncated: the header declares " + std::to_string(n) + " vertices (" +
                                 std::to_string(need) + (binary ? " bytes" : " bytes of text at least") +
                                 ") but only " + std::to_string(size > pos ? size - pos : 0) + " bytes follow");
  }
  cloud.points.resize(n);
  cloud.colors.resize(n);
  if (il >= 0) cloud.labels.resize(n);
  cloud.width = static_cast<int>(n);
  cloud.height = 1;
  std::vector<double> values(vertex.props.size());
  std::vector<std::size_t> offsets(vertex.props.size());
  for (std::size_t i = 1; i < offsets.size(); ++i) offsets[i] = offsets[i - 1] + vertex.props[i - 1].size;
  std::vector<char> row(vertex_size);
  for (std::size_t v = 0; v < n; ++v) {
    if (binary) {
      in.read(row.data(), static_cast<std::streamsize>(vertex_size));
      if (!in) throw InputError(file, "truncated at vertex " + std::to_string(v));
      for (std::size_t i = 0; i < values.size(); ++i)
        values[i] = decode(row.data() + offsets[i], vertex.props[i].size, vertex.props[i].kind);
    } else {
      if (!std::getline(in, line))
        throw InputError(file, "truncated: the header declares " + std::to_string(n) + " vertices but only " +
                                   std::to_string(v) + " lines follow");
      const char* s = line.c_str();
      for (std::size_t i = 0; i < values.size(); ++i) {
        char* end = nullptr;
        values[i] = std::strtod(s, &end);
        if (end == s) throw InputError(file, "vertex " + std::to_string(v) + " has too few or non-numeric values");
        s = end;
      }
    }
    cloud.points[v] =
        Eigen::Vector3f(detail::toFloat(values[ix]), detail::toFloat(values[iy]), detail::toFloat(values[iz]));
    cloud.colors[v] = {toByte(values[ir], vertex.props[ir].kind), toByte(values[ig], vertex.props[ig].kind),
                       toByte(values[ib], vertex.props[ib].kind)};
    if (il >= 0)
      cloud.labels[v] =
          std::isfinite(values[il]) ? static_cast<std::uint16_t>(std::clamp(values[il], 0.0, 65535.0)) : 0;
  }
  detail::checkLoadedCloud(cloud, file);
  return cloud;
}

}  // namespace cutpoint
