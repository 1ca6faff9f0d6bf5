#include "cutpoint/pipeline/expansion.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cutpoint/pipeline/voxel_scratch.h"

namespace cutpoint {

std::vector<int> denseVoxelsOfCluster(const VoxelGrid& sparse, const VoxelGrid& dense,
                                      const std::vector<int>& cluster_sparse_voxels) {
  // Dense voxel j lies in sparse voxel i when its centre (j + 1/2) * ds falls
  // in [i * ss, (i + 1) * ss): j from ceil(i * ss / ds - 1/2) up to the next.
  const double ratio = static_cast<double>(sparse.voxelSize()) / dense.voxelSize();
  std::vector<int> out;
  for (int s : cluster_sparse_voxels) {
    const Eigen::Vector3i c = sparse.coord(s);
    Eigen::Vector3i lo, hi;
    for (int a = 0; a < 3; ++a) {
      lo[a] = static_cast<int>(std::ceil(c[a] * ratio - 0.5));
      hi[a] = static_cast<int>(std::ceil((c[a] + 1) * ratio - 0.5));  // exclusive
    }
    dense.forEachInBox(lo, hi, [&](int d) { out.push_back(d); });
  }
  return out;
}

namespace {
// Added to the spheres' radius: the cylinder test's rounding (about 1e-7 m
// at these sizes) must never put a position in a cylinder but outside its
// sphere.
constexpr float kSphereRoundingSlack = 1e-3f;
}  // namespace

GrowthCylinders::GrowthCylinders(const std::vector<Eigen::Vector3f>& fruit_tops, const Eigen::Vector3f& up,
                                 const DetectorConfig& config, float margin)
    : up_(up),
      floor_(-config.growth_floor_below_top - margin),
      ceiling_(config.max_growth_height + margin),
      radius_(config.max_growth_radius + margin) {
  for (int a = 1; a < 3; ++a)
    if (std::abs(up_[a]) < std::abs(up_[axis_])) axis_ = a;
  const float half_height = 0.5f * (ceiling_ - floor_);
  sphere_radius_ = std::sqrt(half_height * half_height + radius_ * radius_) + kSphereRoundingSlack;
  box_lo_ = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity());
  box_hi_ = -box_lo_;
  for (const Eigen::Vector3f& top : fruit_tops) {
    cylinders_.push_back({top, top + (floor_ + half_height) * up_});
    box_lo_ = box_lo_.cwiseMin(cylinders_.back().sphere_center - Eigen::Vector3f::Constant(sphere_radius_));
    box_hi_ = box_hi_.cwiseMax(cylinders_.back().sphere_center + Eigen::Vector3f::Constant(sphere_radius_));
  }
  std::sort(cylinders_.begin(), cylinders_.end(),
            [&](const Cylinder& a, const Cylinder& b) { return a.sphere_center[axis_] < b.sphere_center[axis_]; });
}

bool GrowthCylinders::contain(const Eigen::Vector3f& p) const {
  // Outside the box is outside every sphere: the spheres' slack (1 mm) is far
  // above the box's rounding.
  if ((p.array() < box_lo_.array()).any() || (p.array() > box_hi_.array()).any()) return false;
  const auto first = std::lower_bound(cylinders_.begin(), cylinders_.end(), p[axis_] - sphere_radius_,
                                      [&](const Cylinder& c, float lowest) { return c.sphere_center[axis_] < lowest; });
  for (auto c = first; c != cylinders_.end() && c->sphere_center[axis_] <= p[axis_] + sphere_radius_; ++c) {
    if ((p - c->sphere_center).squaredNorm() > sphere_radius_ * sphere_radius_) continue;
    const Eigen::Vector3f rel = p - c->fruit_top;
    const float h = rel.dot(up_);
    if (h >= floor_ && h <= ceiling_ && (rel - h * up_).norm() <= radius_) return true;
  }
  return false;
}

Expansion expandUpward(const VoxelGrid& dense, const std::vector<int>& cluster_dense_voxels,
                       const Eigen::Vector3f& fruit_top, const Eigen::Vector3f& up, const DetectorConfig& config) {
  VoxelNeighbours neighbours(dense, config.occlusionBridgeSteps());
  return expandUpward(neighbours, cluster_dense_voxels, fruit_top, up, config);
}

Expansion expandUpward(VoxelNeighbours& dense_neighbours, const std::vector<int>& cluster_dense_voxels,
                       const Eigen::Vector3f& fruit_top, const Eigen::Vector3f& up, const DetectorConfig& config) {
  const VoxelGrid& dense = dense_neighbours.grid();
  Expansion result;
  result.voxels = cluster_dense_voxels;
  result.cluster_voxel_count = static_cast<int>(cluster_dense_voxels.size());
  // A voxel's state for this growth: not yet seen, taken, or outside the
  // growth cylinder. Whether a voxel lies in the cylinder depends on the
  // voxel alone, so one outside is remembered as such: a leaf's edge voxel
  // is a neighbour of several taken voxels, and the test cost more than the
  // look-up.
  constexpr int kUnseen = 0, kTaken = 1, kOutside = 2;
  VoxelScratch state(dense.size(), kUnseen);
  for (int v : cluster_dense_voxels) state.set(v, kTaken);

  const float floor_height = -config.growth_floor_below_top;
  const float radius2 = config.max_growth_radius * config.max_growth_radius;
  auto admissible = [&](int n) {
    const Eigen::Vector3f rel = dense.center(n) - fruit_top;
    const float h = rel.dot(up);
    if (h < floor_height || h > config.max_growth_height) return false;
    return (rel - h * up).squaredNorm() <= radius2;
  };
  // Seeds are the cluster's voxels. With growth_steps_never_down a step may
  // go up or sideways but not down (a millionth of a voxel absorbs rounding).
  const float eps = 1e-6f * dense.voxelSize();
  const int bridge_steps = config.occlusionBridgeSteps();
  std::vector<int> frontier = cluster_dense_voxels;
  while (!frontier.empty()) {
    const int v = frontier.back();
    frontier.pop_back();
    const Eigen::Vector3f cv = dense.center(v);
    dense_neighbours.forEachBridged(v, bridge_steps, [&](int n) {
      if (state.get(n) != kUnseen) return;
      if (config.growth_steps_never_down && (dense.center(n) - cv).dot(up) < -eps) return;
      if (!admissible(n)) {
        state.set(n, kOutside);
        return;
      }
      state.set(n, kTaken);
      result.voxels.push_back(n);
      frontier.push_back(n);
    });
  }
  return result;
}

}  // namespace cutpoint
