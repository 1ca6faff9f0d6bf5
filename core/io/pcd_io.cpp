// PCD loading: our header check (counts, sizes, truncation), then PCL's
// body readers for the data (ascii, binary, binary_compressed) laid out as
// our header says, then conversion of the fields SPEC allows (x y z; rgb |
// rgba packed as float or uint32 bits | separate r g b; optional label).
#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>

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

struct PcdHeader {
  std::vector<std::string> fields;
  std::vector<int> sizes, counts;
  std::vector<char> types;
  unsigned long long width = 0, height = 0, points = 0;
  bool has_points = false;
  std::string data;
  std::size_t data_offset = 0;
  std::size_t pointStep() const {
    std::size_t s = 0;
    for (std::size_t i = 0; i < sizes.size(); ++i) s += static_cast<std::size_t>(sizes[i]) * counts[i];
    return s;
  }
};

unsigned long long parseCount(const std::string& token, const std::string& file, const std::string& key) {
  if (token.empty() || token.find_first_not_of("0123456789") != std::string::npos || token.size() > 18)
    throw InputError(file, "header " + key + " is not a valid count: '" + token + "'");
  return std::stoull(token);
}

PcdHeader readPcdHeader(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file, "cannot open for reading");
  PcdHeader h;
  std::string line;
  std::size_t offset = 0;
  bool have_data = false;
  for (int lines = 0; lines < 64 && std::getline(in, line); ++lines) {
    offset += line.size() + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::string key;
    ss >> key;
    std::vector<std::string> values;
    for (std::string v; ss >> v;) values.push_back(v);
    if (key == "VERSION" || key == "VIEWPOINT") continue;
    if (key == "FIELDS")
      h.fields = values;
    else if (key == "SIZE")
      for (auto& v : values) h.sizes.push_back(static_cast<int>(parseCount(v, file, key)));
    else if (key == "TYPE")
      for (auto& v : values) h.types.push_back(v.size() == 1 ? v[0] : '?');
    else if (key == "COUNT")
      for (auto& v : values) h.counts.push_back(static_cast<int>(parseCount(v, file, key)));
    else if (key == "WIDTH" && values.size() == 1)
      h.width = parseCount(values[0], file, key);
    else if (key == "HEIGHT" && values.size() == 1)
      h.height = parseCount(values[0], file, key);
    else if (key == "POINTS" && values.size() == 1) {
      h.points = parseCount(values[0], file, key);
      h.has_points = true;
    } else if (key == "DATA" && values.size() == 1) {
      h.data = values[0];
      have_data = true;
      break;
    } else
      throw InputError(file, "not a PCD file (unexpected header line '" + line.substr(0, 40) + "')");
  }
  if (!have_data) throw InputError(file, "not a PCD file (no DATA line in the header)");
  h.data_offset = offset;
  if (h.fields.empty()) throw InputError(file, "PCD header has no FIELDS");
  if (h.counts.empty()) h.counts.assign(h.fields.size(), 1);
  if (h.sizes.size() != h.fields.size() || h.types.size() != h.fields.size() || h.counts.size() != h.fields.size())
    throw InputError(file, "PCD header FIELDS, SIZE, TYPE and COUNT disagree in length");
  for (std::size_t i = 0; i < h.fields.size(); ++i) {
    const int s = h.sizes[i];
    const char t = h.types[i];
    if ((t != 'I' && t != 'U' && t != 'F') || (s != 1 && s != 2 && s != 4 && s != 8) || (t == 'F' && s < 4) ||
        h.counts[i] < 1 || h.counts[i] > 1024)
      throw InputError(file, "PCD field '" + h.fields[i] + "' has an invalid SIZE/TYPE/COUNT");
  }
  if (h.height == 0) h.height = 1;
  if (h.width > detail::kMaxPoints || h.height > detail::kMaxPoints || h.width * h.height > detail::kMaxPoints)
    throw InputError(
        file, "PCD header claims an absurd size (" + std::to_string(h.width) + " x " + std::to_string(h.height) + ")");
  if (!h.has_points) h.points = h.width * h.height;
  if (h.points != h.width * h.height)
    throw InputError(file, "PCD header POINTS " + std::to_string(h.points) + " != WIDTH x HEIGHT " +
                               std::to_string(h.width * h.height));
  if (h.points == 0) throw InputError(file, "has zero valid points (the header declares no points)");
  return h;
}

