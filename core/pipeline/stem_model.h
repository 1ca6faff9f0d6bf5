// Beyond the paper: the main stem near a target, as a near-vertical cylinder
// fitted to the non-tomato dense voxels around the fruit. A peduncle that
// touches the stem merges with it in every slice; with the stem's surface
// known, the peduncle is what leaves it, and a "stem cut" is a cut within
// its radius (docs/method.md, "Stem model").
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "cutpoint/pipeline/config.h"
#include "cutpoint/pipeline/voxel_grid.h"

namespace cutpoint {

struct StemModel {
  bool found = false;
  std::string reason;                                   // why not, when not found
  Eigen::Vector3f point = Eigen::Vector3f::Zero();      // on the estimated axis
  Eigen::Vector3f direction = Eigen::Vector3f::Zero();  // unit, against gravity
  float radius = 0.f;                                   // from the visible band's half-width
  float length = 0.f;                                   // extent of the inliers along the axis
  int inliers = 0;                                      // candidate voxels in the fitted band

  // Distance from `p` to the axis.
  float distance(const Eigen::Vector3f& p) const;
  // Distance from `p` to the fitted surface (negative inside the stem).
  float surfaceDistance(const Eigen::Vector3f& p) const { return distance(p) - radius; }
  // The distance from the fitted surface across the line of sight only:
  // from the camera's ray through `p` (the camera at the origin) to the axis,
  // less the radius; negative where p lies on the stem's silhouette, in front
  // of it or behind it.
  float silhouetteDistance(const Eigen::Vector3f& p) const;
  // Whether `p` lies nearer the camera (at the origin) than the axis where
  // the camera's ray through `p` passes closest to it.
  bool inFrontOfAxis(const Eigen::Vector3f& p) const;
  // Position of `p` along the axis, from `point`.
  float along(const Eigen::Vector3f& p) const;
};

// RANSAC over lines through pairs of candidate voxel centroids that lean at
// most stem_max_tilt_deg from `up`: a hypothesis scores the voxels in a band
// (stem_band_half_width across the line of sight, stem_band_depth along it)
// less twice those in the fuller of the two equally wide shells beside it: a
// leaf fills a shell (both inside it, one along its edge), a stem neither.
// The best line is refitted to its inliers, then twice to those within
// stem_refit_band_depth of the refitted line along the line of sight; the
// radius is the band's half-width, and the axis lies that far behind the
// visible surface.
// Deterministic in `seed`.
StemModel fitStem(const VoxelGrid& dense, const std::vector<int>& candidates, const Eigen::Vector3f& up,
                  const Eigen::Vector3f& view_axis, const DetectorConfig& config, std::uint32_t seed);

}  // namespace cutpoint
