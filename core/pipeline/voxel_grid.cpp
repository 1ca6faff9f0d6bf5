#include "cutpoint/pipeline/voxel_grid.h"

#include <algorithm>
#include <cmath>

#include "cutpoint/pipeline/voxel_grid_build.h"

namespace cutpoint {

using detail::powerOfTwoAtLeast;

void VoxelGrid::indexColumns(const std::uint64_t* sorted_keys, std::size_t n) {
  std::size_t column_count = 0;
  for (std::size_t g = 0; g < n; ++g)
    column_count += g == 0 || columnKeyOf(sorted_keys[g]) != columnKeyOf(sorted_keys[g - 1]);
  columns_.clear();
  box_columns_.clear();
  if (n > 0 && indexColumnsInBox(sorted_keys, n, column_count)) return;
  const std::size_t slots = powerOfTwoAtLeast(2 * column_count);  // at most half full: short probes
  columns_.assign(slots, Column{kEmptyKey, 0, 0});
  column_shift_ = 64;
  for (std::size_t s = slots; s > 1; s >>= 1) --column_shift_;
  // Slots are computed a few voxels ahead and prefetched: the table may be
  // larger than the cache and every insert would otherwise wait for memory.
  constexpr std::size_t kAhead = 8;
  const std::size_t mask = slots - 1;
  for (std::size_t a = 0; a < n;) {
    const std::uint64_t key = columnKeyOf(sorted_keys[a]);
    if (a + kAhead < n) __builtin_prefetch(&columns_[slotOf(columnKeyOf(sorted_keys[a + kAhead]), column_shift_)], 1);
    std::size_t b = a + 1;
    while (b < n && columnKeyOf(sorted_keys[b]) == key) ++b;
    std::size_t s = slotOf(key, column_shift_);
    while (columns_[s].key != kEmptyKey) s = (s + 1) & mask;
    columns_[s] = {key, static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(b - a)};
    a = b;
  }
}

bool VoxelGrid::indexColumnsInBox(const std::uint64_t* sorted_keys, std::size_t n, std::size_t column_count) {
  // Keys sort by x first: the first and last keys hold the box's x; y from all.
  auto xOf = [](std::uint64_t key) { return static_cast<int>(key >> (2 * kBits)) - kCoordLimit; };
  auto yOf = [](std::uint64_t key) { return static_cast<int>((key >> kBits) & ((1u << kBits) - 1)) - kCoordLimit; };
  int y_lo = yOf(sorted_keys[0]), y_hi = y_lo;
  for (std::size_t g = 1; g < n; ++g) {
    y_lo = std::min(y_lo, yOf(sorted_keys[g]));
    y_hi = std::max(y_hi, yOf(sorted_keys[g]));
  }
  const auto width = static_cast<std::uint64_t>(xOf(sorted_keys[n - 1]) - xOf(sorted_keys[0]) + 1),
             height = static_cast<std::uint64_t>(y_hi - y_lo + 1);
  if (width * height > kBoxCellsPerColumn * column_count) return false;
  box_x_ = xOf(sorted_keys[0]);
  box_y_ = y_lo;
  box_width_ = static_cast<std::uint32_t>(width);
  box_height_ = static_cast<std::uint32_t>(height);
  box_columns_.assign(width * height, BoxColumn{0, 0});
  for (std::size_t a = 0; a < n;) {
    const std::uint64_t key = columnKeyOf(sorted_keys[a]);
    std::size_t b = a + 1;
    while (b < n && columnKeyOf(sorted_keys[b]) == key) ++b;
    const std::size_t cell = static_cast<std::size_t>(xOf(sorted_keys[a]) - box_x_) * box_height_ +
                             static_cast<std::size_t>(yOf(sorted_keys[a]) - box_y_);
    box_columns_[cell] = {static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(b - a)};
    a = b;
  }
  return true;
}

Eigen::Vector3i VoxelGrid::coordOf(const Eigen::Vector3f& p) const {
  const float inv = 1.f / size_;
  return Eigen::Vector3i(static_cast<int>(std::floor(p.x() * inv)), static_cast<int>(std::floor(p.y() * inv)),
                         static_cast<int>(std::floor(p.z() * inv)));  // any range: find() rejects what is out of it
}

int VoxelGrid::findPoint(const Eigen::Vector3f& p) const {
  if (!p.allFinite() || size_ <= 0.f) return -1;
  const Eigen::Vector3f q = p / size_;
  if ((q.array().abs() >= static_cast<float>(kCoordLimit)).any()) return -1;
  return find(coordOf(p));
}

std::vector<int> VoxelGrid::neighbours(int v) const {
  std::vector<int> out;
  forEachNeighbour(v, [&](int n) { out.push_back(n); });
  return out;
}

VoxelGrid VoxelGrid::build(const Cloud& cloud, float voxel_size, const MinPoints& min_points,
                           const std::vector<int>* point_subset, float max_range, Numbering numbering) {
  VoxelGrid grid;
  grid.size_ = voxel_size;
  const std::size_t n = point_subset ? point_subset->size() : cloud.points.size();
  const int* subset = point_subset ? point_subset->data() : nullptr;
  if (numbering == Numbering::Hash || !buildBySort(grid, cloud, min_points, subset, n, max_range)) {
    buildByHash(grid, cloud, min_points, subset, n, max_range);
    grid.fillPointsAndMeans(cloud);
  }
  return grid;
}

}  // namespace cutpoint
