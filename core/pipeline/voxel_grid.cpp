#include "cutpoint/pipeline/voxel_grid.h"

#include <algorithm>
#include <cmath>

namespace cutpoint {

namespace {

// floor() without a libm call: baseline x86-64 has no SSE4.1 rounding, and
// this runs three times per point. Callers keep |x| < 2^20, so int is safe.
inline int fastFloor(float x) {
  const int i = static_cast<int>(x);
  return i - (x < static_cast<float>(i));
}

// The voxel of a point, or false when the point takes no part: not finite,
// beyond max_range (not counted), or too far for 21-bit coordinates (counted).
struct PointKeyer {
  float inv, limit, max_range;
  bool operator()(const Eigen::Vector3f& p, Eigen::Vector3i& c, std::size_t& skipped) const {
    if (!p.allFinite() || p.z() > max_range) return false;
    const Eigen::Vector3f q = p * inv;
    if ((q.array().abs() >= limit).any()) {
      ++skipped;
      return false;
    }
    c = Eigen::Vector3i(fastFloor(q.x()), fastFloor(q.y()), fastFloor(q.z()));
    return true;
  }
};

int bitsFor(std::uint64_t values) {  // bits to hold 0..values-1
  int b = 0;
  while (b < 64 && (values - 1) >> b) ++b;
  return b;
}

// Working arrays of a build, kept per thread: the sparse and the dense grid
// of a capture, and every capture of a batch, reuse the same pages instead
// of faulting in fresh ones (first touches are most of a cold run's cost).
struct BuildScratch {
  // Sort numbering: a word per point (box index, point number), and per
  // kept voxel its first word in sorted order.
  std::vector<std::uint64_t> words, sort_tmp, voxel_order;
  std::vector<std::uint32_t> point_number, voxel_first, histogram;
  // Hash numbering: per input point and per provisional voxel.
  std::vector<int> point_voxel;
  std::vector<std::uint64_t> keys;
  std::vector<int> counts, final_id;
};

BuildScratch& buildScratch() {
  thread_local BuildScratch scratch;
  return scratch;
}

// Stable LSD radix sort of v[0..n) on bits [lo, lo + bits); returns the
// buffer (v or tmp) that holds the result. Digits of at most 12 bits keep
// each histogram in L1; a digit every element shares is skipped.
std::uint64_t* radixSort(std::uint64_t* v, std::uint64_t* tmp, std::size_t n, int lo, int bits,
                         std::vector<std::uint32_t>& histogram) {
  if (bits <= 0 || n < 2) return v;
  const int passes = (bits + 11) / 12;
  const int width = (bits + passes - 1) / passes;
  const std::size_t buckets = std::size_t(1) << width;
  const std::uint64_t mask = buckets - 1;
  histogram.assign(passes * buckets, 0);
  for (std::size_t i = 0; i < n; ++i)
    for (int p = 0; p < passes; ++p) ++histogram[p * buckets + ((v[i] >> (lo + p * width)) & mask)];
  for (int p = 0; p < passes; ++p) {
    std::uint32_t* h = histogram.data() + p * buckets;
    const int shift = lo + p * width;
    if (h[(v[0] >> shift) & mask] == n) continue;
    std::uint32_t sum = 0;
    for (std::size_t b = 0; b < buckets; ++b) {
      const std::uint32_t c = h[b];
      h[b] = sum;
      sum += c;
    }
    for (std::size_t i = 0; i < n; ++i) tmp[h[(v[i] >> shift) & mask]++] = v[i];
    std::swap(v, tmp);
  }
  return v;
}

std::size_t powerOfTwoAtLeast(std::size_t n) {
  std::size_t p = 16;
  while (p < n) p <<= 1;
  return p;
}

}  // namespace

void VoxelGrid::resetTable(std::size_t min_slots) {
  const std::size_t slots = powerOfTwoAtLeast(min_slots);
  table_.assign(slots, Slot{kEmptyKey, -1});
  shift_ = 64;
  for (std::size_t s = slots; s > 1; s >>= 1) --shift_;
}

void VoxelGrid::growTable() {
  std::vector<Slot> old;
  old.swap(table_);
  resetTable(old.size() * 2);
  const std::size_t mask = table_.size() - 1;
  for (const Slot& slot : old) {
    if (slot.key == kEmptyKey) continue;
    std::size_t s = slotOf(slot.key, shift_);
    while (table_[s].key != kEmptyKey) s = (s + 1) & mask;
    table_[s] = slot;
  }
}

int VoxelGrid::findOrInsert(std::uint64_t key, int new_id, std::size_t stored) {
  if (2 * (stored + 1) > table_.size()) growTable();  // keep probes short: at most half full
  const std::size_t mask = table_.size() - 1;
  for (std::size_t s = slotOf(key, shift_);; s = (s + 1) & mask) {
    Slot& slot = table_[s];
    if (slot.key == key) return slot.id;
    if (slot.key == kEmptyKey) {
      slot = {key, new_id};
      return new_id;
    }
  }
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

// Sort numbering: every point's voxel index within the bounding box of the
// cloud's voxels, with the point's number below it, in one 64-bit word;
// a stable radix sort on the box bits makes each voxel a run of words with
// its points in index order. Kept voxels are then sorted by their first
// point: first-seen order. Streams and small histograms only, where a hash
// table misses the cache on every new voxel (a noisy far background makes
// one per point). Returns false, touching nothing of `grid`, when box index
// and point number do not fit in 64 bits together.
bool VoxelGrid::buildBySort(VoxelGrid& grid, const Cloud& cloud, int min_points, const int* subset, std::size_t n,
                            float max_range) {
  if (n > 0xffffffffu) return false;  // point numbers are 32-bit
  const PointKeyer keyer{1.f / grid.size_, static_cast<float>(kCoordLimit), max_range};
  const Eigen::Vector3f* points = cloud.points.data();
  BuildScratch& s = buildScratch();
  // One pass over the cloud: packed key and number of every point that
  // takes part, and the box of their voxels.
  Eigen::Vector3i lo = Eigen::Vector3i::Constant(kCoordLimit), hi = Eigen::Vector3i::Constant(-kCoordLimit);
  std::size_t skipped = 0;
  s.words.resize(n);
  s.point_number.resize(n);
  std::uint64_t* word = s.words.data();
  std::uint32_t* number = s.point_number.data();
  for (std::size_t k = 0; k < n; ++k) {
    Eigen::Vector3i c;
    if (!keyer(points[subset ? subset[k] : k], c, skipped)) continue;
    lo = lo.cwiseMin(c);
    hi = hi.cwiseMax(c);
    *word++ = pack(c);
    *number++ = static_cast<std::uint32_t>(k);
  }
  const std::size_t valid = static_cast<std::size_t>(word - s.words.data());
  if (valid == 0) {
    grid.skipped_ = skipped;
    grid.resetTable(16);
    return true;
  }
  const Eigen::Vector3i span = hi - lo + Eigen::Vector3i::Ones();
  const int box_bits = bitsFor(static_cast<std::uint64_t>(span.x()) * span.y() * span.z());
  const int point_bits = bitsFor(n);
  if (box_bits + point_bits > 64) return false;
  grid.skipped_ = skipped;

  s.sort_tmp.resize(valid);
  for (std::size_t w = 0; w < valid; ++w) {
    const Eigen::Vector3i c = unpack(s.words[w]) - lo;
    const std::uint64_t box = (static_cast<std::uint64_t>(c.x()) * span.y() + c.y()) * span.z() + c.z();
    s.words[w] = (box << point_bits) | s.point_number[w];
  }
  const std::uint64_t* sorted = radixSort(s.words.data(), s.sort_tmp.data(), valid, point_bits, box_bits, s.histogram);
  const std::uint64_t point_mask = (1ULL << point_bits) - 1;  // point_bits < 64: box_bits >= 1 or n >= 1

  // Voxels with enough points, by their first point.
  s.voxel_first.clear();
  s.voxel_order.clear();
  for (std::size_t a = 0; a < valid;) {
    const std::uint64_t box = sorted[a] >> point_bits;
    std::size_t b = a + 1;
    while (b < valid && (sorted[b] >> point_bits) == box) ++b;
    if (static_cast<std::ptrdiff_t>(b - a) >= min_points) {
      s.voxel_order.push_back(((sorted[a] & point_mask) << 32) | s.voxel_first.size());
      s.voxel_first.push_back(static_cast<std::uint32_t>(a));
    }
    a = b;
  }
  const std::size_t kept = s.voxel_first.size();
  s.voxel_first.push_back(0);                                                                   // sentinel, unused
  std::uint64_t* order_tmp = sorted == s.sort_tmp.data() ? s.words.data() : s.sort_tmp.data();  // valid >= kept
  const std::uint64_t* order = radixSort(s.voxel_order.data(), order_tmp, kept, 32, point_bits, s.histogram);

  auto groupEnd = [&](std::size_t first) {
    const std::uint64_t box = sorted[first] >> point_bits;
    std::size_t b = first + 1;
    while (b < valid && (sorted[b] >> point_bits) == box) ++b;
    return b;
  };
  grid.coords_.resize(kept);
  grid.offsets_.assign(kept + 1, 0);
  grid.indices_.resize(0);
  grid.resetTable(2 * kept);
  // Slots are computed a few voxels ahead and prefetched: the table is
  // larger than the cache and every insert would otherwise wait for memory.
  constexpr std::size_t kAhead = 8;
  const std::size_t mask = grid.table_.size() - 1;
  auto keyOf = [&](std::size_t f) -> Eigen::Vector3i {
    const std::uint64_t box = sorted[s.voxel_first[order[f] & 0xffffffffu]] >> point_bits;
    const std::uint64_t yz = box / span.z();
    return lo + Eigen::Vector3i(static_cast<int>(yz / span.y()), static_cast<int>(yz % span.y()),
                                static_cast<int>(box % span.z()));
  };
  for (std::size_t f = 0; f < kept; ++f) {
    if (f + kAhead < kept) __builtin_prefetch(&grid.table_[slotOf(pack(keyOf(f + kAhead)), grid.shift_)], 1);
    const Eigen::Vector3i c = keyOf(f);
    grid.coords_[f] = c;
    std::size_t slot = slotOf(pack(c), grid.shift_);
    while (grid.table_[slot].key != kEmptyKey) slot = (slot + 1) & mask;
    grid.table_[slot] = {pack(c), static_cast<int>(f)};
    const std::size_t first = s.voxel_first[order[f] & 0xffffffffu], end = groupEnd(first);
    for (std::size_t j = first; j < end; ++j) {
      const std::size_t k = sorted[j] & point_mask;
      grid.indices_.push_back(subset ? subset[k] : static_cast<int>(k));
    }
    grid.offsets_[f + 1] = static_cast<int>(grid.indices_.size());
  }
  return true;
}
// Hash numbering: provisional ids in first-seen order from an open-addressing
// table; most points fall in the voxel of the point before them or, on an
// organized cloud, of the pixel above, and skip the table.
void VoxelGrid::buildByHash(VoxelGrid& grid, const Cloud& cloud, int min_points, const int* subset, std::size_t n,
                            float max_range) {
  const PointKeyer keyer{1.f / grid.size_, static_cast<float>(kCoordLimit), max_range};
  const Eigen::Vector3f* points = cloud.points.data();
  BuildScratch& s = buildScratch();
  s.point_voxel.resize(n);
  s.keys.clear();
  s.counts.clear();
  int* point_voxel = s.point_voxel.data();
  grid.resetTable(1024);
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
        last_id = grid.findOrInsert(key, fresh, s.keys.size());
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

  // Keep voxels with enough points, in first-seen order; the table maps
  // dropped voxels to -1.
  const std::size_t provisional = s.keys.size();
  s.final_id.resize(provisional);
  int kept = 0;
  for (std::size_t v = 0; v < provisional; ++v) s.final_id[v] = s.counts[v] >= min_points ? kept++ : -1;
  grid.coords_.resize(kept);
  grid.offsets_.assign(kept + 1, 0);
  for (std::size_t v = 0; v < provisional; ++v) {
    const int f = s.final_id[v];
    if (f < 0) continue;
    grid.coords_[f] = unpack(s.keys[v]);
    grid.offsets_[f + 1] = s.counts[v];
  }
  for (int v = 0; v < kept; ++v) grid.offsets_[v + 1] += grid.offsets_[v];
  for (Slot& slot : grid.table_)
    if (slot.key != kEmptyKey) slot.id = s.final_id[slot.id];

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
    Eigen::Vector3d sum_p = Eigen::Vector3d::Zero(), sum_c = Eigen::Vector3d::Zero();
    for (const int* i = pointsBegin(v); i != pointsEnd(v); ++i) {
      sum_p += points[*i].cast<double>();
      const Rgb& c = colors[*i];
      sum_c += Eigen::Vector3d(c[0], c[1], c[2]);
    }
    const double count = offsets_[v + 1] - offsets_[v];
    centroids_[v] = (sum_p / count).cast<float>();
    const Eigen::Vector3d c = sum_c / count;
    colors_[v] = {static_cast<std::uint8_t>(c.x() + 0.5), static_cast<std::uint8_t>(c.y() + 0.5),
                  static_cast<std::uint8_t>(c.z() + 0.5)};  // round; means are in 0..255
  }
}

VoxelGrid VoxelGrid::build(const Cloud& cloud, float voxel_size, int min_points, const std::vector<int>* point_subset,
                           float max_range, Numbering numbering) {
  VoxelGrid grid;
  grid.size_ = voxel_size;
  const std::size_t n = point_subset ? point_subset->size() : cloud.points.size();
  const int* subset = point_subset ? point_subset->data() : nullptr;
  if (numbering == Numbering::Hash || !buildBySort(grid, cloud, min_points, subset, n, max_range))
    buildByHash(grid, cloud, min_points, subset, n, max_range);
  grid.fillPointsAndMeans(cloud);
  return grid;
}

}  // namespace cutpoint
