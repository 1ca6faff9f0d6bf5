#include "cutpoint/scene/camera.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "cutpoint/io/atomic_file.h"
#include "cutpoint/io/errors.h"

namespace cutpoint::scene {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDegenerate = 1e-9;
double toRad(double deg) { return deg * kPi / 180.0; }

// `v` made perpendicular to `axis`; `fallback` if that leaves nothing.
Eigen::Vector3d perpendicular(const Eigen::Vector3d& v, const Eigen::Vector3d& axis, const Eigen::Vector3d& fallback) {
  Eigen::Vector3d p = v - axis * axis.dot(v);
  if (p.norm() < 1e-6) p = fallback - axis * axis.dot(fallback);
  if (p.norm() < 1e-6) p = axis.unitOrthogonal();
  return p.normalized();
}

bool sensorGeometry(StructureKind k) {
  return k == StructureKind::Points || k == StructureKind::Cubes || k == StructureKind::Spheres;
}
}  // namespace

void cameraFrame(const Camera& c, Eigen::Vector3d* right, Eigen::Vector3d* up, Eigen::Vector3d* forward) {
  Eigen::Vector3d f = c.focal_point - c.position;
  f = f.norm() > kDegenerate ? f.normalized() : Eigen::Vector3d(0, 0, 1);
  const Eigen::Vector3d u0 = perpendicular(c.view_up, f, Eigen::Vector3d(0, -1, 0));
  const Eigen::Vector3d r = f.cross(u0).normalized();
  if (right) *right = r;
  if (up) *up = r.cross(f).normalized();
  if (forward) *forward = f;
}

std::optional<Projection> projectToPixel(const Camera& c, const Eigen::Vector3d& world, int width, int height) {
  Eigen::Vector3d r, u, f;
  cameraFrame(c, &r, &u, &f);
  const Eigen::Vector3d d = world - c.position;
  const double zc = d.dot(f), xc = d.dot(r), yc = d.dot(u);
  const double aspect = double(width) / std::max(1, height);
  double nx, ny;
  if (c.parallel) {
    nx = xc / (c.parallel_scale * aspect);
    ny = yc / c.parallel_scale;
  } else {
    if (zc <= kDegenerate) return std::nullopt;
    const double t = std::tan(toRad(c.view_angle_deg) * 0.5);
    nx = xc / (zc * t * aspect);
    ny = yc / (zc * t);
  }
  Projection p;
  p.pixel = Eigen::Vector2d((nx + 1.0) * 0.5 * width, (1.0 - ny) * 0.5 * height);
  p.depth = zc;
  return p;
}

void pixelRay(const Camera& c, double px, double py, int width, int height, Eigen::Vector3d* origin,
              Eigen::Vector3d* direction) {
  Eigen::Vector3d r, u, f;
  cameraFrame(c, &r, &u, &f);
  const double aspect = double(width) / std::max(1, height);
  const double nx = 2.0 * px / std::max(1, width) - 1.0, ny = 1.0 - 2.0 * py / std::max(1, height);
  if (c.parallel) {
    *origin = c.position + r * nx * c.parallel_scale * aspect + u * ny * c.parallel_scale;
    *direction = f;
  } else {
    const double t = std::tan(toRad(c.view_angle_deg) * 0.5);
    *origin = c.position;
    *direction = (f + r * nx * t * aspect + u * ny * t).normalized();
  }
}

Camera framePoints(const std::vector<Eigen::Vector3f>& points, const Eigen::Vector3d& direction,
                   const Eigen::Vector3d& view_up, double aspect, const CameraFit& fit) {
  Bounds b;
  for (const auto& p : points) b.extend(p);
  Camera cam = frameBounds(b, direction, view_up, aspect, fit);
  if (!b.valid()) return cam;
  Eigen::Vector3d r, u, f;
  cameraFrame(cam, &r, &u, &f);
  // Centre on the points' extent across the view, then the nearest distance
  // at which each point is inside the frustum.
  double lo_r = 1e300, hi_r = -1e300, lo_u = 1e300, hi_u = -1e300;
  for (const auto& pf : points) {
    const Eigen::Vector3d p = pf.cast<double>();
    if (!p.allFinite()) continue;
    lo_r = std::min(lo_r, p.dot(r)), hi_r = std::max(hi_r, p.dot(r));
    lo_u = std::min(lo_u, p.dot(u)), hi_u = std::max(hi_u, p.dot(u));
  }
  const Eigen::Vector3d c0 = b.center().cast<double>();
  const Eigen::Vector3d c = c0 + r * ((lo_r + hi_r) * 0.5 - c0.dot(r)) + u * ((lo_u + hi_u) * 0.5 - c0.dot(u));
  const double tv = std::tan(toRad(fit.view_angle_deg) * 0.5), th = tv * std::max(aspect, 1e-3);
  double dist = 1e-3;
  for (const auto& pf : points) {
    const Eigen::Vector3d o = (pf.cast<double>() - c) * fit.margin;
    if (!o.allFinite()) continue;
    const double z = o.dot(f);
    dist = std::max({dist, std::abs(o.dot(r)) / th - z, std::abs(o.dot(u)) / tv - z, -z + 1e-3});
  }
  cam.focal_point = c;
  cam.position = c - f * dist;
  return cam;
}

