#include "cutpoint/pipeline/depth_smoothing.h"

#include <algorithm>
#include <cmath>

namespace cutpoint {

bool anyFartherThan(const Cloud& cloud, const std::vector<int>& indices, float from_depth) {
  for (int i : indices)
    if (cloud.points[static_cast<std::size_t>(i)].z() > from_depth) return true;  // NaN compares false
  return false;
}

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
    float near[9];
    int count = 0;
    for (int v = std::max(0, y - 1); v <= std::min(h - 1, y + 1); ++v)
      for (int u = std::max(0, x - 1); u <= std::min(w - 1, x + 1); ++u) {
        const float q = cloud.points[static_cast<std::size_t>(v) * w + u].z();
        if (std::abs(q - z) <= tolerance) near[count++] = q;  // NaN fails the test; p itself passes
      }
    std::nth_element(near, near + count / 2, near + count);
    out.points[static_cast<std::size_t>(i)] = p * (near[count / 2] / z);
  }
  return out;
}

}  // namespace cutpoint
