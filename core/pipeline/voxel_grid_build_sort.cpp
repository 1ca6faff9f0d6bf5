#include <algorithm>
#include <type_traits>

#include "cutpoint/pipeline/radix_sort.h"
#include "cutpoint/pipeline/voxel_grid.h"
#include "cutpoint/pipeline/voxel_grid_build.h"
#include "cutpoint/pipeline/voxel_grid_keys.h"

namespace cutpoint {

using detail::AliasedU32;
using detail::BuildScratch;
using detail::buildScratch;
using detail::KeyedPoints;
using detail::keyPoints;
using detail::meanOf;
using detail::PointKeyer;
using detail::RadixDigits;
using detail::radixScatter;
using detail::radixSort;

namespace {

int bitsFor(std::uint64_t values) {  // bits to hold 0..values-1
  int b = 0;
  while (b < 64 && (values - 1) >> b) ++b;
  return b;
}

}  // namespace

// Sort numbering: every point's voxel as a bit field within the bounding
// box of the cloud's voxels, with the point's number below it, in one
// 64-bit word; a stable radix sort on the box bits makes each voxel a run of
// words with its points in index order. Kept voxels are then sorted by their
// first point: first-seen order. Streams and small histograms only, where a
// hash table misses the cache on every new voxel (a noisy far background
// makes one per point). Also sums each voxel's points and colours, in index
// order, while it copies them out. Box order is key order, so the kept
// voxels index their columns as they come. Returns false, touching nothing of
// `grid`, when box and point number do not fit in 64 bits together.
bool VoxelGrid::buildBySort(VoxelGrid& grid, const Cloud& cloud, const MinPoints& min_points, const int* subset,
                            std::size_t n, float max_range) {
  if (n > 0xffffffffu) return false;  // point numbers are 32-bit
  const PointKeyer keyer{1.f / grid.size_, static_cast<float>(kCoordLimit), max_range};
  const Eigen::Vector3f* points = cloud.points.data();
  BuildScratch& s = buildScratch();
  // One pass over the cloud: voxel and number of every point that takes
  // part, and the box of their voxels.
  const std::size_t expected = !subset && cloud.finite_count > 0 ? cloud.finite_count : n;
  const bool list_all = subset || (cloud.finite_count > 0 && cloud.finite_count >= n - n / 10);
  const KeyedPoints keyed = keyPoints(keyer, points, cloud.points.size(), subset, n, expected, list_all, s.per_point);
  std::uint64_t* const per_point = s.per_point.data();
  const AliasedU32* const cells = reinterpret_cast<const AliasedU32*>(per_point);
  const std::size_t valid = keyed.valid;
  if (valid == 0) {
    grid.skipped_ = keyed.skipped;
    return true;
  }
  const Eigen::Vector3i lo = keyed.lo.cast<int>().array() - kCoordLimit,
                        hi = keyed.hi.cast<int>().array() - kCoordLimit;
  // Bits per axis of the box: a bit field decodes with shifts, where a
  // mixed-radix index would need divisions.
  const int bx = bitsFor(static_cast<std::uint64_t>(hi.x() - lo.x()) + 1),
            by = bitsFor(static_cast<std::uint64_t>(hi.y() - lo.y()) + 1),
            bz = bitsFor(static_cast<std::uint64_t>(hi.z() - lo.z()) + 1);
  const int box_bits = bx + by + bz;
  const int point_bits = bitsFor(n);
  if (box_bits + point_bits > 64) return false;
  grid.skipped_ = keyed.skipped;

  // Box words, with the histograms of every radix digit counted on the way.
  const std::uint64_t lo_key = pack(lo);
  const RadixDigits digits(box_bits);
  const std::size_t buckets = digits.buckets();
  const std::uint64_t digit_mask = buckets - 1;
  s.histogram.assign(2 * std::max(1, digits.passes) * buckets, 0);  // two sets
  std::uint32_t* const hist = s.histogram.data();
  // Words w and w + 1 (w even) overwrite cell w / 2, read long before (and
  // words 0 and 1 cell 0, read just before).
  std::uint64_t* const words = per_point;
  const std::uint32_t lo_x = keyed.lo.x(), lo_y = keyed.lo.y(), lo_z = keyed.lo.z();
  auto boxWord = [&](std::size_t w) {
    const AliasedU32* cell = cells + 4 * w;
    const std::uint64_t box = (static_cast<std::uint64_t>(cell[0] - lo_x) << (by + bz)) |
                              (static_cast<std::uint64_t>(cell[1] - lo_y) << bz) | (cell[2] - lo_z);
    return (box << point_bits) | cell[3];
  };
  // The common digit counts (2: 12 mm over a frame, 3: 2.5 mm) unrolled.
  // Words two by two, counted in two sets of histograms: neighbouring words
  // mostly share every digit, and one set would have each count wait for
  // the one before it.
  auto countDigits = [&](auto passes) {
    constexpr int kPasses = decltype(passes)::value;
    std::uint32_t* const hist2 = hist + kPasses * buckets;
    auto count = [&](std::uint32_t* h, std::uint64_t v) {
      for (int p = 0; p < kPasses; ++p) ++h[p * buckets + ((v >> (point_bits + p * digits.width)) & digit_mask)];
    };
    std::size_t w = 0;
    for (; w + 2 <= valid; w += 2) {
      const std::uint64_t v = boxWord(w), u = boxWord(w + 1);  // both cells read before either word is stored
      words[w] = v;
      words[w + 1] = u;
      count(hist, v);
      count(hist2, u);
    }
    if (w < valid) {
      words[w] = boxWord(w);
      count(hist, words[w]);
    }
    for (std::size_t b = 0; b < kPasses * buckets; ++b) hist[b] += hist2[b];
  };
  switch (digits.passes) {
    case 0:
      countDigits(std::integral_constant<int, 0>());
      break;
    case 1:
      countDigits(std::integral_constant<int, 1>());
      break;
    case 2:
      countDigits(std::integral_constant<int, 2>());
      break;
    case 3:
      countDigits(std::integral_constant<int, 3>());
      break;
    case 4:
      countDigits(std::integral_constant<int, 4>());
      break;
    case 5:
      countDigits(std::integral_constant<int, 5>());
      break;
    default:
      countDigits(std::integral_constant<int, 6>());
      break;  // box_bits <= 64: at most 6 digits
  }
  std::uint64_t* const tmp = per_point + valid;  // where the cells lay: all read by now
  const std::uint64_t* sorted = radixScatter(words, tmp, valid, point_bits, digits, hist);
  const std::uint64_t point_mask = (1ULL << point_bits) - 1;  // point_bits < 64: box_bits >= 1 or n >= 1

  // Voxels with enough points: packed key, first word and count, and their
  // first point for the order. Without a branch per word or per voxel: a
  // far background makes voxels of one or two points, and a branch on where
  // each run ends or whether it is kept would be mispredicted at almost
  // every voxel. First where every run starts, then the runs kept, then
  // their keys.
  // In the half the sort left free (valid + 1 starts fit in valid words).
  AliasedU32* const run_start = reinterpret_cast<AliasedU32*>(sorted == per_point ? per_point + valid : per_point);
  run_start[0] = 0;  // valid >= 1 here
  std::size_t runs = 1;
  for (std::size_t w = 1; w < valid; ++w) {
    run_start[runs] = static_cast<std::uint32_t>(w);  // kept only where a run starts
    runs += (sorted[w] >> point_bits) != (sorted[w - 1] >> point_bits);
  }
  run_start[runs] = static_cast<std::uint32_t>(valid);
  std::uint64_t* const voxel_key = s.voxel_key.get(runs);
  std::uint64_t* const voxel_order = s.voxel_order.get(runs);
  std::uint32_t* const voxel_first = s.voxel_first.get(runs);
  std::uint32_t* const voxel_count = s.voxel_count.get(runs);
  const std::uint64_t y_mask = (std::uint64_t(1) << by) - 1, z_mask = (std::uint64_t(1) << bz) - 1;
  std::size_t kept = 0;
  if (min_points.uniform()) {
    for (std::size_t r = 0; r < runs; ++r) {  // most runs of a far background are dropped: as little as can be
      const std::uint32_t a = run_start[r], count = run_start[r + 1] - a;
      voxel_first[kept] = a;
      voxel_count[kept] = count;
      kept += static_cast<std::ptrdiff_t>(count) >= min_points.near;
    }
  } else {
    for (std::size_t r = 0; r < runs; ++r) {  // the same, each run's count by its z (its first word's)
      const std::uint32_t a = run_start[r], count = run_start[r + 1] - a;
      const int z = lo.z() + static_cast<int>((sorted[a] >> point_bits) & z_mask);
      voxel_first[kept] = a;
      voxel_count[kept] = count;
      kept += static_cast<std::ptrdiff_t>(count) >= grid.minPointsAt(min_points, z);
    }
  }
  for (std::size_t k = 0; k < kept; ++k) {
    const std::uint64_t first = sorted[voxel_first[k]], box = first >> point_bits;
    voxel_key[k] = lo_key + ((box >> (by + bz)) << (2 * kBits)) + (((box >> bz) & y_mask) << kBits) + (box & z_mask);
    voxel_order[k] = ((first & point_mask) << 32) | k;
  }
  const std::uint64_t* order = radixSort(voxel_order, s.order_tmp.get(kept), kept, 32, point_bits, s.histogram);

  grid.coords_.resize(kept);
  grid.centroids_.resize(kept);
  grid.colors_.resize(kept);
  grid.offsets_.resize(kept + 1);
  grid.offsets_[0] = 0;
  std::size_t points_kept = 0;
  for (std::size_t f = 0; f < kept; ++f) points_kept += voxel_count[f];
  grid.indices_.resize(points_kept);
  grid.cells_.resize(kept);  // in box order, which is key order
  constexpr std::size_t kAhead = 16;
  const Rgb* colors = cloud.colors.data();
  int* out = grid.indices_.data();
  // Each voxel's run of sorted words, which lie in box order, is prefetched
  // a few voxels ahead, and (once the run is in cache) every point the run
  // names: a voxel's points lie rows apart in a range image, and waiting for
  // each but the first was the build's largest cost.
  for (std::size_t f = 0; f < kept; ++f) {
    if (f + kAhead < kept) {
      const std::size_t ahead = order[f + kAhead] & 0xffffffffu;
      __builtin_prefetch(sorted + voxel_first[ahead]);
    }
    if (f + kAhead / 2 < kept) {
      const std::size_t ahead = order[f + kAhead / 2] & 0xffffffffu;
      const std::uint64_t* ahead_run = sorted + voxel_first[ahead];
      for (std::uint32_t j = 0; j < voxel_count[ahead]; ++j) {
        const std::size_t k = ahead_run[j] & point_mask;
        const std::size_t i = subset ? static_cast<std::size_t>(subset[k]) : k;
        __builtin_prefetch(points + i);
        __builtin_prefetch(colors + i);
      }
    }
    const std::size_t g = order[f] & 0xffffffffu;
    const std::uint64_t* run = sorted + voxel_first[g];
    const std::uint64_t box = run[0] >> point_bits;  // the voxel's coordinates, from its run, already at hand
    const Eigen::Vector3i c =
        lo + Eigen::Vector3i(static_cast<int>(box >> (by + bz)), static_cast<int>((box >> bz) & y_mask),
                             static_cast<int>(box & z_mask));
    grid.coords_[f] = c;
    grid.cells_[g] = {c.z(), static_cast<int>(f)};
    // Sums in index order, as the definition (a plain loop over the
    // voxel's points) adds them.
    Eigen::Vector3d sum_p = Eigen::Vector3d::Zero();
    std::uint64_t sum_r = 0, sum_g = 0, sum_b = 0;
    const std::uint32_t count = voxel_count[g];
    for (std::uint32_t j = 0; j < count; ++j) {
      const std::size_t k = run[j] & point_mask;
      const int i = subset ? subset[k] : static_cast<int>(k);
      *out++ = i;
      sum_p += points[i].cast<double>();
      sum_r += colors[i][0];
      sum_g += colors[i][1];
      sum_b += colors[i][2];
    }
    grid.offsets_[f + 1] = grid.offsets_[f] + static_cast<int>(count);
    grid.centroids_[f] = meanOf(sum_p, sum_r, sum_g, sum_b, count, grid.colors_[f]);
  }
  grid.indexColumns(voxel_key, kept);
  return true;
}

}  // namespace cutpoint
