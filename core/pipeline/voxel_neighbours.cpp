#include "cutpoint/pipeline/voxel_neighbours.h"

namespace cutpoint {

namespace {
// Room reserved up front: a surface voxel has about a dozen neighbours and
// a frame's steps list about two thirds of the dense voxels (real frames).
constexpr std::size_t kExpectedEntriesPerVoxel = 8;
}  // namespace

VoxelNeighbours::VoxelNeighbours(const VoxelGrid& grid, int max_depth_steps)
    : grid_(grid),
      max_depth_steps_(std::max(max_depth_steps, 0)),
      first_(static_cast<std::size_t>(grid.size()), -1),
      end_(static_cast<std::size_t>(grid.size()), -1) {
  entries_.reserve(static_cast<std::size_t>(grid.size()) * kExpectedEntriesPerVoxel);
}

void VoxelNeighbours::list(int v) {
  // Gathered on the stack, then appended at once: a push_back each stored
  // the vector's end and checked its room for every entry.
  Entry found[kMostEntries];
  int count = 0;
  const int z = grid_.coord(v).z();
  grid_.forEachBridgedNeighbourAt(v, max_depth_steps_, [&](int n, int n_z) {
    found[count++] = {n, std::abs(n_z - z)};
  });
  first_[v] = static_cast<int>(entries_.size());
  entries_.insert(entries_.end(), found, found + count);
  end_[v] = static_cast<int>(entries_.size());
}

}  // namespace cutpoint
