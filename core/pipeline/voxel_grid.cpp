#include "cutpoint/pipeline/voxel_grid.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <type_traits>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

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

// The sort build keeps its per-point arrays in one buffer of 64-bit words:
// the keyed points are read as 32-bit cells and overwritten, as they are
// consumed, by the sort words, its scratch half and the run starts. One
// buffer instead of four is 20 fewer fresh bytes per point for a cold run
// (a fresh page costs far more than the work on it).
using AliasedU32 = std::uint32_t __attribute__((may_alias));

// A growable array left uninitialized: the build writes every element it
// reads, so zero-filling (what std::vector::resize does each time a buffer
// grows back after a smaller build) is wasted work.
template <class T>
class RawBuffer {
 public:
  T* get(std::size_t n) {
    if (n > capacity_) {
      capacity_ = std::max(n, capacity_ + capacity_ / 2);
      data_.reset(new T[capacity_]);
    }
    return data_.get();
  }
  // As get, keeping the first `keep` elements.
  T* growKeeping(std::size_t n, std::size_t keep) {
    if (n > capacity_) {
      const std::size_t grown = std::max(n, capacity_ + capacity_ / 2);
      std::unique_ptr<T[]> bigger(new T[grown]);
      std::copy_n(data_.get(), std::min(keep, capacity_), bigger.get());
      data_ = std::move(bigger);
      capacity_ = grown;
    }
    return data_.get();
  }
  T* data() { return data_.get(); }
  std::size_t capacity() const { return capacity_; }

 private:
  std::unique_ptr<T[]> data_;
  std::size_t capacity_ = 0;
};

// The points of a build that take part, as four words each (voxel x, y, z
// biased by VoxelGrid::kCoordLimit, then the point's number), and the box
// of their voxels (biased too).
struct KeyedPoints {
  std::size_t valid = 0, skipped = 0;
  Eigen::Matrix<std::uint32_t, 3, 1> lo, hi;
};

