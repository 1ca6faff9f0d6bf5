// Capture loading. PCD (pcd_io.cpp) and PLY (ply_io.cpp) are parsed by our
// own code (headers and text from the mapped file, binary bodies read a
// buffer at a time: MappedFile), since validating a header already means
// parsing it; RGB-D images are decoded once (image_file.cpp).
#include "cutpoint/io/cloud_io.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cutpoint/io/atomic_file.h"
#include "cutpoint/io/cloud_io_detail.h"
#include "cutpoint/io/errors.h"
#include "cutpoint/io/image_file.h"
#include "cutpoint/io/json_file.h"

namespace cutpoint {
namespace fs = std::filesystem;
using nlohmann::json;

std::size_t Cloud::countFinite() const {
  return static_cast<std::size_t>(
      std::count_if(points.begin(), points.end(), [](const Eigen::Vector3f& p) { return p.allFinite(); }));
}

namespace detail {

void FiniteTally::add(const Eigen::Vector3f* points, std::size_t n) {
  std::size_t count = 0;
  bool any_infinite = false;
  for (std::size_t i = 0; i < n; ++i) {
    if (points[i].allFinite())
      ++count;
    else if (!points[i].array().isNaN().any())  // NaN marks a missing point; an infinity alone is an error
      any_infinite = true;
  }
  finite += count;
  infinite = infinite || any_infinite;
}

void checkLoadedCloud(Cloud& cloud, const std::string& file) {
  FiniteTally tally;
  tally.add(cloud.points.data(), cloud.points.size());
  checkLoadedCloud(cloud, file, tally);
}

void checkLoadedCloud(Cloud& cloud, const std::string& file, const FiniteTally& tally) {
  if (cloud.colors.size() != cloud.points.size()) throw InputError(file, "internal: colour count mismatch");
  if (tally.infinite)
    throw InputError(file, "contains infinite or out-of-range coordinates (only NaN may mark missing points)");
  if (tally.finite == 0) throw InputError(file, "has zero valid points");
  cloud.finite_count = tally.finite;
}

MappedFile::MappedFile(const std::string& file) : file_(file) {
  fd_ = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) throw InputError(file, std::string("cannot open for reading: ") + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd_);
    throw InputError(file, "not a regular file");
  }
  size_ = static_cast<std::size_t>(st.st_size);
  if (size_ > 0) {
    // Not populated: a binary body is never read through the mapping, and a
    // text body faults its pages in as the parser reaches them.
    void* p = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd_, 0);
    if (p == MAP_FAILED) {
      const std::string why = std::strerror(errno);
      ::close(fd_);
      throw InputError(file, "cannot read: " + why);
    }
    data_ = static_cast<const unsigned char*>(p);
  }
}

MappedFile::~MappedFile() {
  if (data_) ::munmap(const_cast<unsigned char*>(data_), size_);
  ::close(fd_);
}

void MappedFile::read(std::size_t offset, std::size_t length, unsigned char* out) const {
  while (length > 0) {
    const ssize_t got = ::pread(fd_, out, length, static_cast<off_t>(offset));
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) throw InputError(file_, std::string("cannot read: ") + std::strerror(errno));
    // The size was checked against fstat: a short read means the file
    // shrank while we read it.
    if (got == 0) throw InputError(file_, "truncated while being read");
    out += got;
    offset += static_cast<std::size_t>(got);
    length -= static_cast<std::size_t>(got);
  }
}

namespace {
std::mutex warning_mutex;
LoadWarningHandler& warningHandler() {
  static LoadWarningHandler handler = [](const std::string& file, const std::string& message) {
    std::cerr << "warning: " << file << ": " << message << "\n";
  };
  return handler;
}
}  // namespace

void warn(const std::string& file, const std::string& message) {
  std::lock_guard<std::mutex> lock(warning_mutex);
  if (warningHandler()) warningHandler()(file, message);
}

}  // namespace detail

LoadWarningHandler setLoadWarningHandler(LoadWarningHandler handler) {
  std::lock_guard<std::mutex> lock(detail::warning_mutex);
  std::swap(detail::warningHandler(), handler);
  return handler;
}

