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

float chromaticityGap(const VoxelGrid& grid, const std::vector<int>& a, const std::vector<int>& b) {
  const Eigen::Vector3f ca = voxelChromaticity(grid, a), cb = voxelChromaticity(grid, b);
  return ca.isZero() || cb.isZero() ? 0.f : (ca - cb).norm();
}

}  // namespace cutpoint