Camera frameBounds(const Bounds& bounds, const Eigen::Vector3d& direction, const Eigen::Vector3d& view_up,
                   double aspect, const CameraFit& fit) {
  Camera cam;
  cam.view_angle_deg = fit.view_angle_deg;
  const Eigen::Vector3d f = direction.norm() > kDegenerate ? direction.normalized() : Eigen::Vector3d(0, 0, 1);
  cam.view_up = perpendicular(view_up, f, Eigen::Vector3d(0, -1, 0));
  const Eigen::Vector3d r = f.cross(cam.view_up).normalized();
  const Eigen::Vector3d c = bounds.valid() ? bounds.center().cast<double>() : Eigen::Vector3d(0, 0, 1);
  const double tv = std::tan(toRad(fit.view_angle_deg) * 0.5), th = tv * std::max(aspect, 1e-3);
  // The nearest distance at which every box corner is inside the frustum.
  double dist = 1e-3;
  if (bounds.valid())
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d corner((k & 1) ? bounds.max.x() : bounds.min.x(), (k & 2) ? bounds.max.y() : bounds.min.y(),
                                   (k & 4) ? bounds.max.z() : bounds.min.z());
      const Eigen::Vector3d o = (corner - c) * fit.margin;
      const double z = o.dot(f);
      dist = std::max({dist, std::abs(o.dot(r)) / th - z, std::abs(o.dot(cam.view_up)) / tv - z, -z + 1e-3});
    }
  cam.focal_point = c;
  cam.position = c - f * dist;
  cam.parallel_scale = bounds.valid() ? std::max(1e-3, double(bounds.radius()) * fit.margin) : 1.0;
  return cam;
}

namespace {
// Visible sensor geometry (points, cubes, spheres) in front of the sensor.
std::vector<Eigen::Vector3d> sensorPoints(const Scene& scene) {
  std::vector<Eigen::Vector3d> out;
  for (const Structure& s : scene.structures) {
    if (!s.visible || !sensorGeometry(s.kind)) continue;
    for (const auto& pf : s.positions) {
      const Eigen::Vector3d p = pf.cast<double>();
      if (p.allFinite() && p.z() > 1e-3) out.push_back(p);
    }
  }
  return out;
}

double quantile(std::vector<double>& v, double q) {
  const auto nth =
      v.begin() + static_cast<long>(std::floor(std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1)));
  std::nth_element(v.begin(), nth, v.end());
  return *nth;
}

// The [lo, hi] quantile range of the points' image-plane tangents along
// `right` and `up` (as seen from the origin looking along +z).
struct TangentRange {
  double x_lo = 0, x_hi = 0, y_lo = 0, y_hi = 0;
};
TangentRange tangentRange(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& right,
                          const Eigen::Vector3d& up, double q) {
  std::vector<double> tx, ty;
  tx.reserve(points.size());
  ty.reserve(points.size());
  for (const auto& p : points) {
    tx.push_back(p.dot(right) / p.z());
    ty.push_back(p.dot(up) / p.z());
  }
  const double lo = 1.0 - std::clamp(q, 0.5, 1.0);
  TangentRange r;
  r.x_lo = quantile(tx, lo);
  r.x_hi = quantile(tx, 1.0 - lo);
  r.y_lo = quantile(ty, lo);
  r.y_hi = quantile(ty, 1.0 - lo);
  return r;
}
}  // namespace

