#include "cutpoint/studio/label_tools.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cutpoint::studio {

const char* labelToolName(LabelTool tool) {
  switch (tool) {
    case LabelTool::None:
      return "inspect";
    case LabelTool::FruitTop:
      return "fruit top";
    case LabelTool::Centerline:
      return "centreline";
    case LabelTool::Width:
      return "width";
    case LabelTool::CuttingPoint:
      return "cutting point";
    case LabelTool::Brush:
      return "brush";
    case LabelTool::Rectangle:
      return "rectangle";
  }
  return "";
}

namespace {
// World to view pixels, as scene::projectToPixel, inlined for whole clouds.
struct Projector {
  Eigen::Vector3d eye, right, up, forward;
  double focal = 1, cx = 0, cy = 0, parallel_scale = 0;
  bool parallel = false;
  explicit Projector(const ViewGeometry& v) {
    scene::cameraFrame(v.camera, &right, &up, &forward);
    eye = v.camera.position;
    cx = v.width * 0.5;
    cy = v.height * 0.5;
    parallel = v.camera.parallel;
    parallel_scale = v.camera.parallel_scale;
    // Pixels per unit of (lateral / depth) at the view's vertical angle.
    focal = cy / std::tan(0.5 * v.camera.view_angle_deg * 3.14159265358979323846 / 180.0);
  }
  bool operator()(const Eigen::Vector3f& pf, double* px, double* py, double* depth) const {
    const Eigen::Vector3d d = pf.cast<double>() - eye;
    const double z = d.dot(forward);
    if (!parallel && z <= 1e-6) return false;
    const double scale = parallel ? cy / parallel_scale : focal / z;
    *px = cx + d.dot(right) * scale;
    *py = cy - d.dot(up) * scale;
    *depth = z;
    return true;
  }
};
}  // namespace

std::optional<LabelPoint> snapToCloud(const Cloud& cloud, const ViewGeometry& view, double px, double py,
                                      const SnapSettings& settings) {
  if (view.width <= 0 || view.height <= 0) return std::nullopt;
  const Projector project(view);
  const double tol2 = settings.tolerance_px * settings.tolerance_px;
  struct Candidate {
    std::size_t index;
    double d2, depth;
  };
  std::vector<Candidate> near;
  double best = std::numeric_limits<double>::max();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!isFinitePoint(cloud.points[i])) continue;
    double x, y, depth;
    if (!project(cloud.points[i], &x, &y, &depth)) continue;
    const double d2 = (x - px) * (x - px) + (y - py) * (y - py);
    if (d2 > tol2) continue;
    near.push_back({i, d2, depth});
    best = std::min(best, d2);
  }
  if (near.empty()) return std::nullopt;
  const double limit = std::pow(std::sqrt(best) + settings.tie_px, 2);
  const Candidate* chosen = nullptr;
  for (const Candidate& c : near)
    if (c.d2 <= limit && (!chosen || c.depth < chosen->depth)) chosen = &c;
  LabelPoint p;
  p.index = static_cast<std::int64_t>(chosen->index);
  p.position = cloud.points[chosen->index].cast<double>();
  return p;
}

namespace {
// Points whose projection passes `inside` and that are not hidden behind
// nearer points: a min-depth buffer over the box the selection spans.
template <class Inside>
std::vector<std::uint32_t> visiblePointsIn(const Cloud& cloud, const ViewGeometry& view, double lx, double ly,
                                           double hx, double hy, const VisibilitySettings& vis, Inside inside) {
  std::vector<std::uint32_t> out;
  if (view.width <= 0 || view.height <= 0) return out;
  const Projector project(view);
  const int x0 = std::max(0, static_cast<int>(std::floor(lx)) - vis.splat_px);
  const int y0 = std::max(0, static_cast<int>(std::floor(ly)) - vis.splat_px);
  const int x1 = std::min(view.width - 1, static_cast<int>(std::ceil(hx)) + vis.splat_px);
  const int y1 = std::min(view.height - 1, static_cast<int>(std::ceil(hy)) + vis.splat_px);
  if (x1 < x0 || y1 < y0) return out;
  const int bw = x1 - x0 + 1, bh = y1 - y0 + 1;
  std::vector<double> zbuf(static_cast<std::size_t>(bw) * bh, std::numeric_limits<double>::max());
  struct Hit {
    std::uint32_t index;
    int x, y;
    double depth;
  };
  std::vector<Hit> hits;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!isFinitePoint(cloud.points[i])) continue;
    double x, y, depth;
    if (!project(cloud.points[i], &x, &y, &depth)) continue;
    const int ix = static_cast<int>(std::floor(x)), iy = static_cast<int>(std::floor(y));
    if (ix < x0 || iy < y0 || ix > x1 || iy > y1) continue;
    for (int dy = -vis.splat_px; dy <= vis.splat_px; ++dy)
      for (int dx = -vis.splat_px; dx <= vis.splat_px; ++dx) {
        const int bx = ix + dx - x0, by = iy + dy - y0;
        if (bx < 0 || by < 0 || bx >= bw || by >= bh) continue;
        double& z = zbuf[static_cast<std::size_t>(by) * bw + bx];
        z = std::min(z, depth);
      }
    if (inside(x, y)) hits.push_back({static_cast<std::uint32_t>(i), ix - x0, iy - y0, depth});
  }
  for (const Hit& h : hits) {
    const double front = zbuf[static_cast<std::size_t>(h.y) * bw + h.x];
    if (h.depth <= front + vis.depth_tolerance_m + vis.depth_tolerance_rel * h.depth) out.push_back(h.index);
  }
  return out;
}
}  // namespace

