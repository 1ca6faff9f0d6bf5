// Loading captures (docs/format.md "Inputs"): PCD (ascii, binary,
// binary_compressed), PLY (ascii, binary_little_endian), RGB-D pairs and
// `NAME.rgbd.json` manifests. Every failure is an InputError naming the file
// (and, in text bodies, the line). docs/loaders.md has the reading rules
// where files from other tools are ambiguous:
// - float colour channels (PLY `float red`, PCD `r g b` of TYPE F) are on a
//   0..1 scale when no value in the file exceeds 1.0, else on 0..255: one
//   rule per file, never per value;
// - integer text in a packed `rgb` field declared TYPE F is the packed
//   integer it reads as, with a warning;
// - a binary body must be as long as its header says (a PCD may end in the
//   zero padding PCL's writer adds).
#pragma once
#include <Eigen/Core>
#include <functional>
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

// Warnings about files that load but were read by a guess (see above). The
// default handler prints `warning: FILE: MESSAGE` on stderr; returns the
// handler it replaces. Calls are serialized.
using LoadWarningHandler = std::function<void(const std::string& file, const std::string& message)>;
LoadWarningHandler setLoadWarningHandler(LoadWarningHandler handler);

// Our JSON (`width height fx fy cx cy [depth_scale]`, depth_scale in metres
// per depth unit) or Open3D's PinholeCameraIntrinsic JSON (`width height
// intrinsic_matrix`: 9 values, column-major).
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
