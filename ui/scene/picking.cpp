#include "cutpoint/scene/picking.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cutpoint::scene {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Ray {
  Eigen::Vector3d origin, dir, forward;
};

// Ray parameter of the entry into an axis-aligned box, or inf.
double hitBox(const Ray& ray, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  double t0 = 0, t1 = kInf;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(ray.dir[a]) < 1e-12) {
      if (ray.origin[a] < lo[a] || ray.origin[a] > hi[a]) return kInf;
      continue;
    }
    double ta = (lo[a] - ray.origin[a]) / ray.dir[a], tb = (hi[a] - ray.origin[a]) / ray.dir[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return kInf;
  }
  return t0;
}

double hitSphere(const Ray& ray, const Eigen::Vector3d& c, double radius) {
  const Eigen::Vector3d oc = ray.origin - c;
  const double b = oc.dot(ray.dir), disc = b * b - (oc.squaredNorm() - radius * radius);
  if (disc < 0) return kInf;
  const double t = -b - std::sqrt(disc);
  return t >= 0 ? t : kInf;
}

double hitDisc(const Ray& ray, const Eigen::Vector3d& c, const Eigen::Vector3d& n, double radius) {
  const double denom = n.dot(ray.dir);
  if (std::abs(denom) < 1e-12) return kInf;
  const double t = n.dot(c - ray.origin) / denom;
  if (t < 0 || (ray.origin + ray.dir * t - c).norm() > radius) return kInf;
  return t;
}

double segmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b, double* t_out) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  *t_out = t;
  return (a + ab * t - p).norm();
}

struct Candidate {
  int priority = std::numeric_limits<int>::min();
  double depth = kInf, distance = kInf;
  bool better(const Candidate& o) const {
    if (priority != o.priority) return priority > o.priority;
    if (depth != o.depth) return depth < o.depth;
    return distance < o.distance;
  }
};
}  // namespace

PickResult pickScene(const Scene& scene, const Camera& camera, int width, int height, double px, double py,
                     const PickOptions& options) {
  Ray ray;
  pixelRay(camera, px, py, width, height, &ray.origin, &ray.dir);
  cameraFrame(camera, nullptr, nullptr, &ray.forward);
  const Eigen::Vector2d cursor(px, py);
  const double along = ray.dir.dot(ray.forward);  // depth per unit of ray parameter

  PickResult best;
  Candidate best_key;
  const auto offer = [&](const Structure& s, int element, double depth, double distance) {
    Candidate key{s.pick_priority, depth, distance};
    if (!key.better(best_key)) return;
    best_key = key;
    best.id = s.pickOf(element);
    best.structure = s.name;
    best.element = element;
    best.depth = depth;
    best.pixel_distance = distance;
  };
  const auto project = [&](const Eigen::Vector3f& p) {
    return projectToPixel(camera, p.cast<double>(), width, height);
  };

  for (const Structure& s : scene.structures) {
    if (!s.visible || !s.pickable || s.opacity <= 0.f) continue;
    const int n = s.elementCount();
    switch (s.kind) {
      case StructureKind::Points:
      case StructureKind::Markers:
      case StructureKind::Text:
        for (int e = 0; e < n; ++e) {
          const auto pr = project(s.positions[e]);
          if (!pr) continue;
          const double reach = options.tolerance_px + (s.kind == StructureKind::Text ? 0.0 : s.sizeOf(e) * 0.5);
          const double d = (pr->pixel - cursor).norm();
          if (d <= reach) offer(s, e, pr->depth, d);
        }
        break;
      case StructureKind::Lines:
        for (int e = 0; e < n; ++e) {
          const auto& line = s.polylines[e];
          for (std::size_t k = 0; k + 1 < line.size(); ++k) {
            const auto a = project(s.positions[line[k]]), b = project(s.positions[line[k + 1]]);
            if (!a || !b) continue;
            double t = 0;
            const double d = segmentDistance(cursor, a->pixel, b->pixel, &t);
            if (d <= options.tolerance_px + s.size * 0.5) offer(s, e, a->depth + (b->depth - a->depth) * t, d);
          }
        }
        break;
      case StructureKind::Cubes:
      case StructureKind::Spheres:
      case StructureKind::Discs:
        for (int e = 0; e < n; ++e) {
          const Eigen::Vector3d c = s.positions[e].cast<double>();
          const double size = s.sizeOf(e);
          double t = kInf;
          if (s.kind == StructureKind::Cubes)
            t = hitBox(ray, c - Eigen::Vector3d::Constant(size * 0.5), c + Eigen::Vector3d::Constant(size * 0.5));
          else if (s.kind == StructureKind::Spheres)
            t = hitSphere(ray, c, size * 0.5);
          else if (e < static_cast<int>(s.normals.size()))
            t = hitDisc(ray, c, s.normals[e].cast<double>().normalized(), size);
          if (t == kInf) continue;
          const auto pr = project(s.positions[e]);
          offer(s, e, t * along, pr ? (pr->pixel - cursor).norm() : 0.0);
        }
        break;
    }
  }
  return best;
}

}  // namespace cutpoint::scene