void checkPcdData(const PcdHeader& h, const std::string& file) {
  const auto file_size = fs::file_size(file);
  const auto available = file_size > h.data_offset ? file_size - h.data_offset : 0;
  const unsigned long long need = h.points * h.pointStep();
  if (h.data == "binary") {
    if (available < need)
      throw InputError(file, "truncated: the header declares " + std::to_string(h.points) + " points (" +
                                 std::to_string(need) + " bytes) but only " + std::to_string(available) +
                                 " bytes of data follow");
  } else if (h.data == "binary_compressed") {
    std::ifstream in(file, std::ios::binary);
    in.seekg(static_cast<std::streamoff>(h.data_offset));
    std::uint32_t sizes[2] = {0, 0};
    in.read(reinterpret_cast<char*>(sizes), sizeof(sizes));
    if (!in || available < 8) throw InputError(file, "truncated: no compressed data block");
    // LZF turns 3 bytes into at most 264, so a block claiming more is a lie
    // that would make us allocate gigabytes for a few bytes of file.
    if (sizes[1] / 88 > sizes[0] + 8ULL)
      throw InputError(file, "the compressed block of " + std::to_string(sizes[0]) + " bytes claims to unpack to " +
                                 std::to_string(sizes[1]) + " bytes, more than LZF can");
    if (sizes[1] != need)
      throw InputError(file, "the header declares " + std::to_string(h.points) + " points (" + std::to_string(need) +
                                 " bytes) but the compressed block unpacks to " + std::to_string(sizes[1]) + " bytes");
    if (sizes[0] > available - 8)
      throw InputError(file, "truncated: compressed block of " + std::to_string(sizes[0]) + " bytes, only " +
                                 std::to_string(available - 8) + " present");
  } else if (h.data == "ascii") {
    // Each value takes a character and a separator at least: bounds the
    // memory a short file can make us reserve.
    unsigned long long values = 0;
    for (const int c : h.counts) values += static_cast<unsigned long long>(c);
    if (available / 2 < h.points * values)
      throw InputError(file, "truncated: the header declares " + std::to_string(h.points) + " points of " +
                                 std::to_string(values) + " values, more than " + std::to_string(available) +
                                 " bytes of text can hold");
    std::ifstream in(file, std::ios::binary);
    in.seekg(static_cast<std::streamoff>(h.data_offset));
    unsigned long long rows = 0;
    for (std::string line; rows < h.points && std::getline(in, line);)
      if (line.find_first_not_of(" \t\r") != std::string::npos) ++rows;
    if (rows < h.points)
      throw InputError(file, "truncated: the header declares " + std::to_string(h.points) + " points but only " +
                                 std::to_string(rows) + " data lines follow");
  } else {
    throw InputError(file, "unknown PCD DATA encoding '" + h.data + "' (expected ascii, binary or binary_compressed)");
  }
}

std::uint8_t pclDatatype(char type, int size) {
  switch (type) {
    case 'F':
      return size == 4 ? pcl::PCLPointField::FLOAT32 : pcl::PCLPointField::FLOAT64;
    case 'I':
      return size == 1   ? pcl::PCLPointField::INT8
             : size == 2 ? pcl::PCLPointField::INT16
             : size == 4 ? pcl::PCLPointField::INT32
                         : pcl::PCLPointField::INT64;
    default:
      return size == 1   ? pcl::PCLPointField::UINT8
             : size == 2 ? pcl::PCLPointField::UINT16
             : size == 4 ? pcl::PCLPointField::UINT32
                         : pcl::PCLPointField::UINT64;
  }
}

// The cloud PCL's body readers fill: fields, offsets and size from our header.
pcl::PCLPointCloud2 emptyBlobFor(const PcdHeader& h) {
  pcl::PCLPointCloud2 blob;
  blob.width = static_cast<std::uint32_t>(h.width);
  blob.height = static_cast<std::uint32_t>(h.height);
  std::uint32_t offset = 0;
  for (std::size_t i = 0; i < h.fields.size(); ++i) {
    pcl::PCLPointField f;
    f.name = h.fields[i];
    f.offset = offset;
    f.datatype = pclDatatype(h.types[i], h.sizes[i]);
    f.count = static_cast<std::uint32_t>(h.counts[i]);
    blob.fields.push_back(f);
    offset += static_cast<std::uint32_t>(h.sizes[i] * h.counts[i]);
  }
  blob.point_step = offset;
  blob.row_step = offset * blob.width;
  blob.data.resize(static_cast<std::size_t>(h.points) * offset);
  return blob;
}

std::vector<unsigned char> readAllBytes(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  std::vector<unsigned char> bytes(fs::file_size(file));
  if (!in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size())))
    throw InputError(file, "cannot read the point data");
  return bytes;
}

