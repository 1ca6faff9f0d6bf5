// Each voxel's bridged neighbours (VoxelGrid::forEachBridgedNeighbour),
// listed the first time a step asks for them and kept for the frame. On a
// real frame with the far steps the growths of step 3 pop 36 thousand dense
// voxels for 24 thousand distinct ones (a cluster's further tops, and
// clusters on one leaf, grow over the same voxels), and every voxel of a
// traced region is one its growth listed already: the nine column look-ups
// and walks behind a voxel's neighbours were most of the growth's time.
#pragma once
#include <algorithm>
#include <cstdlib>
#include <stdexcept>
#include <vector>

#include "cutpoint/pipeline/voxel_grid.h"

namespace cutpoint {

class VoxelNeighbours {
 public:
  // Lists at `max_depth_steps` (forEachBridgedNeighbour's depth_steps); a
  // step may then ask for any reach up to it.
  VoxelNeighbours(const VoxelGrid& grid, int max_depth_steps);

  const VoxelGrid& grid() const { return grid_; }
  int maxDepthSteps() const { return max_depth_steps_; }

  // As grid().forEachBridgedNeighbour(v, depth_steps, f), in its order, for
  // depth_steps up to maxDepthSteps(): a voxel across a gap is the one the
  // widest reach found in its column, kept where it lies within this reach.
  template <class F>
  void forEachBridged(int v, int depth_steps, F&& f) {
    if (depth_steps > max_depth_steps_) throw std::logic_error("VoxelNeighbours: depth_steps beyond the listed reach");
    if (first_[v] < 0) list(v);
    const int reach = 1 + std::max(depth_steps, 0);  // |dz| of a direct voxel is at most 1
    // The bounds held in locals: f writes memory, and end_[v] was read again
    // after each call (a listed voxel's bounds never change).
    for (int k = first_[v], end = end_[v]; k < end; ++k)
      if (entries_[k].dz <= reach) f(entries_[k].id);
  }

 private:
  struct Entry {
    int id;
    int dz;  // |z| steps from the voxel: at most 1 for a direct neighbour
  };
  // A voxel's most entries: three direct voxels in each of eight columns
  // and two in its own, or two across a gap in a column instead.
  static constexpr int kMostEntries = 8 * 3 + 2;
  void list(int v);
  const VoxelGrid& grid_;
  int max_depth_steps_;
  std::vector<int> first_, end_;  // per voxel, into entries_; first_ -1 until listed
  std::vector<Entry> entries_;
};

}  // namespace cutpoint