Intrinsics loadIntrinsics(const std::string& file) {
  nlohmann::json j = readJsonObject(file, "intrinsics");
  Intrinsics k;
  auto number = [&](const json& v, const std::string& what) {
    if (!v.is_number()) throw InputError(file, what + " must be a number");
    const double out = v.get<double>();
    if (!std::isfinite(out)) throw InputError(file, what + " is not finite");
    return out;
  };
  auto num = [&](const char* key, double& out, bool required) {
    auto it = j.find(key);
    if (it == j.end()) {
      if (required) throw InputError(file, std::string("missing '") + key + "'");
      return;
    }
    out = number(*it, std::string("'") + key + "'");
  };
  double w = 0, h = 0;
  num("width", w, true);
  num("height", h, true);
  if (auto m = j.find("intrinsic_matrix"); m != j.end()) {
    // Open3D's PinholeCameraIntrinsic: K stored column-major,
    // [fx, 0, 0, 0, fy, 0, cx, cy, 1].
    if (j.contains("fx") || j.contains("fy") || j.contains("cx") || j.contains("cy"))
      throw InputError(file, "has both 'intrinsic_matrix' and fx/fy/cx/cy; keep one");
    if (!m->is_array() || m->size() != 9)
      throw InputError(file, "'intrinsic_matrix' must be 9 numbers (Open3D's 3x3 matrix, column-major)");
    double v[9];
    for (int i = 0; i < 9; ++i) v[i] = number((*m)[i], "'intrinsic_matrix' value " + std::to_string(i + 1));
    if (v[6] == 0 && v[7] == 0 && (v[2] != 0 || v[5] != 0))
      throw InputError(file,
                       "'intrinsic_matrix' looks row-major; Open3D stores it column-major: "
                       "[fx, 0, 0, 0, fy, 0, cx, cy, 1]");
    if (v[1] != 0 || v[2] != 0 || v[3] != 0 || v[5] != 0 || v[8] != 1)
      throw InputError(file,
                       "'intrinsic_matrix' must be a pinhole matrix without skew, column-major: "
                       "[fx, 0, 0, 0, fy, 0, cx, cy, 1]");
    k.fx = v[0], k.fy = v[4], k.cx = v[6], k.cy = v[7];
  } else {
    num("fx", k.fx, true);
    num("fy", k.fy, true);
    num("cx", k.cx, true);
    num("cy", k.cy, true);
  }
  num("depth_scale", k.depth_scale, false);
  if (w < 1 || h < 1 || w > 16384 || h > 16384 || w != std::floor(w) || h != std::floor(h))
    throw InputError(file, "width and height must be whole numbers from 1 to 16384");
  if (k.fx <= 0 || k.fy <= 0) throw InputError(file, "fx and fy must be positive");
  if (k.depth_scale > 1) {
    // Open3D and librealsense count depth units per metre (1000); we store
    // metres per unit.
    std::ostringstream hint;
    hint << "depth_scale " << k.depth_scale << " is out of range: it is metres per depth unit: did you mean "
         << 1.0 / k.depth_scale << "?";
    throw InputError(file, hint.str());
  }
  if (k.depth_scale <= 0) throw InputError(file, "depth_scale must be in (0, 1] metres per unit");
  k.width = static_cast<int>(w);
  k.height = static_cast<int>(h);
  return k;
}

Cloud loadRgbd(const std::string& color_file, const std::string& depth_file, const Intrinsics& k,
               const std::string& intrinsics_file) {
  std::error_code ec;
  if (!fs::is_regular_file(color_file, ec)) throw InputError(color_file, "no such colour image");
  if (!fs::is_regular_file(depth_file, ec)) throw InputError(depth_file, "no such depth image");
  const cv::Mat color = readImageFile(color_file, ImageRead::Color);
  const cv::Mat depth = readImageFile(depth_file, ImageRead::Unchanged);
  if (depth.type() != CV_16UC1) throw InputError(depth_file, "depth must be a single-channel 16-bit PNG");
  if (color.size() != depth.size())
    throw InputError(depth_file, "depth is " + std::to_string(depth.cols) + "x" + std::to_string(depth.rows) +
                                     " but colour is " + std::to_string(color.cols) + "x" + std::to_string(color.rows));
  if (color.cols != k.width || color.rows != k.height)
    throw InputError(intrinsics_file.empty() ? color_file : intrinsics_file,
                     "intrinsics are for " + std::to_string(k.width) + "x" + std::to_string(k.height) +
                         " but the images are " + std::to_string(color.cols) + "x" + std::to_string(color.rows));
  Cloud cloud;
  cloud.width = color.cols;
  cloud.height = color.rows;
  cloud.source = color_file;
  const std::size_t n = static_cast<std::size_t>(color.cols) * color.rows;
  cloud.points.resize(n);
  cloud.colors.resize(n);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  // Each pixel's ray, x / z and y / z, once per column and per row rather
  // than two divisions per pixel.
  std::vector<double> ray_x(static_cast<std::size_t>(color.cols)), ray_y(static_cast<std::size_t>(color.rows));
  for (int u = 0; u < color.cols; ++u) ray_x[static_cast<std::size_t>(u)] = (u - k.cx) / k.fx;
  for (int v = 0; v < color.rows; ++v) ray_y[static_cast<std::size_t>(v)] = (v - k.cy) / k.fy;
  std::size_t with_depth = 0;
  bool out_of_range = false;  // absurd intrinsics (fx = 1e-300) reproject to infinity
  for (int v = 0; v < color.rows; ++v) {
    const auto* c = color.ptr<cv::Vec3b>(v);
    const auto* d = depth.ptr<std::uint16_t>(v);
    const double y_per_z = ray_y[static_cast<std::size_t>(v)];
    for (int u = 0; u < color.cols; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * color.cols + u;
      cloud.colors[i] = {c[u][2], c[u][1], c[u][0]};
      if (d[u] == 0) {
        cloud.points[i] = Eigen::Vector3f(nan, nan, nan);
        continue;
      }
      ++with_depth;
      const double z = d[u] * k.depth_scale;
      const Eigen::Vector3f p(detail::toFloat(ray_x[static_cast<std::size_t>(u)] * z), detail::toFloat(y_per_z * z),
                              static_cast<float>(z));
      cloud.points[i] = p;
      constexpr float kMax = std::numeric_limits<float>::max();
      out_of_range |= !(std::abs(p.x()) <= kMax && std::abs(p.y()) <= kMax);  // NaN too; z is a depth unit's multiple
    }
  }
  if (with_depth == 0) throw InputError(depth_file, "has zero valid points (all depth is 0)");
  // Checked in the loop above rather than by a pass of checkLoadedCloud.
  if (out_of_range)
    throw InputError(intrinsics_file.empty() ? depth_file : intrinsics_file,
                     "contains infinite or out-of-range coordinates (only NaN may mark missing points)");
  cloud.finite_count = with_depth;
  return cloud;
}