// The one pass over the cloud, once per point: with SSE2 (every x86-64)
// four points at a time, one coordinate per vector. No branch on a point's
// fate: on a noisy frame valid points, holes and far points alternate
// unpredictably, so every point's cell is written and the cursor only moves
// past the valid ones. The box is kept in floats (of the scaled points,
// floored at the end): SSE2 has no 32-bit integer min/max.
// The cells go to `buffer`, sized for `expected` points that take part (a
// loader's count of finite points, else every point): a buffer for every
// point of a 1280x720 frame with few returns lands on fresh pages, which a
// cold run pays for. Should more take part, it grows, keeping what it holds;
// it leaves the pass with room for the sort (two words a point taking part).
KeyedPoints keyPoints(const PointKeyer& keyer, const Eigen::Vector3f* points, std::size_t cloud_size, const int* subset,
                      std::size_t n, std::size_t expected, bool list_all, RawBuffer<std::uint64_t>& buffer) {
  KeyedPoints out;
  // Two words hold a cell; a step of four points writes four cells at the
  // cursor, whatever their fate, so a step needs room for four past it.
  auto words_for = [](std::size_t count) { return 2 * (count + 4); };
  AliasedU32* cells = reinterpret_cast<AliasedU32*>(buffer.get(words_for(std::min(expected, n))));
  AliasedU32* cell = cells;
  const AliasedU32* cells_end = cells + 2 * buffer.capacity();
  auto makeRoom = [&] {  // for one more step
    if (cell + 16 <= cells_end) return;
    const std::size_t used = static_cast<std::size_t>(cell - cells) / 4;
    cells = reinterpret_cast<AliasedU32*>(buffer.growKeeping(words_for(used + 4), 2 * used));
    cell = cells + 4 * used;
    cells_end = cells + 2 * buffer.capacity();
  };
  const int bias = (1 << 20);
  static_assert(VoxelGrid::kCoordLimit == (1 << 20), "bias is kCoordLimit");
#if defined(__SSE2__)
  const __m128 inv = _mm_set1_ps(keyer.inv), limit = _mm_set1_ps(keyer.limit);
  // No range cut when max_range is NaN, as `z > NaN` never holds.
  const __m128 range = _mm_set1_ps(std::isnan(keyer.max_range) ? INFINITY : keyer.max_range);
  const __m128 abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
  const __m128 infinity = _mm_set1_ps(INFINITY), all_ones = _mm_castsi128_ps(_mm_set1_epi32(-1));
  const __m128i vbias = _mm_set1_epi32(bias);
  __m128 lo_x = _mm_set1_ps(4.f * bias), lo_y = lo_x, lo_z = lo_x;
  __m128 hi_x = _mm_set1_ps(-4.f * bias), hi_y = hi_x, hi_z = hi_x;
  std::size_t skipped = 0;  // finite and within max_range, but too far for a coordinate
  static constexpr std::uint8_t kBitCount[16] = {0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4};
  auto floorOf = [](__m128 q) {
    const __m128i t = _mm_cvttps_epi32(q);
    return _mm_add_epi32(t, _mm_castps_si128(_mm_cmpgt_ps(_mm_cvtepi32_ps(t), q)));  // truncated above q: one less
  };
  // Points k .. k+3 given as x, y, z vectors (lane j = point k + j).
  auto four = [&](std::size_t k, __m128 x, __m128 y, __m128 z) {
    const __m128 qx = _mm_mul_ps(x, inv), qy = _mm_mul_ps(y, inv), qz = _mm_mul_ps(z, inv);
    const __m128 in_limit = _mm_and_ps(
        _mm_and_ps(_mm_cmplt_ps(_mm_and_ps(qx, abs_mask), limit), _mm_cmplt_ps(_mm_and_ps(qy, abs_mask), limit)),
        _mm_cmplt_ps(_mm_and_ps(qz, abs_mask), limit));
    const __m128 z_in_range = _mm_cmple_ps(z, range);
    const __m128 ok = _mm_and_ps(in_limit, z_in_range);
    // A point in range but not within the limit is rare: it alone pays
    // for the finiteness test that tells whether it counts as skipped.
    const __m128 beyond = _mm_andnot_ps(in_limit, z_in_range);
    if (_mm_movemask_ps(beyond) != 0) {
      const __m128 finite = _mm_and_ps(
          _mm_and_ps(_mm_cmplt_ps(_mm_and_ps(x, abs_mask), infinity), _mm_cmplt_ps(_mm_and_ps(y, abs_mask), infinity)),
          _mm_cmplt_ps(_mm_and_ps(z, abs_mask), infinity));
      skipped += kBitCount[_mm_movemask_ps(_mm_and_ps(finite, beyond))];
    }
    const __m128i ix = floorOf(qx), iy = floorOf(qy), iz = floorOf(qz);
    // The box of the scaled points, floored at the end (floor is monotonic).
    // A point that is not ok enters it as NaN, which min and max pass over
    // (they return their second operand then).
    const __m128 not_ok = _mm_xor_ps(ok, all_ones);
    const __m128 fx = _mm_or_ps(qx, not_ok), fy = _mm_or_ps(qy, not_ok), fz = _mm_or_ps(qz, not_ok);
    lo_x = _mm_min_ps(fx, lo_x);
    lo_y = _mm_min_ps(fy, lo_y);
    lo_z = _mm_min_ps(fz, lo_z);
    hi_x = _mm_max_ps(fx, hi_x);
    hi_y = _mm_max_ps(fy, hi_y);
    hi_z = _mm_max_ps(fz, hi_z);
    __m128 c0 = _mm_castsi128_ps(_mm_add_epi32(ix, vbias)), c1 = _mm_castsi128_ps(_mm_add_epi32(iy, vbias)),
           c2 = _mm_castsi128_ps(_mm_add_epi32(iz, vbias));
    __m128 c3 = _mm_castsi128_ps(
        _mm_add_epi32(_mm_set1_epi32(static_cast<int>(static_cast<std::uint32_t>(k))), _mm_setr_epi32(0, 1, 2, 3)));
    _MM_TRANSPOSE4_PS(c0, c1, c2, c3);  // now one cell per vector: x, y, z, number
    const int m = _mm_movemask_ps(ok);
    _mm_storeu_ps(reinterpret_cast<float*>(cell), c0);
    cell += 4 * (m & 1);
    _mm_storeu_ps(reinterpret_cast<float*>(cell), c1);
    cell += 2 * (m & 2);
    _mm_storeu_ps(reinterpret_cast<float*>(cell), c2);
    cell += m & 4;
    _mm_storeu_ps(reinterpret_cast<float*>(cell), c3);
    cell += (m & 8) >> 1;
  };
  // One point as a vector x, y, z, 0: 16-byte loads while a point follows
  // it in the cloud, else three floats.
  auto load = [&](std::size_t i) {
    const float* f = points[i].data();
    if (i + 1 < cloud_size) return _mm_loadu_ps(f);
    return _mm_movelh_ps(_mm_castpd_ps(_mm_load_sd(reinterpret_cast<const double*>(f))), _mm_load_ss(f + 2));
  };
  // Four holes in a row take no part (a range image's holes come in blocks:
  // sky, a window, a dark surface), but a branch per step on it was
  // mispredicted at every edge of a hole: a quarter of a real frame's pass.
  // So, a block at a time, the steps holding a coordinate that is not NaN
  // are listed without a branch, then keyed while the block is in L1; with
  // `list_all` (a subset, whose points are finite as a rule, or a cloud with
  // few holes: the test would cost more than the steps it saves) every step.
  constexpr std::size_t kBlock = 1024;  // points
  std::uint32_t steps[kBlock / 4];      // a step's first point, from the block's first
  const std::size_t whole = n & ~std::size_t(3);
  auto ordered = [](const float* f) { return _mm_cmpord_ps(_mm_loadu_ps(f), _mm_loadu_ps(f)); };
  for (std::size_t block = 0; block < whole; block += kBlock) {
    const std::size_t block_end = std::min(whole, block + kBlock);
    std::size_t listed = 0;
    for (std::size_t k = block; k < block_end; k += 4) {
      steps[listed] = static_cast<std::uint32_t>(k - block);
      if (list_all) {
        ++listed;
        continue;
      }
      const float* f = points[k].data();  // the four points' 12 floats
      listed += _mm_movemask_ps(_mm_or_ps(_mm_or_ps(ordered(f), ordered(f + 4)), ordered(f + 8))) != 0;
    }
    for (std::size_t s = 0; s < listed; ++s) {
      const std::size_t k = block + steps[s];
      makeRoom();  // one compare a step, predicted: the loader's count is right
      __m128 p0, p1, p2, p3;
      if (subset) {
        p0 = load(static_cast<std::size_t>(subset[k]));
        p1 = load(static_cast<std::size_t>(subset[k + 1]));
        p2 = load(static_cast<std::size_t>(subset[k + 2]));
        p3 = load(static_cast<std::size_t>(subset[k + 3]));
      } else {
        p0 = load(k);
        p1 = load(k + 1);
        p2 = load(k + 2);
        p3 = load(k + 3);
      }
      _MM_TRANSPOSE4_PS(p0, p1, p2, p3);  // p0: x of the four, p1: y, p2: z
      four(k, p0, p1, p2);
    }
  }
  const std::size_t k = whole;
  if (k < n) {  // the last one to three points, as lanes of one more step (the unused lanes not ok)
    makeRoom();
    const __m128 nan = _mm_set1_ps(NAN);
    __m128 p[4] = {nan, nan, nan, nan};
    for (std::size_t j = 0; k + j < n; ++j) p[j] = load(subset ? static_cast<std::size_t>(subset[k + j]) : k + j);
    _MM_TRANSPOSE4_PS(p[0], p[1], p[2], p[3]);
    four(k, p[0], p[1], p[2]);
  }
  out.valid = static_cast<std::size_t>(cell - cells) / 4;
  out.skipped = skipped;
  auto lowest = [](__m128 v) {
    alignas(16) float f[4];
    _mm_store_ps(f, v);
    return std::min(std::min(f[0], f[1]), std::min(f[2], f[3]));
  };
  auto highest = [](__m128 v) {
    alignas(16) float f[4];
    _mm_store_ps(f, v);
    return std::max(std::max(f[0], f[1]), std::max(f[2], f[3]));
  };
  out.lo = Eigen::Matrix<std::uint32_t, 3, 1>(static_cast<std::uint32_t>(fastFloor(lowest(lo_x)) + bias),
                                              static_cast<std::uint32_t>(fastFloor(lowest(lo_y)) + bias),
                                              static_cast<std::uint32_t>(fastFloor(lowest(lo_z)) + bias));
  out.hi = Eigen::Matrix<std::uint32_t, 3, 1>(static_cast<std::uint32_t>(fastFloor(highest(hi_x)) + bias),
                                              static_cast<std::uint32_t>(fastFloor(highest(hi_y)) + bias),
                                              static_cast<std::uint32_t>(fastFloor(highest(hi_z)) + bias));
#else
  static_cast<void>(list_all);    // one point at a time here
  static_cast<void>(cloud_size);  // no 16-byte loads to keep inside the cloud
  out.lo.setConstant(~0u);
  out.hi.setConstant(0);
  for (std::size_t k = 0; k < n; ++k) {
    makeRoom();
    Eigen::Vector3i c;
    if (!keyer(points[subset ? subset[k] : k], c, out.skipped)) continue;
    for (int a = 0; a < 3; ++a) {
      cell[a] = static_cast<std::uint32_t>(c[a] + bias);
      out.lo[a] = std::min(out.lo[a], cell[a]);
      out.hi[a] = std::max(out.hi[a], cell[a]);
    }
    cell[3] = static_cast<std::uint32_t>(k);
    cell += 4;
  }
  out.valid = static_cast<std::size_t>(cell - cells) / 4;
#endif
  return out;
}

