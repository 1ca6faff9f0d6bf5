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
  // Either shell by |l| (band < |l| <= 2 band), then the right one by the
  // sign: for any band the same as band < l <= 2 band and -2 band <= l <
  // -band (negation is exact, and l = 0 or NaN lies in neither).
  int in = 0, shell = 0, right = 0;
  for (int k = 0; k < n; ++k) {
    const float rx = xs[k] - px, ry = ys[k] - py, rz = zs[k] - pz;
    const bool in_depth = !(std::abs(dotAsEigen(rx, ry, rz, dx, dy, dz)) > depth_band);
    const float l = dotAsEigen(rx, ry, rz, lx, ly, lz), a = std::abs(l);
    const bool in_shell = in_depth & (a > band) & (a <= shell_edge);
    in += in_depth & (a <= band);
    shell += in_shell;
    right += in_shell & (l > 0.f);
  }
  BandCounts counts;
  counts.in = in;
  counts.left = shell - right;
  counts.right = right;
  return counts;
}

}  // namespace cutpoint
