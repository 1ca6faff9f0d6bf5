#include "cutpoint/io/cloud_writer.h"

#include <lzf.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <sstream>

#include "cutpoint/io/atomic_file.h"
#include "cutpoint/io/errors.h"
#include "cutpoint/io/image_file.h"

namespace cutpoint {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

void checkConsistent(const Cloud& cloud, const std::string& file) {
  if (cloud.colors.size() != cloud.points.size())
    throw InputError(file, "cannot write: " + std::to_string(cloud.points.size()) + " points but " +
                               std::to_string(cloud.colors.size()) + " colours");
  if (!cloud.labels.empty() && cloud.labels.size() != cloud.points.size())
    throw InputError(file, "cannot write: labels do not match the point count");
  if (cloud.organized() &&
      static_cast<std::size_t>(cloud.width) * static_cast<std::size_t>(cloud.height) != cloud.size())
    throw InputError(file, "cannot write: organized size " + std::to_string(cloud.width) + "x" +
                               std::to_string(cloud.height) + " does not match " + std::to_string(cloud.size()) +
                               " points");
}

// Indices of the points to write: all of them for an organized cloud kept
// organized, else only the finite ones.
std::vector<std::size_t> pointsToWrite(const Cloud& cloud, bool keep_organized) {
  std::vector<std::size_t> index;
  index.reserve(cloud.size());
  const bool all = keep_organized && cloud.organized();
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (all || isFinitePoint(cloud.points[i])) index.push_back(i);
  return index;
}

float packRgb(const Rgb& c) {
  const std::uint32_t bits = (std::uint32_t(c[0]) << 16) | (std::uint32_t(c[1]) << 8) | std::uint32_t(c[2]);
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

// PCD v0.7 header for fields x y z rgb [label], laid out as PCL writes it.
// In binary bodies rgb holds PCL's packed float (TYPE F); in ascii, as PCL
// writes it too, the packed integer (TYPE U), which text cannot confuse.
std::string pcdHeader(std::size_t width, std::size_t height, bool labels, const char* data) {
  const bool ascii = std::strcmp(data, "ascii") == 0;
  std::string h = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n";
  h += labels ? "FIELDS x y z rgb label\nSIZE 4 4 4 4 2\n" : "FIELDS x y z rgb\nSIZE 4 4 4 4\n";
  h += std::string("TYPE F F F ") + (ascii ? "U" : "F") + (labels ? " U\nCOUNT 1 1 1 1 1\n" : "\nCOUNT 1 1 1 1\n");
  h += "WIDTH " + std::to_string(width) + "\nHEIGHT " + std::to_string(height) + "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
       std::to_string(width * height) + "\nDATA " + data + "\n";
  return h;
}

// The point records x y z rgb [label] with no padding (PCD has no alignment
// requirement), interleaved as `binary` stores them.
std::string pcdRecords(const Cloud& cloud, const std::vector<std::size_t>& index, bool labels) {
  const std::size_t step = labels ? 18 : 16;
  std::string out(step * index.size(), '\0');
  char* dst = out.data();
  for (std::size_t i : index) {
    const Eigen::Vector3f& p = cloud.points[i];
    const float xyzrgb[4] = {p.x(), p.y(), p.z(), packRgb(cloud.colors[i])};
    std::memcpy(dst, xyzrgb, sizeof xyzrgb);
    if (labels) std::memcpy(dst + 16, &cloud.labels[i], sizeof(std::uint16_t));
    dst += step;
  }
  return out;
}

// binary_compressed: each field's values for all points in one block (PCL's
// layout), LZF-compressed and preceded by the packed and unpacked sizes.
std::string pcdCompressedBody(const Cloud& cloud, const std::vector<std::size_t>& index, bool labels,
                              const std::string& file) {
  const std::size_t n = index.size();
  const std::size_t step = labels ? 18 : 16;
  if (step * n > std::numeric_limits<std::uint32_t>::max() / 2)
    throw InputError(file, "cannot write binary_compressed: " + std::to_string(n) + " points exceed its 2 GB limit");
  std::string raw(step * n, '\0');
  char* xs = raw.data();
  char* ys = xs + 4 * n;
  char* zs = ys + 4 * n;
  char* rgbs = zs + 4 * n;
  char* ls = rgbs + 4 * n;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = index[k];
    const Eigen::Vector3f& p = cloud.points[i];
    const float x = p.x(), y = p.y(), z = p.z(), rgb = packRgb(cloud.colors[i]);
    std::memcpy(xs + 4 * k, &x, 4);
    std::memcpy(ys + 4 * k, &y, 4);
    std::memcpy(zs + 4 * k, &z, 4);
    std::memcpy(rgbs + 4 * k, &rgb, 4);
    if (labels) std::memcpy(ls + 2 * k, &cloud.labels[i], 2);
  }
  // LZF grows incompressible data by about 3 % at most.
  std::string out(8 + raw.size() + raw.size() / 16 + 64, '\0');
  const auto unpacked_size = static_cast<std::uint32_t>(raw.size());
  std::uint32_t packed_size = 0;
  if (!raw.empty()) {
    packed_size = lzf_compress(raw.data(), unpacked_size, out.data() + 8, static_cast<unsigned>(out.size() - 8));
    if (packed_size == 0) throw InputError(file, "binary_compressed encoding failed (LZF)");
  }
  std::memcpy(out.data(), &packed_size, 4);
  std::memcpy(out.data() + 4, &unpacked_size, 4);
  out.resize(8 + packed_size);
  return out;
}

// ascii: %.9g round-trips every float (PCL prints 8 digits, which does
// not); rgb is the packed integer; a missing point is "nan".
std::string pcdAsciiBody(const Cloud& cloud, const std::vector<std::size_t>& index, bool labels) {
  std::string out;
  out.reserve(index.size() * 48);
  char line[160];
  for (std::size_t i : index) {
    const Eigen::Vector3f& p = cloud.points[i];
    const Rgb& c = cloud.colors[i];
    const unsigned rgb = (unsigned(c[0]) << 16) | (unsigned(c[1]) << 8) | unsigned(c[2]);
    int n = std::snprintf(line, sizeof line, "%.9g %.9g %.9g %u", double(p.x()), double(p.y()), double(p.z()), rgb);
    out.append(line, static_cast<std::size_t>(n));
    if (labels) {
      n = std::snprintf(line, sizeof line, " %u", unsigned(cloud.labels[i]));
      out.append(line, static_cast<std::size_t>(n));
    }
    out += '\n';
  }
  return out;
}

std::string pngBytes(const cv::Mat& image, const std::string& file) { return encodePng(image, file); }

}  // namespace

