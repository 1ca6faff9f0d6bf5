#include "cutpoint/synth/fruit.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace cutpoint::synth {
using Eigen::Vector3d;
using Eigen::Vector3f;

namespace {
const Vector3d kUp(0, 0, 1);
}  // namespace

Vector3d Fruit::top() const {
  const double along = axis.dot(kUp);
  const Vector3d sigma_up =
      radius * radius * (kUp - along * axis) + flatness * flatness * radius * radius * along * axis;
  return center + sigma_up / std::sqrt(kUp.dot(sigma_up));
}

bool clearOfStem(const StemRecord& stem, const Fruit& f) {
  return stem.distance(f.center) >= f.radius + stem.radius + kFruitStemGap;
}

Fruit hangingFrom(const Vector3d& calyx, double radius, double flatness, const Vector3d& toward_stem, double lean_rad) {
  Fruit f{Vector3d::Zero(), radius, flatness};
  f.axis = (std::cos(lean_rad) * kUp + std::sin(lean_rad) * toward_stem).normalized();
  f.center = calyx - flatness * radius * f.axis;
  return f;
}

Fruit fitFruit(const StemRecord& stem, const Vector3d& calyx, const Vector3d& toward_stem, double flatness,
               double wanted, double lo, double min_lean, double max_lean) {
  for (double r = wanted; r >= lo; r -= 0.0005)
    for (double lean = min_lean; lean <= max_lean + 1e-9; lean += degToRad(2.5)) {
      const Fruit f = hangingFrom(calyx, r, flatness, toward_stem, lean);
      if (clearOfStem(stem, f)) return f;
    }
  return Fruit{Vector3d::Zero(), 0, flatness};
}

void addFruitBody(Scene& scene, const Fruit& f, int object, Rng& rng) {
  // Axes: two equatorial (random spin about the calyx axis), then the axis.
  const Vector3d any = std::abs(f.axis.x()) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY();
  Vector3d e1 = (any - f.axis * any.dot(f.axis)).normalized();
  e1 = Eigen::AngleAxisd(rng.uniform(0, 6.283), f.axis) * e1;
  Eigen::Matrix3f axes;
  axes.col(0) = e1.cast<float>();
  axes.col(1) = f.axis.cross(e1).cast<float>();
  axes.col(2) = f.axis.cast<float>();
  const float r = float(f.radius), lobed = float(rng.uniform(0.96, 1.04));
  scene.add(makeEllipsoid(f.center.cast<float>(), axes, Vector3f(r * lobed, r / lobed, float(f.flatness) * r), object));
}

void addCalyx(Scene& scene, const Fruit& f, int object, Rng& rng) {
  const Vector3d top = f.calyx(), up = f.axis;
  const Vector3d any = std::abs(up.x()) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY();
  const Vector3d t1 = (any - up * any.dot(up)).normalized(), t2 = up.cross(t1);
  const int sepals = rng.chance(0.5) ? 5 : 6;
  const double phase = rng.uniform(0, 6.283);
  const double length = std::clamp(f.radius * rng.uniform(0.55, 0.95), 0.006, 0.02);
  for (int k = 0; k < sepals; ++k) {
    const double az = phase + 6.283185 * k / sepals + rng.uniform(-0.25, 0.25);
    const Vector3d tangent = std::cos(az) * t1 + std::sin(az) * t2;
    const double a1 = degToRad(rng.uniform(-25, 35)), a2 = a1 + degToRad(rng.uniform(-40, 25));
    const double half_width = rng.uniform(0.0012, 0.0022), half_thick = rng.uniform(0.00035, 0.0005);
    Vector3d p = top + 0.0005 * up;
    for (int seg = 0; seg < 2; ++seg) {
      const double a = seg == 0 ? a1 : a2;
      const Vector3d dir = std::cos(a) * tangent + std::sin(a) * up;
      const Vector3d side = up.cross(tangent).normalized(), normal = dir.cross(side).normalized();
      Eigen::Matrix3f axes;
      axes.col(0) = dir.cast<float>();
      axes.col(1) = side.cast<float>();
      axes.col(2) = normal.cast<float>();
      const double seg_len = length * 0.5;
      const Vector3d center = p + dir * (seg_len * 0.5);
      const double w = seg == 0 ? half_width : half_width * 0.7;
      scene.add(makeEllipsoid(center.cast<float>(), axes, Vector3f(float(seg_len * 0.6), float(w), float(half_thick)),
                              object));
      p += dir * seg_len;
    }
  }
  Eigen::Matrix3f disc;
  disc.col(0) = t1.cast<float>();
  disc.col(1) = t2.cast<float>();
  disc.col(2) = up.cast<float>();
  scene.add(makeEllipsoid(top.cast<float>(), disc, Vector3f(0.0025f, 0.0025f, 0.0012f), object));
}

}  // namespace cutpoint::synth