double framedAspect(const Scene& scene) {
  const std::vector<Eigen::Vector3d> points = sensorPoints(scene);
  if (points.empty() || scene.front_direction) return 0;
  const Eigen::Vector3d f(0, 0, 1);
  const Eigen::Vector3d u = perpendicular(scene.up.cast<double>(), f, Eigen::Vector3d(0, -1, 0));
  const Eigen::Vector3d r = f.cross(u).normalized();
  const TangentRange t = tangentRange(points, r, u, scene.front_fit_quantile);
  const double h = t.y_hi - t.y_lo;
  return h > kDegenerate ? (t.x_hi - t.x_lo) / h : 0;
}

Camera frontCamera(const Scene& scene, double aspect, const CameraFit& fit) {
  const Eigen::Vector3d up = scene.up.cast<double>();
  if (scene.front_direction) return frameBounds(scene.bounds(), scene.front_direction->cast<double>(), up, aspect, fit);
  Camera cam;
  cam.position = Eigen::Vector3d::Zero();
  const std::vector<Eigen::Vector3d> points = sensorPoints(scene);
  if (points.empty()) return frameBounds(scene.bounds(), Eigen::Vector3d(0, 0, 1), up, aspect, fit);
  // Look at the middle of the cloud's extent (a cloud off the optical axis
  // still fills the view), with the capture's up as view-up.
  const Eigen::Vector3d z(0, 0, 1);
  const Eigen::Vector3d u0 = perpendicular(up, z, Eigen::Vector3d(0, -1, 0));
  const Eigen::Vector3d r0 = z.cross(u0).normalized();
  const TangentRange t = tangentRange(points, r0, u0, scene.front_fit_quantile);
  const Eigen::Vector3d f = (z + r0 * (t.x_lo + t.x_hi) * 0.5 + u0 * (t.y_lo + t.y_hi) * 0.5).normalized();
  cam.view_up = perpendicular(up, f, u0);
  const Eigen::Vector3d r = f.cross(cam.view_up).normalized();
  // Half-angle each point needs, as tan; fit a quantile of them.
  std::vector<double> need, depths;
  need.reserve(points.size());
  depths.reserve(points.size());
  for (const auto& p : points) {
    const double depth = p.dot(f);
    if (depth <= 1e-3) continue;
    need.push_back(std::max(std::abs(p.dot(cam.view_up)), std::abs(p.dot(r)) / std::max(aspect, 1e-3)) / depth);
    depths.push_back(depth);
  }
  if (need.empty()) return frameBounds(scene.bounds(), z, up, aspect, fit);
  const double half_tan = quantile(need, scene.front_fit_quantile);
  const double angle = 2.0 * std::atan(half_tan * fit.margin) * 180.0 / kPi;
  cam.view_angle_deg = std::clamp(angle, fit.min_front_angle_deg, fit.max_front_angle_deg);
  cam.focal_point = f * quantile(depths, 0.5);
  return cam;
}

Camera sideCamera(const Scene& scene, double aspect, const CameraFit& fit) {
  const Eigen::Vector3d up = scene.up.cast<double>(), z(0, 0, 1);
  const Eigen::Vector3d u = perpendicular(up, z, Eigen::Vector3d(0, -1, 0));
  const Eigen::Vector3d right = z.cross(u).normalized();
  return frameBounds(scene.bounds(), -right, up, aspect, fit);
}

Camera topCamera(const Scene& scene, double aspect, const CameraFit& fit) {
  const Eigen::Vector3d up = scene.up.cast<double>().normalized();
  return frameBounds(scene.bounds(), -up, Eigen::Vector3d(0, 0, 1), aspect, fit);
}

Camera targetCamera(const Scene& scene, int target, double aspect, const CameraFit& fit) {
  if (target < 0 || target >= static_cast<int>(scene.target_bounds.size()) || !scene.target_bounds[target].valid())
    throw InputError("--camera", "no target " + std::to_string(target) + " (the capture has " +
                                     std::to_string(scene.target_bounds.size()) + " targets)");
  const Bounds& b = scene.target_bounds[target];
  Eigen::Vector3d dir = b.center().cast<double>();
  if (dir.z() <= 1e-3) dir = Eigen::Vector3d(0, 0, 1);
  return frameBounds(b, dir.normalized(), scene.up.cast<double>(), aspect, fit);
}