// A voxel's centroid from the double sum of its points, and its mean colour
// (rounded) from the channel sums: integer sums of 8-bit values are exact,
// as the double sums they replace were.
Eigen::Vector3f meanOf(const Eigen::Vector3d& sum_p, std::uint64_t sum_r, std::uint64_t sum_g, std::uint64_t sum_b,
                       std::uint32_t count, Rgb& color) {
  const double n = count;
  // The sums are below 2^53 (255 per point), so exact as doubles.
  auto mean = [n](std::uint64_t sum) { return static_cast<std::uint8_t>(static_cast<double>(sum) / n + 0.5); };
  color = {mean(sum_r), mean(sum_g), mean(sum_b)};  // round; means are in 0..255
  return (sum_p / n).cast<float>();
}

std::size_t powerOfTwoAtLeast(std::size_t n) {
  std::size_t p = 16;
  while (p < n) p <<= 1;
  return p;
}

// The hash numbering's table from packed voxel keys to provisional ids:
// open addressing with linear probing, at most half full.
class KeyTable {
 public:
  void reset(std::size_t min_slots) {
    const std::size_t slots = powerOfTwoAtLeast(min_slots);
    slots_.assign(slots, Slot{kEmpty, -1});
    shift_ = 64;
    for (std::size_t s = slots; s > 1; s >>= 1) --shift_;
  }
  // The id stored under `key`, or `new_id` after storing it there (`stored`
  // ids so far).
  int findOrInsert(std::uint64_t key, int new_id, std::size_t stored) {
    if (2 * (stored + 1) > slots_.size()) grow();
    const std::size_t mask = slots_.size() - 1;
    for (std::size_t s = slotOf(key);; s = (s + 1) & mask) {
      Slot& slot = slots_[s];
      if (slot.key == key) return slot.id;
      if (slot.key == kEmpty) {
        slot = {key, new_id};
        return new_id;
      }
    }
  }

