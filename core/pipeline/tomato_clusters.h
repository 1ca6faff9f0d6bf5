// Step 2 (paper 3.2): SVM colour labels on sparse voxels, then region growing
// over adjacent tomato voxels into clusters; tiny clusters are dropped.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "cutpoint/pipeline/color_model.h"
#include "cutpoint/pipeline/voxel_grid.h"

namespace cutpoint {

struct TomatoCluster {
  std::vector<int> sparse_voxels;
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
  Eigen::Vector3f fruit_top = Eigen::Vector3f::Zero();  // its highest point along up
  int fruit_top_point = -1;                             // index into the cloud
  // Further fruit tops (second_top_min_distance, fruit_tops.h), cloud
  // indices, highest first.
  std::vector<int> other_top_points;
};

std::vector<std::uint8_t> classifyVoxels(const VoxelGrid& grid, const ColorModel& model);

// Region growing from every unvisited tomato voxel, in index order (the paper
// picks seeds at random; the result is the same partition either way).
// `voxel_cluster` gets each voxel's cluster index or -1.
// The fruit top is found on points whose own colour `model` calls tomato.
std::vector<TomatoCluster> growTomatoClusters(const Cloud& cloud, const VoxelGrid& grid,
                                              const std::vector<std::uint8_t>& is_tomato, const ColorModel& model,
                                              const Eigen::Vector3f& up, int min_cluster_voxels,
                                              std::vector<int>* voxel_cluster);

}  // namespace cutpoint
