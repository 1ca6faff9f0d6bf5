// A stable LSD radix sort of 64-bit words, for the sort build of a voxel
// grid (voxel_grid_build_sort.cpp). Inline here, so the build's calls inline
// it as they did when it lived beside the build. Private to the build, not
// part of the public API.
#pragma once
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace cutpoint::detail {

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
inline std::uint64_t* radixScatter(std::uint64_t* v, std::uint64_t* tmp, std::size_t n, int lo, const RadixDigits& d,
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
inline std::uint64_t* radixSort(std::uint64_t* v, std::uint64_t* tmp, std::size_t n, int lo, int bits,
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

}  // namespace cutpoint::detail
