#include "cutpoint/pipeline/band_count.h"

#include <cmath>

namespace cutpoint {

BandCounts countInBand(const PointColumns& points, const Eigen::Vector3f& p, const Eigen::Vector3f& lateral,
                       const Eigen::Vector3f& depth, float band, float depth_band) {
  const float* const xs = points.x.data();
  const float* const ys = points.y.data();
  const float* const zs = points.z.data();
  const int n = points.size();
  const float px = p.x(), py = p.y(), pz = p.z();
  const float lx = lateral.x(), ly = lateral.y(), lz = lateral.z();
  const float dx = depth.x(), dy = depth.y(), dz = depth.z();
  const float shell_edge = 2.f * band;
  // Counted without branches: which band a voxel falls in is a coin toss
  // to the branch predictor, and the loop vectorizes only so.
  int in = 0, left = 0, right = 0;
  for (int k = 0; k < n; ++k) {
    const float rx = xs[k] - px, ry = ys[k] - py, rz = zs[k] - pz;
    const bool in_depth = !(std::abs(dotAsEigen(rx, ry, rz, dx, dy, dz)) > depth_band);
    const float l = dotAsEigen(rx, ry, rz, lx, ly, lz);
    in += in_depth & (std::abs(l) <= band);
    right += in_depth & (l > band) & (l <= shell_edge);
    left += in_depth & (l < -band) & (l >= -shell_edge);
  }
  BandCounts counts;
  counts.in = in;
  counts.left = left;
  counts.right = right;
  return counts;
}

}  // namespace cutpoint
