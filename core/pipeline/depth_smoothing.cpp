#include "cutpoint/pipeline/depth_smoothing.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cutpoint {

bool anyFartherThan(const Cloud& cloud, const std::vector<int>& indices, float from_depth) {
  for (int i : indices)
    if (cloud.points[static_cast<std::size_t>(i)].z() > from_depth) return true;  // NaN compares false
  return false;
}

namespace {

// One compare-exchange of a sorting network: the lower value to `low`.
inline void compareExchange(float& low, float& high) {
  const float a = low, b = high;
  low = std::min(a, b);
  high = std::max(a, b);
}

// `cloud` as its copy constructor would copy it, but the points as one array
// of floats: std::vector copies Eigen vectors one at a time (8 instructions
// each, 7.4 M on a 1280x720 frame, more than the smoothing itself), floats
// with one memmove.
Cloud copyOf(const Cloud& cloud) {
  static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "points lie back to back as floats");
  static_assert(sizeof(Cloud) == sizeof(cloud.points) + sizeof(cloud.colors) + sizeof(cloud.labels) + 2 * sizeof(int) +
                                     sizeof(cloud.source) + sizeof(cloud.finite_count),
                "a field Cloud gained: copy it here too");
  Cloud out;
  out.points.resize(cloud.points.size());
  if (!cloud.points.empty()) {
    const float* const from = cloud.points.front().data();
    std::copy(from, from + 3 * cloud.points.size(), out.points.front().data());
  }
  out.colors = cloud.colors;
  out.labels = cloud.labels;
  out.width = cloud.width;
  out.height = cloud.height;
  out.source = cloud.source;
  out.finite_count = cloud.finite_count;
  return out;
}

}  // namespace

float medianOfNine(float (&values)[kMedianNeighbourhood], int count) {
  // A sorting network of 25 compare-exchanges (sort the three triples, the
  // three columns, then the diagonals): each a min and a max with no branch.
  // The neighbours' depths are noise, so every compare of a sort or
  // nth_element was a coin toss for the branch predictor; ranking each value
  // against all nine took 81 compares.
  compareExchange(values[0], values[1]);
  compareExchange(values[3], values[4]);
  compareExchange(values[6], values[7]);
  compareExchange(values[1], values[2]);
  compareExchange(values[4], values[5]);
  compareExchange(values[7], values[8]);
  compareExchange(values[0], values[1]);
  compareExchange(values[3], values[4]);
  compareExchange(values[6], values[7]);
  compareExchange(values[0], values[3]);
  compareExchange(values[3], values[6]);
  compareExchange(values[0], values[3]);
  compareExchange(values[1], values[4]);
  compareExchange(values[4], values[7]);
  compareExchange(values[1], values[4]);
  compareExchange(values[2], values[5]);
  compareExchange(values[5], values[8]);
  compareExchange(values[2], values[5]);
  compareExchange(values[1], values[3]);
  compareExchange(values[5], values[7]);
  compareExchange(values[2], values[6]);
  compareExchange(values[4], values[6]);
  compareExchange(values[2], values[4]);
  compareExchange(values[2], values[3]);
  compareExchange(values[5], values[6]);
  // The infinities sort above every finite value, so the finite ones come
  // first, in order.
  return values[count / 2];
}

float medianOfAllNine(float (&values)[kMedianNeighbourhood]) {
  // Each row of three sorted, the median of nine is the median of the
  // rows' medians, their minima's largest and their maxima's smallest: 30
  // min and max where sorting all nine takes 50.
  constexpr int kRow = 3;  // of the 3x3 neighbourhood
  float* const v = values;
  for (int row = 0; row < kMedianNeighbourhood; row += kRow) {
    compareExchange(v[row], v[row + 1]);
    compareExchange(v[row + 1], v[row + 2]);
    compareExchange(v[row], v[row + 1]);
  }
  const auto medianOfThree = [](float a, float b, float c) {
    return std::max(std::min(a, b), std::min(std::max(a, b), c));
  };
  const float lows = std::max(std::max(v[0], v[3]), v[6]);
  const float middles = medianOfThree(v[1], v[4], v[7]);
  const float highs = std::min(std::min(v[2], v[5]), v[8]);
  return medianOfThree(lows, middles, highs);
}

Cloud smoothFarDepth(const Cloud& cloud, const std::vector<int>& indices, float from_depth, float tolerance_per_m2) {
  Cloud out = copyOf(cloud);
  if (!cloud.organized()) return out;
  const int w = cloud.width, h = cloud.height;
  const Eigen::Vector3f* const points = cloud.points.data();
  constexpr float kNone = std::numeric_limits<float>::infinity();  // sorts above every neighbour kept
  for (int i : indices) {
    const Eigen::Vector3f& p = points[i];
    const float z = p.z();
    if (!(z > from_depth) || !isFinitePoint(p)) continue;
    const int x = i % w, y = i / w;
    const float tolerance = tolerance_per_m2 * z * z;
    float near[kMedianNeighbourhood];
    int count = 0;
    if (x > 0 && x < w - 1 && y > 0 && y < h - 1) {
      // Inside the image, the nine neighbours without a bounds check each,
      // and each in its own slot: the median sorts all nine, so where the
      // ones kept lie among them does not change it.
      const Eigen::Vector3f* const rows[3] = {points + (i - w - 1), points + (i - 1), points + (i + w - 1)};
      for (int r = 0; r < 3; ++r)
        for (int u = 0; u < 3; ++u) {
          const float q = rows[r][u].z();
          const bool within = std::abs(q - z) <= tolerance;  // NaN fails the test; p itself passes
          near[3 * r + u] = within ? q : kNone;
          count += within;
        }
    } else {
      std::fill(near, near + kMedianNeighbourhood, kNone);
      for (int v = std::max(0, y - 1); v <= std::min(h - 1, y + 1); ++v)
        for (int u = std::max(0, x - 1); u <= std::min(w - 1, x + 1); ++u) {
          const float q = points[static_cast<std::size_t>(v) * w + u].z();
          const bool within = std::abs(q - z) <= tolerance;
          near[count] = within ? q : near[count];
          count += within;
        }
    }
    const float median = count == kMedianNeighbourhood ? medianOfAllNine(near) : medianOfNine(near, count);
    out.points[static_cast<std::size_t>(i)] = p * (median / z);
  }
  return out;
}

}  // namespace cutpoint
