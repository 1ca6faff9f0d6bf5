#include "cutpoint/pipeline/voxel_chroma.h"

namespace cutpoint {

Eigen::Vector3f voxelChromaticity(const VoxelGrid& grid, const std::vector<int>& voxels) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int v : voxels) {
    const Rgb& c = grid.meanColor(v);
    sum += grid.pointCount(v) * Eigen::Vector3d(c[0], c[1], c[2]);
  }
  const double total = sum.sum();
  return total > 0.0 ? Eigen::Vector3f((sum / total).cast<float>()) : Eigen::Vector3f::Zero();
}

float chromaticityGap(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  return a.isZero() || b.isZero() ? 0.f : (a - b).norm();
}

}  // namespace cutpoint
