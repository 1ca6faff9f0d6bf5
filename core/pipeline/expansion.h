// Step 3 (paper 3.3): from a cluster's dense voxels, grow over every adjacent
// dense voxel whatever its colour, but only by steps that do not go down, and
// only inside a box above the fruit top.
#pragma once
#include <Eigen/Core>
#include <vector>

#include "cutpoint/pipeline/config.h"
#include "cutpoint/pipeline/voxel_grid.h"
#include "cutpoint/pipeline/voxel_neighbours.h"

namespace cutpoint {

// Dense voxels whose centre lies in one of the cluster's sparse voxels.
std::vector<int> denseVoxelsOfCluster(const VoxelGrid& sparse, const VoxelGrid& dense,
                                      const std::vector<int>& cluster_sparse_voxels);

struct Expansion {
  std::vector<int> voxels;      // dense voxel ids: the cluster's first, grown ones after
  int cluster_voxel_count = 0;  // how many of `voxels` are the cluster's own
};

// The growth cylinders of many fruit tops at once (each widened by
// `margin`: heights from -growth_floor_below_top to max_growth_height along
// up, radius max_growth_radius), for asking whether a position lies in any.
// A real frame has a hundred clusters and tens of thousands of sparse
// voxels to ask about, so each cylinder also has a bounding sphere, and the
// spheres are sorted along the cloud axis most across `up`: a position tests
// only the cylinders whose spheres span its coordinate on that axis, and of
// those only the ones whose sphere holds it.
class GrowthCylinders {
 public:
  GrowthCylinders(const std::vector<Eigen::Vector3f>& fruit_tops, const Eigen::Vector3f& up,
                  const DetectorConfig& config, float margin);
  bool contain(const Eigen::Vector3f& p) const;

 private:
  struct Cylinder {
    Eigen::Vector3f fruit_top, sphere_center;
  };
  Eigen::Vector3f up_;
  float floor_, ceiling_, radius_;  // heights along up from the fruit top, and the radius
  int axis_ = 0;                    // the sort axis
  float sphere_radius_ = 0.f;
  std::vector<Cylinder> cylinders_;  // by sphere_center[axis_]
  // The box around all the spheres: most of a frame's sparse voxels (its
  // background) lie outside it, where the window along axis_ alone still
  // held several cylinders to test.
  Eigen::Vector3f box_lo_, box_hi_;
};

Expansion expandUpward(const VoxelGrid& dense, const std::vector<int>& cluster_dense_voxels,
                       const Eigen::Vector3f& fruit_top, const Eigen::Vector3f& up, const DetectorConfig& config);
// The same, reading the neighbours from lists kept across a frame's targets
// (listed to at least config.occlusionBridgeSteps()).
Expansion expandUpward(VoxelNeighbours& dense_neighbours, const std::vector<int>& cluster_dense_voxels,
                       const Eigen::Vector3f& fruit_top, const Eigen::Vector3f& up, const DetectorConfig& config);

}  // namespace cutpoint
