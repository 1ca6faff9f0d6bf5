#include "cutpoint/pipeline/voxel_grid.h"

#include <cmath>

namespace cutpoint {

namespace {
constexpr int kBits = 21;
constexpr std::int64_t kBias = VoxelGrid::kCoordLimit;

// floor() without a libm call: baseline x86-64 has no SSE4.1 rounding, and
// this runs three times per point. Callers keep |x| < 2^20, so int is safe.
inline int fastFloor(float x) {
  const int i = static_cast<int>(x);
  return i - (x < static_cast<float>(i));
}

bool inRange(const Eigen::Vector3i& c) {
  return (c.array() >= -VoxelGrid::kCoordLimit).all() && (c.array() < VoxelGrid::kCoordLimit).all();
}
}  // namespace

std::uint64_t VoxelGrid::pack(const Eigen::Vector3i& c) {
  return (static_cast<std::uint64_t>(c.x() + kBias) << (2 * kBits)) |
         (static_cast<std::uint64_t>(c.y() + kBias) << kBits) | static_cast<std::uint64_t>(c.z() + kBias);
}

Eigen::Vector3i VoxelGrid::coordOf(const Eigen::Vector3f& p) const {
  const float inv = 1.f / size_;
  return Eigen::Vector3i(static_cast<int>(std::floor(p.x() * inv)), static_cast<int>(std::floor(p.y() * inv)),
                         static_cast<int>(std::floor(p.z() * inv)));  // any range: find() rejects what is out of it
}

int VoxelGrid::find(const Eigen::Vector3i& c) const {
  if (!inRange(c)) return -1;
  const auto it = lookup_.find(pack(c));
  return it == lookup_.end() ? -1 : it->second;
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

VoxelGrid VoxelGrid::build(const Cloud& cloud, float voxel_size, int min_points, const std::vector<int>* point_subset,
                           float max_range) {
  VoxelGrid grid;
  grid.size_ = voxel_size;
  const float inv = 1.f / voxel_size;
  const float limit = static_cast<float>(kCoordLimit);
  const std::size_t n = point_subset ? point_subset->size() : cloud.points.size();

  // Pass 1: provisional voxel of every point. The map outgrows the cache on
  // big frames, and depth noise makes neighbouring pixels hop between
  // voxels, so a small direct-mapped cache of recent keys sits in front of
  // it and answers most look-ups from L1.
  constexpr std::size_t kCacheSize = 1024;
  struct CacheEntry {
    std::uint64_t key = ~0ULL;
    int id = -1;
  };
  std::vector<CacheEntry> cache(kCacheSize);
  CacheEntry last;
  tsl::robin_map<std::uint64_t, int, KeyHash> provisional;
  provisional.reserve(n / 4 + 16);  // noisy far points can each make a voxel
  std::vector<Eigen::Vector3i> coords;
  std::vector<int> point_voxel(n, -1);
  std::vector<int> counts;
  const KeyHash hash;
  for (std::size_t k = 0; k < n; ++k) {
    const int i = point_subset ? (*point_subset)[k] : static_cast<int>(k);
    const Eigen::Vector3f& p = cloud.points[i];
    if (!p.allFinite() || p.z() > max_range) continue;
    const Eigen::Vector3f q = p * inv;
    if ((q.array().abs() >= limit).any()) {
      ++grid.skipped_;
      continue;
    }
    const Eigen::Vector3i c(fastFloor(q.x()), fastFloor(q.y()), fastFloor(q.z()));
    const std::uint64_t key = pack(c);
    if (key != last.key) {
      CacheEntry& slot = cache[hash(key) & (kCacheSize - 1)];
      if (slot.key != key) {
        auto [it, inserted] = provisional.try_emplace(key, static_cast<int>(coords.size()));
        if (inserted) {
          coords.push_back(c);
          counts.push_back(0);
        }
        slot = {key, it->second};
      }
      last = slot;
    }
    point_voxel[k] = last.id;
    ++counts[last.id];
  }

  // Pass 2: keep voxels with enough points, in first-seen order.
  std::vector<int> final_id(coords.size(), -1);
  int kept = 0;
  for (std::size_t v = 0; v < coords.size(); ++v)
    if (counts[v] >= min_points) final_id[v] = kept++;
  grid.coords_.resize(kept);
  grid.offsets_.assign(kept + 1, 0);
  grid.lookup_.reserve(kept);
  for (std::size_t v = 0; v < coords.size(); ++v) {
    const int f = final_id[v];
    if (f < 0) continue;
    grid.coords_[f] = coords[v];
    grid.offsets_[f + 1] = counts[v];
    grid.lookup_.emplace(pack(coords[v]), f);
  }
  for (int v = 0; v < kept; ++v) grid.offsets_[v + 1] += grid.offsets_[v];

  // Pass 3: point indices (CSR), centroids and mean colours.
  grid.indices_.resize(grid.offsets_[kept]);
  std::vector<int> fill(grid.offsets_.begin(), grid.offsets_.end() - 1);
  std::vector<Eigen::Vector3d> sum_p(kept, Eigen::Vector3d::Zero());
  std::vector<Eigen::Vector3d> sum_c(kept, Eigen::Vector3d::Zero());
  for (std::size_t k = 0; k < n; ++k) {
    if (point_voxel[k] < 0) continue;
    const int f = final_id[point_voxel[k]];
    if (f < 0) continue;
    const int i = point_subset ? (*point_subset)[k] : static_cast<int>(k);
    grid.indices_[fill[f]++] = i;
    sum_p[f] += cloud.points[i].cast<double>();
    const Rgb& c = cloud.colors[i];
    sum_c[f] += Eigen::Vector3d(c[0], c[1], c[2]);
  }
  grid.centroids_.resize(kept);
  grid.colors_.resize(kept);
  for (int v = 0; v < kept; ++v) {
    const double count = grid.offsets_[v + 1] - grid.offsets_[v];
    grid.centroids_[v] = (sum_p[v] / count).cast<float>();
    const Eigen::Vector3d c = sum_c[v] / count;
    grid.colors_[v] = {static_cast<std::uint8_t>(c.x() + 0.5), static_cast<std::uint8_t>(c.y() + 0.5),
                       static_cast<std::uint8_t>(c.z() + 0.5)};  // round; means are in 0..255
  }
  return grid;
}

}  // namespace cutpoint
