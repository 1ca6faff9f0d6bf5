#include "cutpoint/pipeline/voxel_grid_keys.h"

#include <algorithm>
#include <cmath>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "cutpoint/pipeline/voxel_grid.h"

namespace cutpoint::detail {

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

}  // namespace cutpoint::detail
