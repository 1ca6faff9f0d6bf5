// A captured point cloud as the core sees it: positions in metres in the
// camera's optical frame (x right, y down, z forward) and 8-bit colour.
// Point order is the file's order and is never changed, so point indices
// (labels, picks, traces) stay valid; organized clouds keep NaN points.
#pragma once
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace cutpoint {

using Rgb = std::array<std::uint8_t, 3>;

struct Cloud {
  std::vector<Eigen::Vector3f> points;  // NaN where the sensor had no return
  std::vector<Rgb> colors;              // same length as points
  std::vector<std::uint16_t> labels;    // optional per-point label field (may be empty)
  int width = 0;                        // organized: image width; otherwise points.size()
  int height = 1;                       // organized: image height; otherwise 1
  std::string source;                   // file it came from, for messages
  // Points with finite coordinates, as the loader counted them (0: not
  // counted). A size hint only: the voxel build sizes its per-point buffer
  // by it, and grows the buffer should more points take part.
  std::size_t finite_count = 0;

  std::size_t size() const { return points.size(); }
  bool organized() const { return height > 1; }
  std::size_t countFinite() const;
};

inline bool isFinitePoint(const Eigen::Vector3f& p) { return p.allFinite(); }

}  // namespace cutpoint
