// Writing captures in every format the loaders accept (docs/format.md "Inputs"): PCD
// (ascii, binary, binary_compressed), PLY (ascii, binary_little_endian) and
// RGB-D pairs with their `NAME.rgbd.json` manifest. Every file is written
// atomically (temp file + rename), so a failed write never leaves a
// half-written capture; failures throw InputError naming the file.
#pragma once
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "cutpoint/io/cloud.h"
#include "cutpoint/io/cloud_io.h"

namespace cutpoint {

enum class CloudFormat { PcdAscii, PcdBinary, PcdCompressed, PlyAscii, PlyBinary, Rgbd };

// "pcd-ascii" | "pcd-binary" | "pcd-compressed" | "ply-ascii" | "ply-binary" |
// "rgbd"; throws InputError(origin, ...) for anything else.
CloudFormat parseCloudFormat(const std::string& name, const std::string& origin = "--format");
std::string cloudFormatName(CloudFormat format);
// ".pcd", ".ply" or ".rgbd.json": what a capture in `format` is named.
std::string cloudFormatExtension(CloudFormat format);

struct PcdWriteOptions {
  // Organized clouds keep WIDTH x HEIGHT and their NaN points; false drops
  // every non-finite point and writes WIDTH = points, HEIGHT = 1.
  bool keep_organized = true;
  bool write_labels = true;  // a `label` field (uint16) when cloud.labels is filled
};

// PCD v0.7 with fields x y z rgb [label], as PCL writes them: rgb is the packed
// float (TYPE F) in binary bodies and the packed integer (TYPE U) in ascii.
void writePcd(const Cloud& cloud, const std::string& file, CloudFormat format, const PcdWriteOptions& options = {});

// PLY 1.0 (ascii or binary_little_endian): x y z float, red green blue uchar
// and, when cloud.labels is filled and write_labels is set, `label` ushort.
// PLY has no organized layout: only finite points are written.
void writePly(const Cloud& cloud, const std::string& file, bool binary, bool write_labels = true);

struct RgbdWriteOptions {
  Intrinsics intrinsics;              // width/height must match the organized cloud
  std::optional<Eigen::Vector3f> up;  // stored in the manifest when given
  bool write_labels = true;           // NAME.label.png (uint8) when cloud.labels is filled
};

// The files of one RGB-D capture, all beside the manifest.
struct RgbdFiles {
  std::string manifest, color, depth, intrinsics, label;  // label empty if not written
};

// File names for a manifest `DIR/NAME.rgbd.json`: DIR/NAME.color.png,
// NAME.depth.png, NAME.intrinsics.json, NAME.label.png.
RgbdFiles rgbdFilesFor(const std::string& manifest_file);

// Writes an organized cloud as an RGB-D pair. Each point's z becomes the depth
// pixel (round(z / depth_scale), 0 where the point is NaN or out of the 16-bit
// range); the colour image takes every pixel's colour, NaN points included.
// x and y are not stored: the loader reprojects them through the intrinsics,
// so they are exact only for clouds whose points lie on their pixel's ray.
RgbdFiles writeRgbd(const Cloud& organized, const std::string& manifest_file, const RgbdWriteOptions& options);

// Writes `intrinsics` as the JSON the loaders read (`width height fx fy cx cy
// depth_scale`).
void writeIntrinsics(const Intrinsics& intrinsics, const std::string& file);

// Dispatches on `format`; `rgbd` is required for CloudFormat::Rgbd.
void writeCloud(const Cloud& cloud, const std::string& file, CloudFormat format, const PcdWriteOptions& pcd = {},
                const RgbdWriteOptions* rgbd = nullptr);

}  // namespace cutpoint
