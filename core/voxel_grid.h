// Step 1 (paper 3.1): a sparse voxel grid over a cloud. Each voxel knows its
// integer coordinates, the indices of its points and its mean colour; its 26
// neighbours are found in constant time through a hash of the coordinates.
// All grids share the origin (0,0,0), so a dense voxel lies inside the sparse
// voxel that contains its centre.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <tsl/robin_map.h>
#include <vector>

#include "cloud.h"

namespace cutpoint {

class VoxelGrid {
 public:
  VoxelGrid() = default;
  // Voxelizes the finite points of `cloud` (or, with `point_subset`, only those
  // indices). Voxels with fewer than `min_points` points are dropped. Points
  // whose voxel coordinate would not fit (|coordinate| / size >= 2^20) are
  // skipped and counted in skippedPoints().
  static VoxelGrid build(const Cloud& cloud, float voxel_size, int min_points,
                         const std::vector<int>* point_subset = nullptr);

  float voxelSize() const { return size_; }
  int size() const { return static_cast<int>(coords_.size()); }
  bool empty() const { return coords_.empty(); }
  const Eigen::Vector3i& coord(int v) const { return coords_[v]; }
  Eigen::Vector3f center(int v) const { return (coords_[v].cast<float>().array() + 0.5f) * size_; }
  const Eigen::Vector3f& centroid(int v) const { return centroids_[v]; }  // mean of its points
  const Rgb& meanColor(int v) const { return colors_[v]; }
  int pointCount(int v) const { return offsets_[v + 1] - offsets_[v]; }
  const int* pointsBegin(int v) const { return indices_.data() + offsets_[v]; }
  const int* pointsEnd(int v) const { return indices_.data() + offsets_[v + 1]; }
  std::size_t skippedPoints() const { return skipped_; }

  // Index of the voxel at integer coordinates `c`, or -1.
  int find(const Eigen::Vector3i& c) const;
  // Voxel holding metric position `p`, or -1.
  int findPoint(const Eigen::Vector3f& p) const;
  Eigen::Vector3i coordOf(const Eigen::Vector3f& p) const;

  // Calls f(neighbour_index) for each existing voxel among the 26 neighbours.
  template <class F>
  void forEachNeighbour(int v, F&& f) const {
    const Eigen::Vector3i c = coords_[v];
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if (dx == 0 && dy == 0 && dz == 0) continue;
          const int n = find(c + Eigen::Vector3i(dx, dy, dz));
          if (n >= 0) f(n);
        }
  }
  std::vector<int> neighbours(int v) const;

  static constexpr int kCoordLimit = 1 << 20;

 private:
  // libstdc++ hashes integers to themselves; the map's power-of-two buckets
  // would then see only the low (z) bits of a packed key, so mix them.
  struct KeyHash {
    std::size_t operator()(std::uint64_t k) const {
      k ^= k >> 33;
      k *= 0xff51afd7ed558ccdULL;
      k ^= k >> 33;
      return static_cast<std::size_t>(k);
    }
  };
  static std::uint64_t pack(const Eigen::Vector3i& c);
  float size_ = 0.f;
  std::vector<Eigen::Vector3i> coords_;
  std::vector<Eigen::Vector3f> centroids_;
  std::vector<Rgb> colors_;
  std::vector<int> offsets_{0};  // CSR into indices_
  std::vector<int> indices_;
  tsl::robin_map<std::uint64_t, int, KeyHash> lookup_;
  std::size_t skipped_ = 0;
};

}  // namespace cutpoint
