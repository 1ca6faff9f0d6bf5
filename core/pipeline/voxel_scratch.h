// A voxel-indexed int map the size of a whole grid, reused across calls on
// one thread. Only the entries a call set are reset when it ends, so the
// many small graphs and growths over one large dense grid (a real frame has
// a hundred clusters, three directions each) never pay to clear the grid.
#pragma once
#include <cstddef>
#include <stdexcept>
#include <vector>

namespace cutpoint {

class VoxelScratch {
 public:
  explicit VoxelScratch(std::size_t voxels, int empty = -1) : values_(storage()), empty_(empty) {
    if (in_use()) throw std::logic_error("VoxelScratch is not reentrant");
    in_use() = true;
    if (values_.size() < voxels) values_.resize(voxels, kUnset);
  }
  ~VoxelScratch() {
    for (int v : touched_) values_[v] = kUnset;
    in_use() = false;
  }
  VoxelScratch(const VoxelScratch&) = delete;
  VoxelScratch& operator=(const VoxelScratch&) = delete;

  int get(int voxel) const { return values_[voxel] == kUnset ? empty_ : values_[voxel]; }
  void set(int voxel, int value) {
    if (values_[voxel] == kUnset) touched_.push_back(voxel);
    values_[voxel] = value;
  }

 private:
  static constexpr int kUnset = -2147483647 - 1;
  static std::vector<int>& storage() {
    thread_local std::vector<int> values;
    return values;
  }
  static bool& in_use() {
    thread_local bool flag = false;
    return flag;
  }
  std::vector<int>& values_;
  std::vector<int> touched_;
  int empty_;
};

}  // namespace cutpoint