std::vector<std::uint32_t> pointsInCircle(const Cloud& cloud, const ViewGeometry& view, double px, double py,
                                          double radius_px, const VisibilitySettings& visibility) {
  const double r2 = radius_px * radius_px;
  return visiblePointsIn(cloud, view, px - radius_px, py - radius_px, px + radius_px, py + radius_px, visibility,
                         [&](double x, double y) { return (x - px) * (x - px) + (y - py) * (y - py) <= r2; });
}

std::vector<std::uint32_t> pointsInRectangle(const Cloud& cloud, const ViewGeometry& view, double x0, double y0,
                                             double x1, double y1, const VisibilitySettings& visibility) {
  const double lx = std::min(x0, x1), hx = std::max(x0, x1), ly = std::min(y0, y1), hy = std::max(y0, y1);
  return visiblePointsIn(cloud, view, lx, ly, hx, hy, visibility,
                         [&](double x, double y) { return x >= lx && x <= hx && y >= ly && y <= hy; });
}

LabelPoint nearestCloudPoint(const Cloud& cloud, const Eigen::Vector3d& p) {
  LabelPoint best;
  best.position = p;
  double d2 = std::numeric_limits<double>::max();
  const Eigen::Vector3f pf = p.cast<float>();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!isFinitePoint(cloud.points[i])) continue;
    const double d = (cloud.points[i] - pf).squaredNorm();
    if (d < d2) {
      d2 = d;
      best.index = static_cast<std::int64_t>(i);
      best.position = cloud.points[i].cast<double>();
    }
  }
  return best;
}

LabelledTarget labelFromDetection(const Trace& trace, int t) {
  LabelledTarget label;
  if (!trace.cloud || t < 0 || t >= static_cast<int>(trace.targets.size())) return label;
  const Cloud& cloud = *trace.cloud;
  const TargetTrace& target = trace.targets[t];
  label.fruit_top = nearestCloudPoint(cloud, target.fruit_top.cast<double>());
  label.note = "from detection T" + std::to_string(t) + (target.accepted ? "" : " (rejected: " + target.reason + ")");
  const int d = target.chosen_direction;
  if (d < 0 || d >= static_cast<int>(target.directions.size())) return label;
  const DirectionTrace& dir = target.directions[d];
  const PathChoice& choice = dir.choice;
  if (choice.path < 0 || choice.path >= static_cast<int>(dir.paths.paths.size())) return label;
  const std::vector<int>& path = dir.paths.paths[choice.path];
  // Fruit side first: the searched stretch starts at the fruit end.
  int from = 0, to = static_cast<int>(path.size()) - 1;
  if (choice.segment_begin >= 0 && choice.segment_end >= 0) {
    from = choice.segment_begin;
    to = choice.segment_end;
  }
  const int step = from <= to ? 1 : -1;
  for (int i = from;; i += step) {
    if (i >= 0 && i < static_cast<int>(path.size()))
      label.centerline.push_back(nearestCloudPoint(cloud, dir.graph.nodes[path[i]].center.cast<double>()));
    if (i == to) break;
  }
  if (choice.node >= 0 && choice.node < static_cast<int>(dir.graph.nodes.size())) {
    const SliceNode& node = dir.graph.nodes[choice.node];
    const Eigen::Vector3d c = node.center.cast<double>(), across = dir.graph.width_axis.cast<double>();
    WidthMeasurement w;
    w.a = nearestCloudPoint(cloud, c - across * (node.width * 0.5));
    w.b = nearestCloudPoint(cloud, c + across * (node.width * 0.5));
    label.widths.push_back(w);
  }
  if (target.accepted) label.cutting_point = nearestCloudPoint(cloud, target.cutting_point.cast<double>());
  return label;
}

}  // namespace cutpoint::studio