Camera presetCamera(const CameraSpec& spec, const Scene& scene, double aspect, const CameraFit& fit) {
  switch (spec.preset) {
    case CameraPreset::Front:
      return frontCamera(scene, aspect, fit);
    case CameraPreset::Side:
      return sideCamera(scene, aspect, fit);
    case CameraPreset::Top:
      return topCamera(scene, aspect, fit);
    case CameraPreset::Target:
      return targetCamera(scene, spec.target >= 0 ? spec.target : std::max(0, scene.preferred_target), aspect, fit);
    case CameraPreset::File:
      return loadCamera(spec.file);
  }
  return frontCamera(scene, aspect, fit);
}

CameraSpec parseCameraSpec(const std::string& text) {
  CameraSpec spec;
  if (text == "front") return spec;
  if (text == "side") return spec.preset = CameraPreset::Side, spec;
  if (text == "top") return spec.preset = CameraPreset::Top, spec;
  if (text == "target") {
    spec.preset = CameraPreset::Target;
    spec.target = -1;
    return spec;
  }
  if (text.rfind("target", 0) == 0 && text.size() > 6 && (text[6] == ' ' || text[6] == ':' || text[6] == '=')) {
    const std::string number = text.substr(7);
    std::size_t used = 0;
    int n = -1;
    try {
      n = std::stoi(number, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != number.size() || n < 0)
      throw InputError("--camera", "'" + text + "': expected 'target N' with N a target index >= 0");
    spec.preset = CameraPreset::Target;
    spec.target = n;
    return spec;
  }
  if (!std::filesystem::is_regular_file(text))
    throw InputError("--camera",
                     "'" + text + "' is not front, side, top, target, 'target N' or an existing camera JSON file");
  spec.preset = CameraPreset::File;
  spec.file = text;
  return spec;
}

std::string cameraToJson(const Camera& c) {
  const auto arr = [](const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); };
  nlohmann::json j = {{"position", arr(c.position)}, {"focal_point", arr(c.focal_point)},
                      {"view_up", arr(c.view_up)},   {"view_angle", c.view_angle_deg},
                      {"parallel", c.parallel},      {"parallel_scale", c.parallel_scale}};
  return j.dump(2) + "\n";
}

Camera cameraFromJson(const std::string& text, const std::string& origin) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const std::exception& e) {
    throw InputError(origin, std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object()) throw InputError(origin, "a camera file must hold a JSON object");
  Camera c;
  const auto vec = [&](const char* key, Eigen::Vector3d* out, bool required) {
    if (!j.contains(key)) {
      if (required) throw InputError(origin, std::string("missing \"") + key + "\"");
      return;
    }
    const auto& a = j[key];
    if (!a.is_array() || a.size() != 3 || !a[0].is_number() || !a[1].is_number() || !a[2].is_number())
      throw InputError(origin, std::string("\"") + key + "\" must be an array of 3 numbers");
    *out = Eigen::Vector3d(a[0].get<double>(), a[1].get<double>(), a[2].get<double>());
    if (!out->allFinite()) throw InputError(origin, std::string("\"") + key + "\" is not finite");
  };
  vec("position", &c.position, true);
  vec("focal_point", &c.focal_point, true);
  vec("view_up", &c.view_up, false);
  for (const auto& [key, value] : j.items()) {
    if (key == "position" || key == "focal_point" || key == "view_up") continue;
    if (key == "view_angle" && value.is_number())
      c.view_angle_deg = value.get<double>();
    else if (key == "parallel" && value.is_boolean())
      c.parallel = value.get<bool>();
    else if (key == "parallel_scale" && value.is_number())
      c.parallel_scale = value.get<double>();
    else
      throw InputError(origin, "unknown or mistyped key \"" + key + "\"");
  }
  if ((c.focal_point - c.position).norm() < kDegenerate) throw InputError(origin, "position and focal_point coincide");
  if (c.view_up.norm() < kDegenerate ||
      c.view_up.normalized().cross((c.focal_point - c.position).normalized()).norm() < 1e-6)
    throw InputError(origin, "view_up is zero or parallel to the viewing direction");
  if (!(c.view_angle_deg > 0 && c.view_angle_deg < 180))
    throw InputError(origin, "view_angle must be in (0, 180) degrees");
  if (!(c.parallel_scale > 0)) throw InputError(origin, "parallel_scale must be > 0");
  return c;
}

Camera loadCamera(const std::string& file) { return cameraFromJson(readFileText(file), file); }
void saveCamera(const Camera& camera, const std::string& file) { writeFileAtomic(file, cameraToJson(camera)); }

}  // namespace cutpoint::scene
