// Step 1 (paper 3.1): a sparse voxel grid over a cloud. Each voxel knows its
// integer coordinates, the indices of its points and its mean colour; its 26
// neighbours are found in constant time through a hash of the coordinates.
// All grids share the origin (0,0,0), so a dense voxel lies inside the sparse
// voxel that contains its centre.
//
// Voxel ids are in first-seen order (the voxel of the lowest point index
// first) and each voxel's points are in index order, so every step after this
// one sees the same ids whatever the cloud's layout.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <vector>

#include "cutpoint/io/cloud.h"

namespace cutpoint {

class VoxelGrid {
 public:
  VoxelGrid() = default;
  // Voxelizes the finite points of `cloud` (or, with `point_subset`, only those
  // indices). Voxels with fewer than `min_points` points are dropped. Points
  // whose voxel coordinate would not fit (|coordinate| / size >= 2^20) are
  // skipped and counted in skippedPoints().
  // Points with z beyond `max_range` are left out (and not counted skipped).
  // `numbering` picks how voxels are found (Auto: a radix sort of packed
  // keys when they fit in 64 bits, else a hash table); the grid is the same.
  enum class Numbering { Auto, Sort, Hash };
  static VoxelGrid build(const Cloud& cloud, float voxel_size, int min_points,
                         const std::vector<int>* point_subset = nullptr,
                         float max_range = std::numeric_limits<float>::infinity(),
                         Numbering numbering = Numbering::Auto);

  float voxelSize() const { return size_; }
  int size() const { return static_cast<int>(coords_.size()); }
  bool empty() const { return coords_.empty(); }
  const Eigen::Vector3i& coord(int v) const { return coords_[v]; }
  Eigen::Vector3f center(int v) const { return (coords_[v].cast<float>().array() + 0.5f) * size_; }
  const Eigen::Vector3f& centroid(int v) const { return centroids_[v]; }  // mean of its points
  const Rgb& meanColor(int v) const { return colors_[v]; }
  const std::vector<Rgb>& meanColors() const { return colors_; }  // by voxel
  int pointCount(int v) const { return offsets_[v + 1] - offsets_[v]; }
  const int* pointsBegin(int v) const { return indices_.data() + offsets_[v]; }
  const int* pointsEnd(int v) const { return indices_.data() + offsets_[v + 1]; }
  std::size_t skippedPoints() const { return skipped_; }

  // Index of the voxel at integer coordinates `c`, or -1.
  int find(const Eigen::Vector3i& c) const {
    if (table_.empty() || !inRange(c)) return -1;
    const std::uint64_t key = pack(c);
    const std::size_t mask = table_.size() - 1;
    for (std::size_t s = slotOf(key, shift_);; s = (s + 1) & mask) {
      const Slot& slot = table_[s];
      if (slot.key == key) return slot.id;
      if (slot.key == kEmptyKey) return -1;
    }
  }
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

  // The 26 neighbours, plus voxels across a depth gap: from one view, a
  // surface seen just beside another but further along the line of sight
  // (grid z, the camera's view axis) is often joined to it behind what the
  // camera sees, as a peduncle leaving the back of a fruit. For each of the
  // nine columns (dx, dy) whose three direct voxels (dz = -1..1) are all
  // empty, the nearest voxel within `depth_steps` further along z on either
  // side counts as a neighbour. depth_steps = 0 is the plain 26-neighbourhood.
  template <class F>
  void forEachBridgedNeighbour(int v, int depth_steps, F&& f) const {
    const Eigen::Vector3i c = coords_[v];
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        bool direct = false;
        for (int dz = -1; dz <= 1; ++dz) {
          if (dx == 0 && dy == 0 && dz == 0) continue;
          const int n = find(c + Eigen::Vector3i(dx, dy, dz));
          if (n >= 0) {
            direct = true;
            f(n);
          }
        }
        if (direct || depth_steps <= 0) continue;
        for (int side = -1; side <= 1; side += 2)
          for (int k = 2; k <= depth_steps + 1; ++k) {
            const int n = find(c + Eigen::Vector3i(dx, dy, side * k));
            if (n >= 0) {
              f(n);
              break;
            }
          }
      }
  }

  static constexpr int kCoordLimit = 1 << 20;

 private:
  static constexpr int kBits = 21;
  static bool inRange(const Eigen::Vector3i& c) {
    return (c.array() >= -kCoordLimit).all() && (c.array() < kCoordLimit).all();
  }
  // x, y, z biased into 21 bits each; a valid key never has bit 63 set.
  static std::uint64_t pack(const Eigen::Vector3i& c) {
    return (static_cast<std::uint64_t>(c.x() + kCoordLimit) << (2 * kBits)) |
           (static_cast<std::uint64_t>(c.y() + kCoordLimit) << kBits) | static_cast<std::uint64_t>(c.z() + kCoordLimit);
  }
  static Eigen::Vector3i unpack(std::uint64_t key) {
    constexpr std::uint64_t m = (1u << kBits) - 1;
    return Eigen::Vector3i(static_cast<int>((key >> (2 * kBits)) & m) - kCoordLimit,
                           static_cast<int>((key >> kBits) & m) - kCoordLimit, static_cast<int>(key & m) - kCoordLimit);
  }
  // Open addressing with linear probing over packed keys: one 16-byte slot
  // per probe, and Fibonacci hashing so neighbouring keys (which differ in
  // their low bits only) land on unrelated slots.
  struct Slot {
    std::uint64_t key;
    int id;  // -1: a voxel dropped for too few points
  };
  static constexpr std::uint64_t kEmptyKey = ~0ULL;
  static std::size_t slotOf(std::uint64_t key, int shift) {
    return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ULL) >> shift);
  }
  void resetTable(std::size_t min_slots);
  void growTable();
  // The id stored under `key`, or `new_id` after storing it there.
  int findOrInsert(std::uint64_t key, int new_id, std::size_t stored);
  // The two ways to number the voxels (voxel_grid.cpp); both give the same grid.
  static bool buildBySort(VoxelGrid& grid, const Cloud& cloud, int min_points, const int* subset, std::size_t n,
                          float max_range);
  static void buildByHash(VoxelGrid& grid, const Cloud& cloud, int min_points, const int* subset, std::size_t n,
                          float max_range);
  void fillPointsAndMeans(const Cloud& cloud);
  float size_ = 0.f;
  std::vector<Eigen::Vector3i> coords_;
  std::vector<Eigen::Vector3f> centroids_;
  std::vector<Rgb> colors_;
  std::vector<int> offsets_{0};  // CSR into indices_
  std::vector<int> indices_;
  std::vector<Slot> table_;  // power-of-two size, at most half full
  int shift_ = 64;           // 64 - log2(table_.size())
  std::size_t skipped_ = 0;
};

}  // namespace cutpoint
