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

// The median (the element of rank count / 2) of the `count` finite values
// among nine, the others +infinity: each value's rank counted without a
// branch (ties by position), over all nine, whose fixed count the compiler
// unrolls. The neighbours' depths are noise, so every compare of a sort or
// nth_element was a coin toss for the branch predictor, the most of a
// pixel's time. The infinities rank above every finite value, so the finite
// ones' ranks are their ranks among themselves.
constexpr int kNeighbourhood = 9;  // 3x3 pixels
float medianOf(const float (&values)[kNeighbourhood], int count) {
  float median = values[0];
  for (int j = 0; j < kNeighbourhood; ++j) {
    int rank = 0;
    for (int k = 0; k < kNeighbourhood; ++k)
      rank += static_cast<int>(values[k] < values[j]) + static_cast<int>((values[k] == values[j]) & (k < j));
    median = rank == count / 2 ? values[j] : median;
  }
  return median;
}

}  // namespace

Cloud smoothFarDepth(const Cloud& cloud, const std::vector<int>& indices, float from_depth, float tolerance_per_m2) {
  Cloud out = cloud;
  if (!cloud.organized()) return out;
  const int w = cloud.width, h = cloud.height;
  for (int i : indices) {
    const Eigen::Vector3f& p = cloud.points[static_cast<std::size_t>(i)];
    const float z = p.z();
    if (!(z > from_depth) || !isFinitePoint(p)) continue;
    const int x = i % w, y = i / w;
    const float tolerance = tolerance_per_m2 * z * z;
    float near[kNeighbourhood];
    std::fill(near, near + kNeighbourhood, std::numeric_limits<float>::infinity());
    int count = 0;
    for (int v = std::max(0, y - 1); v <= std::min(h - 1, y + 1); ++v)
      for (int u = std::max(0, x - 1); u <= std::min(w - 1, x + 1); ++u) {
        const float q = cloud.points[static_cast<std::size_t>(v) * w + u].z();
        const bool within = std::abs(q - z) <= tolerance;  // NaN fails the test; p itself passes
        near[count] = within ? q : near[count];
        count += within;
      }
    out.points[static_cast<std::size_t>(i)] = p * (medianOf(near, count) / z);
  }
  return out;
}

}  // namespace cutpoint