namespace {

Capture loadManifest(const std::string& file) {
  nlohmann::json j = readJsonObject(file, "an RGB-D manifest");
  const fs::path dir = fs::path(file).parent_path();
  auto path = [&](const char* key) {
    auto it = j.find(key);
    if (it == j.end() || !it->is_string()) throw InputError(file, std::string("missing string '") + key + "'");
    const fs::path p(it->get<std::string>());
    return (p.is_absolute() ? p : dir / p).string();
  };
  const std::string color = path("color"), depth = path("depth"), intr = path("intrinsics");
  Capture capture;
  try {
    capture.cloud = loadRgbd(color, depth, loadIntrinsics(intr), intr);
  } catch (const InputError& e) {
    throw InputError(file, std::string("cannot load its RGB-D pair: ") + e.what());
  }
  capture.cloud.source = file;
  if (auto it = j.find("up"); it != j.end()) {
    if (!it->is_array() || it->size() != 3 || !(*it)[0].is_number() || !(*it)[1].is_number() || !(*it)[2].is_number())
      throw InputError(file, "'up' must be [x, y, z]");
    const Eigen::Vector3f up(detail::toFloat((*it)[0].get<double>()), detail::toFloat((*it)[1].get<double>()),
                             detail::toFloat((*it)[2].get<double>()));
    if (!up.allFinite() || up.norm() < 1e-6f) throw InputError(file, "'up' must be a non-zero finite vector");
    capture.up = up.normalized();
  }
  return capture;
}

bool endsWith(const std::string& s, const std::string& suffix) {
  if (s.size() < suffix.size()) return false;
  return std::equal(suffix.rbegin(), suffix.rend(), s.rbegin(),
                    [](char a, char b) { return std::tolower(a) == std::tolower(b); });
}

}  // namespace

bool isCaptureFile(const std::string& file) {
  return endsWith(file, ".pcd") || endsWith(file, ".ply") || endsWith(file, ".rgbd.json");
}

std::string captureStem(const std::string& file) {
  std::string name = fs::path(file).filename().string();
  for (const char* ext : {".rgbd.json", ".pcd", ".ply"})
    if (endsWith(name, ext)) return name.substr(0, name.size() - std::strlen(ext));
  return fs::path(file).stem().string();
}

Capture loadCapture(const std::string& file) {
  std::error_code ec;
  if (!fs::exists(file, ec)) throw InputError(file, "no such file");
  if (fs::is_directory(file, ec)) throw InputError(file, "is a folder, not a capture file");
  Capture capture;
  if (endsWith(file, ".rgbd.json")) return loadManifest(file);
  if (endsWith(file, ".pcd")) {
    capture.cloud = loadPcd(file);
  } else if (endsWith(file, ".ply")) {
    capture.cloud = loadPly(file);
  } else {
    throw InputError(file, "unknown capture type (expected .pcd, .ply or .rgbd.json)");
  }
  return capture;
}

std::vector<std::string> listCaptures(const std::string& folder) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) throw InputError(folder, "not a folder");
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(folder, ec))
    if (entry.is_regular_file(ec) && isCaptureFile(entry.path().string())) files.push_back(entry.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace cutpoint