double readScalar(const std::uint8_t* p, std::uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::INT8: {
      std::int8_t v;
      std::memcpy(&v, p, 1);
      return v;
    }
    case pcl::PCLPointField::UINT8:
      return *p;
    case pcl::PCLPointField::INT16: {
      std::int16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case pcl::PCLPointField::UINT16: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case pcl::PCLPointField::INT32: {
      std::int32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case pcl::PCLPointField::UINT32: {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case pcl::PCLPointField::FLOAT32: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case pcl::PCLPointField::FLOAT64: {
      double v;
      std::memcpy(&v, p, 8);
      return v;
    }
    default:
      return std::numeric_limits<double>::quiet_NaN();
  }
}

const pcl::PCLPointField* findField(const pcl::PCLPointCloud2& blob, const char* name) {
  for (const auto& f : blob.fields)
    if (f.name == name) return &f;
  return nullptr;
}

std::uint8_t toByte(double v) {
  if (!std::isfinite(v)) return 0;
  return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
}

}  // namespace

Cloud loadPcd(const std::string& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) throw InputError(file, "no such file");
  const PcdHeader header = readPcdHeader(file);
  checkPcdData(header, file);

  // PCL decodes the body only: its own header parser reads on past DATA
  // (PCD 0.6 compatibility) and would take binary data that happens to start
  // with "COLUMNS" for a header line (a fuzz find: it crashed). The layout
  // comes from the header checked above.
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);  // errors come back as InputError instead
  pcl::PCLPointCloud2 blob = emptyBlobFor(header);
  pcl::PCDReader reader;
  int status = -1;
  try {
    if (header.data == "ascii") {
      std::ifstream in(file, std::ios::binary);
      in.seekg(static_cast<std::streamoff>(header.data_offset));
      status = reader.readBodyASCII(in, blob, pcl::PCDReader::PCD_V7);
    } else {
      const std::vector<unsigned char> bytes = readAllBytes(file);
      status = reader.readBodyBinary(bytes.data(), blob, pcl::PCDReader::PCD_V7, header.data == "binary_compressed",
                                     static_cast<unsigned>(header.data_offset));
    }
  } catch (const std::exception& e) {
    throw InputError(file, std::string("PCL could not read it: ") + e.what());
  }
  if (status < 0) throw InputError(file, "PCL could not read the point data (corrupt or truncated)");
  const std::size_t n = static_cast<std::size_t>(blob.width) * blob.height;
  if (n != header.points || blob.data.size() < n * blob.point_step)
    throw InputError(file, "point data does not match the header");

  const auto *fx = findField(blob, "x"), *fy = findField(blob, "y"), *fz = findField(blob, "z");
  if (!fx || !fy || !fz) throw InputError(file, "no x y z fields");
  const pcl::PCLPointField* frgb = findField(blob, "rgb");
  if (!frgb) frgb = findField(blob, "rgba");
  const auto *fr = findField(blob, "r"), *fg = findField(blob, "g"), *fb = findField(blob, "b");
  if (!frgb && !(fr && fg && fb)) throw InputError(file, "no colour (need an rgb or rgba field, or r g b fields)");
  if (frgb && frgb->datatype != pcl::PCLPointField::FLOAT32 && frgb->datatype != pcl::PCLPointField::UINT32 &&
      frgb->datatype != pcl::PCLPointField::INT32)
    throw InputError(file, "packed colour field must be 4 bytes (float or uint32)");
  const pcl::PCLPointField* flabel = findField(blob, "label");

  Cloud cloud;
  cloud.source = file;
  cloud.width = static_cast<int>(blob.width);
  cloud.height = static_cast<int>(blob.height);
  cloud.points.resize(n);
  cloud.colors.resize(n);
  if (flabel) cloud.labels.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* p = blob.data.data() + i * blob.point_step;
    cloud.points[i] = Eigen::Vector3f(detail::toFloat(readScalar(p + fx->offset, fx->datatype)),
                                      detail::toFloat(readScalar(p + fy->offset, fy->datatype)),
                                      detail::toFloat(readScalar(p + fz->offset, fz->datatype)));
    if (frgb) {
      std::uint32_t bits;
      std::memcpy(&bits, p + frgb->offset, 4);
      cloud.colors[i] = {static_cast<std::uint8_t>((bits >> 16) & 0xff), static_cast<std::uint8_t>((bits >> 8) & 0xff),
                         static_cast<std::uint8_t>(bits & 0xff)};
    } else {
      cloud.colors[i] = {toByte(readScalar(p + fr->offset, fr->datatype)),
                         toByte(readScalar(p + fg->offset, fg->datatype)),
                         toByte(readScalar(p + fb->offset, fb->datatype))};
    }
    if (flabel) {
      const double l = readScalar(p + flabel->offset, flabel->datatype);
      cloud.labels[i] = std::isfinite(l) && l >= 0 && l <= 65535 ? static_cast<std::uint16_t>(l) : 0;
    }
  }
  detail::checkLoadedCloud(cloud, file);
  return cloud;
}

}  // namespace cutpoint