 private:
  struct Slot {
    std::uint64_t key;
    int id;
  };
  static constexpr std::uint64_t kEmpty = ~0ULL;  // a packed key never has bit 63 set
  std::size_t slotOf(std::uint64_t key) const {
    return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ULL) >> shift_);
  }
  void grow() {
    std::vector<Slot> old;
    old.swap(slots_);
    reset(old.size() * 2);
    const std::size_t mask = slots_.size() - 1;
    for (const Slot& slot : old) {
      if (slot.key == kEmpty) continue;
      std::size_t s = slotOf(slot.key);
      while (slots_[s].key != kEmpty) s = (s + 1) & mask;
      slots_[s] = slot;
    }
  }
  std::vector<Slot> slots_;
  int shift_ = 64;
};

// Working arrays of a build, kept per thread: the sparse and the dense grid
// of a capture, and every capture of a batch, reuse the same pages instead
// of faulting in fresh ones (first touches are most of a cold run's cost).
struct BuildScratch {
  // Sort numbering: per point its cell (biased voxel coordinates and
  // number), then in the same place its word (box index, point number), the
  // sort's scratch and the run starts; per kept voxel its packed key, its
  // run in sorted order and its place in first-seen order.
  RawBuffer<std::uint64_t> per_point;
  RawBuffer<std::uint64_t> voxel_key, voxel_order, order_tmp;
  RawBuffer<std::uint32_t> voxel_first, voxel_count;
  std::vector<std::uint32_t> histogram;
  // Hash numbering: per input point and per provisional voxel.
  std::vector<int> point_voxel;
  std::vector<std::uint64_t> keys;
  std::vector<int> counts, final_id;
  KeyTable table;
  // Then the kept voxels in key order, for the column index.
  std::vector<std::pair<std::uint64_t, int>> kept_by_key;  // packed key and id of each kept voxel
  std::vector<std::uint64_t> kept_keys;                    // the same keys, sorted
};

