// Keying a voxel grid's points by their voxel, for the two builds
// (voxel_grid_build_sort.cpp, voxel_grid_build_hash.cpp): the keyer both call
// per point, inline here because it runs in their hot loops, and the sort
// build's one pass over the cloud (voxel_grid_keys.cpp). Private to the
// build, not part of the public API.
#pragma once
#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>

namespace cutpoint::detail {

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

// The one pass over the cloud that keys every point taking part into
// `buffer` (voxel_grid_keys.cpp says how).
KeyedPoints keyPoints(const PointKeyer& keyer, const Eigen::Vector3f* points, std::size_t cloud_size, const int* subset,
                      std::size_t n, std::size_t expected, bool list_all, RawBuffer<std::uint64_t>& buffer);

}  // namespace cutpoint::detail
