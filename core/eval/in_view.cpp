// What one view shows of each ground-truth target: its fruit's points and
// how much of its peduncle's scoring window has cloud points on it. Neither
// changes the scoring; they explain misses (missReason, the seen rows of
// table1Text).
#include <algorithm>
#include <cmath>

#include "cutpoint/eval/evaluation.h"
#include "cutpoint/pipeline/cut_surroundings.h"

namespace cutpoint {

std::vector<int> fruitPointsInView(const GroundTruth& gt, const std::vector<Eigen::Vector3f>& points) {
  std::vector<int> counts;
  for (const GroundTruthTarget& t : gt.targets) {
    if (t.fruit_radius_m <= 0 || t.fruit_center.isZero()) {
      counts.push_back(-1);
      continue;
    }
    const Eigen::Vector3f center = t.fruit_center.cast<float>();
    const float reach = static_cast<float>(t.fruit_radius_m);
    int inside = 0;
    for (const Eigen::Vector3f& p : points) inside += (p - center).squaredNorm() <= reach * reach;  // NaN: false
    counts.push_back(inside);
  }
  return counts;
}

namespace {

struct WindowSample {
  Eigen::Vector3d position, tangent;
};

// Positions every kWindowSampleStep of arc length along `polyline` from arc
// `from` to arc `to` (metres), both ends included, with the direction there.
std::vector<WindowSample> samplesAlong(const std::vector<Eigen::Vector3d>& polyline, double from, double to) {
  std::vector<WindowSample> out;
  double walked = 0, next = from;
  for (std::size_t k = 0; k + 1 < polyline.size(); ++k) {
    const Eigen::Vector3d a = polyline[k], b = polyline[k + 1];
    const double len = (b - a).norm();
    while (len > 0 && next <= to && next <= walked + len) {
      out.push_back({a + (b - a) * ((next - walked) / len), (b - a) / len});
      next += kWindowSampleStep;
    }
    walked += len;
  }
  return out;
}

// Whether `q` shows the peduncle at sample `s`: within `reach` of its
// centerline and beside `s` along it (within `along`), not a point of the
// peduncle farther on.
bool shows(const Eigen::Vector3d& q, const WindowSample& s, double reach, double along) {
  const Eigen::Vector3d r = q - s.position;
  const double a = r.dot(s.tangent);
  return std::abs(a) <= along && (r - a * s.tangent).norm() <= reach;  // NaN: false
}

}  // namespace

std::vector<double> peduncleWindowSeen(const GroundTruth& gt, const Cloud& cloud, const MatchRules& rules) {
  const PixelProjection projection = PixelProjection::of(cloud);
  std::vector<double> shares;
  for (const GroundTruthTarget& t : gt.targets) {
    double length = 0;
    for (std::size_t k = 0; k + 1 < t.peduncle_centerline.size(); ++k)
      length += (t.peduncle_centerline[k + 1] - t.peduncle_centerline[k]).norm();
    const std::vector<WindowSample> samples =
        samplesAlong(t.peduncle_centerline, rules.min_fraction * length, rules.max_fraction * length);
    if (samples.empty()) {
      shares.push_back(-1);
      continue;
    }
    // Where a reported point would count as on the peduncle (scoreScene's
    // tolerance): a cloud point there is the view showing that stretch.
    const double reach = t.peduncle_radius_m + rules.peduncle_margin_m;
    int seen = 0;
    if (projection.valid) {
      // The pixels the peduncle covers at each sample: a fruit or leaf in
      // front of it there returns a point nearer the camera than the reach.
      for (const WindowSample& s : samples) {
        const double z = s.position.z();
        if (z <= 0) continue;
        const double pitch = z / projection.fx;  // a pixel's width there
        const Eigen::Vector2f px = projection.pixel(s.position.cast<float>());
        const int half = std::max(1, static_cast<int>(std::ceil(t.peduncle_radius_m / pitch)));
        const int u0 = static_cast<int>(std::lround(px.x())), v0 = static_cast<int>(std::lround(px.y()));
        bool hit = false;
        for (int v = std::max(0, v0 - half); v <= std::min(cloud.height - 1, v0 + half) && !hit; ++v)
          for (int u = std::max(0, u0 - half); u <= std::min(cloud.width - 1, u0 + half) && !hit; ++u)
            hit = shows(cloud
                            .points[static_cast<std::size_t>(v) * static_cast<std::size_t>(cloud.width) +
                                    static_cast<std::size_t>(u)]
                            .cast<double>(),
                        s, reach, std::max(kWindowSampleStep, pitch));
        seen += hit;
      }
    } else {
      // An unorganized cloud: any point within the reach, along the
      // centerline too (a fruit's or the stem's, or the peduncle's a few mm
      // on, so the share errs towards "seen").
      Eigen::Vector3d lo = samples.front().position, hi = lo;
      for (const WindowSample& s : samples) {
        lo = lo.cwiseMin(s.position);
        hi = hi.cwiseMax(s.position);
      }
      lo.array() -= reach;
      hi.array() += reach;
      std::vector<Eigen::Vector3d> near;  // one pass over the cloud, then the samples against the few near the window
      for (const Eigen::Vector3f& p : cloud.points) {
        const Eigen::Vector3d q = p.cast<double>();
        if ((q.array() >= lo.array()).all() && (q.array() <= hi.array()).all()) near.push_back(q);  // NaN: false
      }
      for (const WindowSample& s : samples)
        seen +=
            std::any_of(near.begin(), near.end(), [&](const Eigen::Vector3d& q) { return shows(q, s, reach, reach); });
    }
    shares.push_back(static_cast<double>(seen) / static_cast<double>(samples.size()));
  }
  return shares;
}

}  // namespace cutpoint
