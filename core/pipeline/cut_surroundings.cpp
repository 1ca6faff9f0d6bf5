#include "cutpoint/pipeline/cut_surroundings.h"

#include <algorithm>
#include <cmath>

namespace cutpoint {

namespace {

// The two finite pixels of line `i` (a row, or with `column` a column)
// farthest apart, as (pixel coordinate, ratio x/z or y/z); false when it
// has fewer than two.
bool lineEnds(const Cloud& cloud, int i, bool column, float& u1, float& a1, float& u2, float& a2) {
  const int n = column ? cloud.height : cloud.width;
  int first = -1, last = -1;
  auto at = [&](int k) -> const Eigen::Vector3f& {
    return cloud
        .points[column ? static_cast<std::size_t>(k) * cloud.width + i : static_cast<std::size_t>(i) * cloud.width + k];
  };
  for (int k = 0; k < n && first < 0; ++k)
    if (isFinitePoint(at(k)) && at(k).z() > 0.f) first = k;
  for (int k = n - 1; k > first && last < 0; --k)
    if (isFinitePoint(at(k)) && at(k).z() > 0.f) last = k;
  if (first < 0 || last < 0 || last - first < n / 4) return false;
  const auto ratio = [&](int k) { return column ? at(k).y() / at(k).z() : at(k).x() / at(k).z(); };
  u1 = static_cast<float>(first), a1 = ratio(first), u2 = static_cast<float>(last), a2 = ratio(last);
  return std::abs(a2 - a1) > 1e-6f;
}

}  // namespace

PixelProjection PixelProjection::of(const Cloud& cloud) {
  PixelProjection p;
  if (!cloud.organized()) return p;
  float u1, a1, u2, a2, v1, b1, v2, b2;
  bool row = false, col = false;
  // From the middle outwards: the middle rows and columns see most of the scene.
  for (int k = 0; k < cloud.height && !row; ++k) {
    const int i = cloud.height / 2 + (k % 2 ? (k + 1) / 2 : -(k / 2));
    if (i >= 0 && i < cloud.height) row = lineEnds(cloud, i, false, u1, a1, u2, a2);
  }
  for (int k = 0; k < cloud.width && !col; ++k) {
    const int i = cloud.width / 2 + (k % 2 ? (k + 1) / 2 : -(k / 2));
    if (i >= 0 && i < cloud.width) col = lineEnds(cloud, i, true, v1, b1, v2, b2);
  }
  if (!row || !col) return p;
  p.fx = (u2 - u1) / (a2 - a1);
  p.cx = u1 - p.fx * a1;
  p.fy = (v2 - v1) / (b2 - b1);
  p.cy = v1 - p.fy * b1;
  p.valid = std::isfinite(p.fx) && std::isfinite(p.fy) && p.fx > 0.f && p.fy > 0.f;
  return p;
}

SurfaceBeside surfaceBeside(const Cloud& cloud, const PixelProjection& projection, const StemModel& stem,
                            const Eigen::Vector3f& center, const Eigen::Vector3f& along,
                            const Eigen::Vector3f& width_axis, float offset, const DetectorConfig& config) {
  SurfaceBeside s;
  if (!projection.valid || !cloud.organized()) return s;
  const float pitch = center.z() / projection.fx;  // a pixel's width at the cut's depth
  const float band = config.surface_test_band;
  // A cut on the stem's silhouette (in front of it, far_front_clearance) has
  // the stem behind it on either side: those samples say nothing of a leaf.
  const bool on_silhouette = stem.found && config.far_front_clearance > 0.f && stem.silhouetteDistance(center) < 0.f;
  for (int a = -1; a <= 1; ++a)
    for (float o = offset; o <= offset + band; o += pitch)
      for (int side = -1; side <= 1; side += 2) {
        const Eigen::Vector3f q =
            center + static_cast<float>(a) * band * along + static_cast<float>(side) * o * width_axis;
        const Eigen::Vector2f px = projection.pixel(q);
        const long u = std::lround(px.x()), v = std::lround(px.y());
        if (u < 0 || v < 0 || u >= cloud.width || v >= cloud.height) continue;
        const Eigen::Vector3f& p =
            cloud.points[static_cast<std::size_t>(v) * cloud.width + static_cast<std::size_t>(u)];
        const bool finite = isFinitePoint(p);
        if (finite && stem.found && stem.surfaceDistance(p) < config.surface_stem_margin) continue;
        if (finite && on_silhouette && stem.silhouetteDistance(p) < 0.f) continue;
        const bool open = !finite || p.z() > center.z() + config.surface_depth_gap;
        (side < 0 ? s.sampled_left : s.sampled_right) += 1;
        (side < 0 ? s.open_left : s.open_right) += open;
      }
  const auto openEnough = [&](int open, int sampled) {
    return static_cast<float>(open) >= config.surface_open_share * static_cast<float>(sampled);
  };
  s.inside_surface = !(openEnough(s.open_left, s.sampled_left) && openEnough(s.open_right, s.sampled_right));
  return s;
}

}  // namespace cutpoint
