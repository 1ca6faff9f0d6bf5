// Loading captures (SPEC "Inputs every loader accepts"): PCD (ascii, binary,
// binary_compressed), PLY (ascii, binary_little_endian), RGB-D pairs and
// `NAME.rgbd.json` manifests. Every failure is an InputError naming the file.
#pragma once
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "cutpoint/io/cloud.h"

namespace cutpoint {

struct Intrinsics {
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  double depth_scale = 0.001;  // metres per depth unit
};

struct Capture {
  Cloud cloud;
  std::optional<Eigen::Vector3f> up;  // from a manifest, if it carries one
};

Intrinsics loadIntrinsics(const std::string& file);
Cloud loadPcd(const std::string& file);
Cloud loadPly(const std::string& file);
Cloud loadRgbd(const std::string& color_file, const std::string& depth_file, const Intrinsics& intrinsics,
               const std::string& intrinsics_file = "");
// Dispatches on the name: *.pcd, *.ply, *.rgbd.json.
Capture loadCapture(const std::string& file);

bool isCaptureFile(const std::string& file);
// Every capture file in `folder` (not recursive), sorted by name.
std::vector<std::string> listCaptures(const std::string& folder);
// "scene_003" for "dir/scene_003.pcd" or "dir/scene_003.rgbd.json".
std::string captureStem(const std::string& file);

}  // namespace cutpoint