CloudFormat parseCloudFormat(const std::string& name, const std::string& origin) {
  if (name == "pcd-ascii") return CloudFormat::PcdAscii;
  if (name == "pcd-binary") return CloudFormat::PcdBinary;
  if (name == "pcd-compressed") return CloudFormat::PcdCompressed;
  if (name == "ply-ascii") return CloudFormat::PlyAscii;
  if (name == "ply-binary") return CloudFormat::PlyBinary;
  if (name == "rgbd") return CloudFormat::Rgbd;
  throw InputError(
      origin, "unknown format '" + name + "' (pcd-ascii, pcd-binary, pcd-compressed, ply-ascii, ply-binary, rgbd)");
}

std::string cloudFormatName(CloudFormat format) {
  switch (format) {
    case CloudFormat::PcdAscii:
      return "pcd-ascii";
    case CloudFormat::PcdBinary:
      return "pcd-binary";
    case CloudFormat::PcdCompressed:
      return "pcd-compressed";
    case CloudFormat::PlyAscii:
      return "ply-ascii";
    case CloudFormat::PlyBinary:
      return "ply-binary";
    case CloudFormat::Rgbd:
      return "rgbd";
  }
  return "";
}

std::string cloudFormatExtension(CloudFormat format) {
  switch (format) {
    case CloudFormat::PcdAscii:
    case CloudFormat::PcdBinary:
    case CloudFormat::PcdCompressed:
      return ".pcd";
    case CloudFormat::PlyAscii:
    case CloudFormat::PlyBinary:
      return ".ply";
    case CloudFormat::Rgbd:
      return ".rgbd.json";
  }
  return "";
}

