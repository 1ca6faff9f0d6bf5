#include <algorithm>

#include "cutpoint/pipeline/voxel_grid.h"
#include "cutpoint/pipeline/voxel_grid_build.h"
#include "cutpoint/pipeline/voxel_grid_keys.h"

namespace cutpoint {

using detail::BuildScratch;
using detail::buildScratch;
using detail::meanOf;
using detail::PointKeyer;

// Hash numbering: provisional ids in first-seen order from an open-addressing
// table; most points fall in the voxel of the point before them or, on an
// organized cloud, of the pixel above, and skip the table.
void VoxelGrid::buildByHash(VoxelGrid& grid, const Cloud& cloud, const MinPoints& min_points, const int* subset,
                            std::size_t n, float max_range) {
  const PointKeyer keyer{1.f / grid.size_, static_cast<float>(kCoordLimit), max_range};
  const Eigen::Vector3f* points = cloud.points.data();
  BuildScratch& s = buildScratch();
  s.point_voxel.resize(n);
  s.keys.clear();
  s.counts.clear();
  int* point_voxel = s.point_voxel.data();
  constexpr std::size_t kFirstSlots = 1024;
  s.table.reset(kFirstSlots);
  const std::size_t row =
      !subset && cloud.organized() && static_cast<std::size_t>(cloud.width) * cloud.height == cloud.points.size()
          ? static_cast<std::size_t>(cloud.width)
          : 0;
  std::uint64_t last_key = kEmptyKey;
  int last_id = -1;
  for (std::size_t k = 0; k < n; ++k) {
    point_voxel[k] = -1;
    Eigen::Vector3i c;
    if (!keyer(points[subset ? subset[k] : k], c, grid.skipped_)) continue;
    const std::uint64_t key = pack(c);
    if (key != last_key) {
      const int above = row && k >= row ? point_voxel[k - row] : -1;
      if (above >= 0 && s.keys[above] == key) {
        last_id = above;
      } else {
        const int fresh = static_cast<int>(s.keys.size());
        last_id = s.table.findOrInsert(key, fresh, s.keys.size());
        if (last_id == fresh) {
          s.keys.push_back(key);
          s.counts.push_back(0);
        }
      }
      last_key = key;
    }
    point_voxel[k] = last_id;
    ++s.counts[last_id];
  }

  // Keep voxels with enough points, in first-seen order.
  const std::size_t provisional = s.keys.size();
  s.final_id.resize(provisional);
  int kept = 0;
  for (std::size_t v = 0; v < provisional; ++v)
    s.final_id[v] = s.counts[v] >= grid.minPointsAt(min_points, unpack(s.keys[v]).z()) ? kept++ : -1;
  grid.coords_.resize(kept);
  grid.offsets_.assign(kept + 1, 0);
  for (std::size_t v = 0; v < provisional; ++v) {
    const int f = s.final_id[v];
    if (f < 0) continue;
    grid.coords_[f] = unpack(s.keys[v]);
    grid.offsets_[f + 1] = s.counts[v];
  }
  for (int v = 0; v < kept; ++v) grid.offsets_[v + 1] += grid.offsets_[v];
  s.kept_by_key.clear();
  for (std::size_t v = 0; v < provisional; ++v)
    if (s.final_id[v] >= 0) s.kept_by_key.emplace_back(s.keys[v], s.final_id[v]);
  std::sort(s.kept_by_key.begin(), s.kept_by_key.end());
  grid.cells_.resize(s.kept_by_key.size());
  s.kept_keys.clear();
  for (std::size_t g = 0; g < s.kept_by_key.size(); ++g) {
    grid.cells_[g] = {unpack(s.kept_by_key[g].first).z(), s.kept_by_key[g].second};
    s.kept_keys.push_back(s.kept_by_key[g].first);
  }
  grid.indexColumns(s.kept_keys.data(), s.kept_keys.size());

  // Point indices (CSR) in index order; counts become fill cursors.
  for (std::size_t v = 0; v < provisional; ++v) {
    const int f = s.final_id[v];
    s.counts[v] = f < 0 ? -1 : grid.offsets_[f];
  }
  grid.indices_.resize(grid.offsets_[kept]);
  int* indices = grid.indices_.data();
  int* cursor = s.counts.data();
  for (std::size_t k = 0; k < n; ++k) {
    const int v = point_voxel[k];
    if (v < 0 || cursor[v] < 0) continue;
    indices[cursor[v]++] = subset ? subset[k] : static_cast<int>(k);
  }
}

// Centroids and mean colours, each summed in point index order.
void VoxelGrid::fillPointsAndMeans(const Cloud& cloud) {
  const int kept = size();
  centroids_.resize(kept);
  colors_.resize(kept);
  const Eigen::Vector3f* points = cloud.points.data();
  const Rgb* colors = cloud.colors.data();
  for (int v = 0; v < kept; ++v) {
    Eigen::Vector3d sum_p = Eigen::Vector3d::Zero();
    std::uint64_t sum_r = 0, sum_g = 0, sum_b = 0;
    for (const int* i = pointsBegin(v); i != pointsEnd(v); ++i) {
      sum_p += points[*i].cast<double>();
      sum_r += colors[*i][0];
      sum_g += colors[*i][1];
      sum_b += colors[*i][2];
    }
    centroids_[v] = meanOf(sum_p, sum_r, sum_g, sum_b, static_cast<std::uint32_t>(pointCount(v)), colors_[v]);
  }
}

}  // namespace cutpoint
