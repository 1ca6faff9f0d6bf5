// What the two builds of a voxel grid share (voxel_grid_build_sort.cpp,
// voxel_grid_build_hash.cpp, and the column index in voxel_grid.cpp): the
// per-voxel means, the hash numbering's key table and the working arrays
// kept per thread. Private to the build, not part of the public API.
#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "cutpoint/io/cloud.h"
#include "cutpoint/pipeline/voxel_grid_keys.h"

namespace cutpoint::detail {

// A voxel's centroid from the double sum of its points, and its mean colour
// (rounded) from the channel sums: integer sums of 8-bit values are exact,
// as the double sums they replace were.
inline Eigen::Vector3f meanOf(const Eigen::Vector3d& sum_p, std::uint64_t sum_r, std::uint64_t sum_g,
                              std::uint64_t sum_b, std::uint32_t count, Rgb& color) {
  const double n = count;
  // The sums are below 2^53 (255 per point), so exact as doubles.
  auto mean = [n](std::uint64_t sum) { return static_cast<std::uint8_t>(static_cast<double>(sum) / n + 0.5); };
  color = {mean(sum_r), mean(sum_g), mean(sum_b)};  // round; means are in 0..255
  return (sum_p / n).cast<float>();
}

inline std::size_t powerOfTwoAtLeast(std::size_t n) {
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

inline BuildScratch& buildScratch() {
  thread_local BuildScratch scratch;
  return scratch;
}

}  // namespace cutpoint::detail