void writePcd(const Cloud& cloud, const std::string& file, CloudFormat format, const PcdWriteOptions& options) {
  checkConsistent(cloud, file);
  const bool organized = options.keep_organized && cloud.organized();
  const bool labels = options.write_labels && !cloud.labels.empty();
  const std::vector<std::size_t> index = pointsToWrite(cloud, options.keep_organized);
  const std::size_t width = organized ? static_cast<std::size_t>(cloud.width) : index.size();
  const std::size_t height = organized ? static_cast<std::size_t>(cloud.height) : 1;
  switch (format) {
    case CloudFormat::PcdAscii:
      writeFileAtomic(file, pcdHeader(width, height, labels, "ascii") + pcdAsciiBody(cloud, index, labels));
      return;
    case CloudFormat::PcdBinary:
      writeFileAtomic(file, pcdHeader(width, height, labels, "binary") + pcdRecords(cloud, index, labels));
      return;
    case CloudFormat::PcdCompressed:
      writeFileAtomic(
          file, pcdHeader(width, height, labels, "binary_compressed") + pcdCompressedBody(cloud, index, labels, file));
      return;
    default:
      throw InputError(file, "writePcd called with a non-PCD format");
  }
}

void writePly(const Cloud& cloud, const std::string& file, bool binary, bool write_labels) {
  checkConsistent(cloud, file);
  const std::vector<std::size_t> index = pointsToWrite(cloud, false);
  const bool labels = write_labels && !cloud.labels.empty();
  std::string out = "ply\nformat " + std::string(binary ? "binary_little_endian" : "ascii") +
                    " 1.0\ncomment written by cutpoint\nelement vertex " + std::to_string(index.size()) +
                    "\nproperty float x\nproperty float y\nproperty float z\n"
                    "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (labels) out += "property ushort label\n";
  out += "end_header\n";
  char line[128];
  for (std::size_t i : index) {
    const Eigen::Vector3f& p = cloud.points[i];
    const Rgb& c = cloud.colors[i];
    if (binary) {
      // x86/ARM are little endian, as the format says; write the bytes as they are.
      const float xyz[3] = {p.x(), p.y(), p.z()};
      out.append(reinterpret_cast<const char*>(xyz), sizeof xyz);
      out.append(reinterpret_cast<const char*>(c.data()), 3);
      if (labels) out.append(reinterpret_cast<const char*>(&cloud.labels[i]), sizeof(std::uint16_t));
    } else {
      // %.9g round-trips every float exactly.
      int n = std::snprintf(line, sizeof line, "%.9g %.9g %.9g %u %u %u", p.x(), p.y(), p.z(), unsigned(c[0]),
                            unsigned(c[1]), unsigned(c[2]));
      out.append(line, static_cast<std::size_t>(n));
      if (labels) {
        n = std::snprintf(line, sizeof line, " %u", unsigned(cloud.labels[i]));
        out.append(line, static_cast<std::size_t>(n));
      }
      out += '\n';
    }
  }
  writeFileAtomic(file, out);
}

RgbdFiles rgbdFilesFor(const std::string& manifest_file) {
  const std::string suffix = ".rgbd.json";
  std::string stem = manifest_file;
  if (stem.size() > suffix.size() && stem.compare(stem.size() - suffix.size(), suffix.size(), suffix) == 0)
    stem.resize(stem.size() - suffix.size());
  RgbdFiles f;
  f.manifest = manifest_file;
  f.color = stem + ".color.png";
  f.depth = stem + ".depth.png";
  f.intrinsics = stem + ".intrinsics.json";
  f.label = stem + ".label.png";
  return f;
}