BuildScratch& buildScratch() {
  thread_local BuildScratch scratch;
  return scratch;
}

// Digits of a radix sort of `bits` bits: at most 12 bits each, so each
// histogram stays in L1 and a pass scatters to at most 4096 places; or 13
// where that saves a pass (the 25 and 26 bits of the 12 mm grid of some
// real frames: a pass costs more than the larger histograms).
struct RadixDigits {
  static constexpr int kMaxWidth = 13;
  int passes = 0, width = 0;
  explicit RadixDigits(int bits) {
    if (bits <= 0) return;
    passes = (bits + 11) / 12;
    if (passes > 1 && bits <= kMaxWidth * (passes - 1)) --passes;
    width = (bits + passes - 1) / passes;
  }
  std::size_t buckets() const { return std::size_t(1) << width; }
};

// Scatter passes of a stable LSD radix sort of v[0..n) on bits [lo, lo +
// passes * width), with each pass's histogram already counted in
// `histogram` (passes x buckets); returns the buffer (v or tmp) that holds
// the result. A digit every element shares is skipped.
// Neighbouring elements mostly share a digit (a voxel's points come in
// runs), and each then waits for the previous one's cursor to be stored:
// the first half is placed from each bucket's start forward, the second
// from its end backward, two independent chains (still stable).
std::uint64_t* radixScatter(std::uint64_t* v, std::uint64_t* tmp, std::size_t n, int lo, const RadixDigits& d,
                            std::uint32_t* histogram) {
  if (n < 2) return v;
  const std::size_t buckets = d.buckets();
  const std::uint64_t mask = buckets - 1;
  std::uint32_t end[std::size_t(1) << RadixDigits::kMaxWidth];
  for (int p = 0; p < d.passes; ++p) {
    std::uint32_t* h = histogram + p * buckets;
    const int shift = lo + p * d.width;
    if (h[(v[0] >> shift) & mask] == n) continue;
    std::uint32_t sum = 0;
    for (std::size_t b = 0; b < buckets; ++b) {
      const std::uint32_t c = h[b];
      h[b] = sum;
      sum += c;
      end[b] = sum;
    }
    const std::size_t half = n / 2;
    for (std::size_t i = 0; i < half; ++i) {
      const std::uint64_t front = v[i], back = v[n - 1 - i];
      tmp[h[(front >> shift) & mask]++] = front;
      tmp[--end[(back >> shift) & mask]] = back;
    }
    if (n % 2) tmp[h[(v[half] >> shift) & mask]] = v[half];  // the middle one
    std::swap(v, tmp);
  }
  return v;
}

// A whole stable LSD radix sort of v[0..n) on bits [lo, lo + bits).
std::uint64_t* radixSort(std::uint64_t* v, std::uint64_t* tmp, std::size_t n, int lo, int bits,
                         std::vector<std::uint32_t>& histogram) {
  const RadixDigits d(bits);
  if (d.passes == 0 || n < 2) return v;
  const std::size_t buckets = d.buckets();
  const std::uint64_t mask = buckets - 1;
  histogram.assign(d.passes * buckets, 0);
  for (int p = 0; p < d.passes; ++p) {
    std::uint32_t* h = histogram.data() + p * buckets;
    const int shift = lo + p * d.width;
    for (std::size_t i = 0; i < n; ++i) ++h[(v[i] >> shift) & mask];
  }
  return radixScatter(v, tmp, n, lo, d, histogram.data());
}

}  // namespace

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
