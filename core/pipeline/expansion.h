// Step 3 (paper 3.3): from a cluster's dense voxels, grow over every adjacent
// dense voxel whatever its colour, but only by steps that do not go down, and
// only inside a box above the fruit top.
#pragma once
#include <Eigen/Core>
#include <vector>

#include "cutpoint/pipeline/config.h"
#include "cutpoint/pipeline/voxel_grid.h"

namespace cutpoint {

// Dense voxels whose centre lies in one of the cluster's sparse voxels.
std::vector<int> denseVoxelsOfCluster(const VoxelGrid& sparse, const VoxelGrid& dense,
                                      const std::vector<int>& cluster_sparse_voxels);

struct Expansion {
  std::vector<int> voxels;      // dense voxel ids: the cluster's first, grown ones after
  int cluster_voxel_count = 0;  // how many of `voxels` are the cluster's own
};

Expansion expandUpward(const VoxelGrid& dense, const std::vector<int>& cluster_dense_voxels,
                       const Eigen::Vector3f& fruit_top, const Eigen::Vector3f& up, const DetectorConfig& config);

}  // namespace cutpoint