void writeIntrinsics(const Intrinsics& k, const std::string& file) {
  const json j{{"width", k.width}, {"height", k.height},          {"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx},
               {"cy", k.cy},       {"depth_scale", k.depth_scale}};
  writeFileAtomic(file, j.dump(2) + "\n");
}

RgbdFiles writeRgbd(const Cloud& cloud, const std::string& manifest_file, const RgbdWriteOptions& options) {
  checkConsistent(cloud, manifest_file);
  const Intrinsics& k = options.intrinsics;
  if (!cloud.organized() || cloud.width != k.width || cloud.height != k.height)
    throw InputError(manifest_file, "an RGB-D pair needs an organized cloud of the intrinsics' size " +
                                        std::to_string(k.width) + "x" + std::to_string(k.height) + " (got " +
                                        std::to_string(cloud.width) + "x" + std::to_string(cloud.height) + ")");
  if (!(k.depth_scale > 0)) throw InputError(manifest_file, "depth_scale must be positive");
  RgbdFiles files = rgbdFilesFor(manifest_file);
  const bool labels = options.write_labels && !cloud.labels.empty();
  if (!labels) files.label.clear();

  cv::Mat color(k.height, k.width, CV_8UC3), depth(k.height, k.width, CV_16UC1), label;
  if (labels) label.create(k.height, k.width, CV_8UC1);
  const double max_units = std::numeric_limits<std::uint16_t>::max();
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * k.width + u;
      const Rgb& c = cloud.colors[i];
      color.at<cv::Vec3b>(v, u) = cv::Vec3b(c[2], c[1], c[0]);  // OpenCV is BGR
      const Eigen::Vector3f& p = cloud.points[i];
      const double units = isFinitePoint(p) ? std::round(p.z() / k.depth_scale) : 0.0;
      depth.at<std::uint16_t>(v, u) = (units >= 1.0 && units <= max_units) ? static_cast<std::uint16_t>(units) : 0;
      if (labels) label.at<std::uint8_t>(v, u) = static_cast<std::uint8_t>(std::min<int>(cloud.labels[i], 255));
    }
  }
  writeFileAtomic(files.color, pngBytes(color, files.color));
  writeFileAtomic(files.depth, pngBytes(depth, files.depth));
  if (labels) writeFileAtomic(files.label, pngBytes(label, files.label));
  writeIntrinsics(k, files.intrinsics);

  auto name = [](const std::string& path) { return fs::path(path).filename().string(); };
  json manifest{{"color", name(files.color)}, {"depth", name(files.depth)}, {"intrinsics", name(files.intrinsics)}};
  if (labels) manifest["label"] = name(files.label);
  if (options.up) manifest["up"] = json::array({options.up->x(), options.up->y(), options.up->z()});
  // The manifest goes last: it only ever names files that already exist.
  writeFileAtomic(files.manifest, manifest.dump(2) + "\n");
  return files;
}

void writeCloud(const Cloud& cloud, const std::string& file, CloudFormat format, const PcdWriteOptions& pcd,
                const RgbdWriteOptions* rgbd) {
  switch (format) {
    case CloudFormat::PcdAscii:
    case CloudFormat::PcdBinary:
    case CloudFormat::PcdCompressed:
      writePcd(cloud, file, format, pcd);
      return;
    case CloudFormat::PlyAscii:
      writePly(cloud, file, false, pcd.write_labels);
      return;
    case CloudFormat::PlyBinary:
      writePly(cloud, file, true, pcd.write_labels);
      return;
    case CloudFormat::Rgbd:
      if (!rgbd) throw InputError(file, "writing an RGB-D pair needs intrinsics");
      writeRgbd(cloud, file, *rgbd);
      return;
  }
}

}  // namespace cutpoint
