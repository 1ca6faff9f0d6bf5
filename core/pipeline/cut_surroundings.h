// Beyond the paper (far targets): whether a cut lies inside a surface. From
// 0.7 m on, a leaf's face gives a voxel chain from a fruit to a stem as
// clean as a peduncle's; what tells them apart lies beside the chain. A
// peduncle is a strip a few pixels wide with the scene behind it deeper on
// both sides; a leaf goes on at the cut's depth, or nearer, on one side at
// least (the real frames: all three cuts made beyond 0.75 m without this
// test lay on leaf pixels). Read on the organized image grid, where the
// pixels beside the cut are at hand whatever the dense grid kept.
#pragma once
#include <Eigen/Core>

#include "cutpoint/io/cloud.h"
#include "cutpoint/pipeline/config.h"
#include "cutpoint/pipeline/stem_model.h"

namespace cutpoint {

// The pinhole projection of an organized cloud, read from its own points:
// x/z and y/z of a back-projected pixel do not depend on its depth, so the
// two finite pixels farthest apart on a row (a column) give fx and cx (fy
// and cy) exactly.
struct PixelProjection {
  bool valid = false;
  float fx = 0, fy = 0, cx = 0, cy = 0;
  static PixelProjection of(const Cloud& cloud);
  Eigen::Vector2f pixel(const Eigen::Vector3f& p) const { return {fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy}; }
};

struct SurfaceBeside {
  int sampled_left = 0, open_left = 0;  // pixels sampled on each side, and those deeper than the cut or empty
  int sampled_right = 0, open_right = 0;
  bool inside_surface = false;  // a side not open enough
};

// Samples the pixels from `offset` to `offset` + surface_test_band beside
// `center` along `width_axis`, on both sides, at three places along `along`
// (-band, 0, +band). A sample is open where the sensor has no return or its
// point lies more than surface_depth_gap behind the cut; samples on the
// fitted stem (within surface_stem_margin of its surface) are left out, as
// the stem beside a cut near it is no surface the peduncle lies in; beside a
// cut on the stem's silhouette (a peduncle crossing in front of it, with
// far_front_clearance on), so are the samples on the silhouette, the stem
// behind the peduncle, however far its noisy depth lies off the fit. Inside a
// surface: either side has less than surface_open_share of its samples open.
SurfaceBeside surfaceBeside(const Cloud& cloud, const PixelProjection& projection, const StemModel& stem,
                            const Eigen::Vector3f& center, const Eigen::Vector3f& along,
                            const Eigen::Vector3f& width_axis, float offset, const DetectorConfig& config);

}  // namespace cutpoint
