// Step 4 (paper 3.4): slice voxels by planes perpendicular to a search
// direction, split each slice into connected components (the nodes), and link
// nodes of consecutive slices whose voxels touch, from low to high slices.
#pragma once
#include <Eigen/Core>
#include <utility>
#include <vector>

#include "cutpoint/pipeline/voxel_grid.h"

namespace cutpoint {

struct SliceNode {
  int slice = 0;
  std::vector<int> voxels;                           // dense voxel ids
  Eigen::Vector3f center = Eigen::Vector3f::Zero();  // mean of the voxel centroids
  float width = 0.f;                                 // w(n): extent along the width axis (in the slicing plane)
  float distance = 0.f;                              // d(n): |center - fruit top| across the line of sight
  float height = 0.f;                                // (center - fruit top) . up
  double mahalanobis = 0.;                           // D(n), eq. (1)
};

struct SliceGraph {
  Eigen::Vector3f axis = Eigen::Vector3f::Zero();        // search direction (unit)
  Eigen::Vector3f width_axis = Eigen::Vector3f::Zero();  // in the slicing plane, across the view
  Eigen::Vector3f view_axis = Eigen::Vector3f::UnitZ();  // the camera's line of sight
  float thickness = 0.f;
  int slice_count = 0;
  std::vector<int> voxels;                 // the dense voxels sliced (the input)
  std::vector<int> voxel_slice;            // slice of each of `voxels`
  std::vector<int> voxel_node;             // node of each of `voxels`
  std::vector<SliceNode> nodes;            // ordered by slice
  std::vector<std::pair<int, int>> edges;  // (lower slice, higher slice); touching voxels
  std::vector<std::vector<int>> children;  // adjacency of `edges`
  std::vector<int> parent_count;
};

// `voxels` are dense ids; `view_axis` is the camera's viewing direction, used
// to pick the in-plane width axis perpendicular to it.
// Adjacency is VoxelGrid::forEachBridgedNeighbour with `bridge_steps`.
SliceGraph buildSliceGraph(const VoxelGrid& dense, const std::vector<int>& voxels, const Eigen::Vector3f& axis,
                           const Eigen::Vector3f& view_axis, float thickness, int bridge_steps = 0);

// A node's centre (the point-weighted mean of its voxels' centroids) and
// width (the extent of their points along `width_axis`).
void measureCenterAndWidth(const VoxelGrid& dense, const Cloud& cloud, const std::vector<int>& voxels,
                           const Eigen::Vector3f& width_axis, Eigen::Vector3f& center, float& width);

// Fills width, distance and D of every node. Width is measured on the node's
// points (not voxel counts) so it is not quantized to the voxel size.
void measureNodes(SliceGraph& graph, const VoxelGrid& dense, const Cloud& cloud, const Eigen::Vector3f& fruit_top,
                  const Eigen::Vector3f& up, const struct PeduncleStats& stats);

}  // namespace cutpoint
