// Analytic primitives the scene is made of and their ray intersections:
// spheres, capsules (tube segments with round ends, chained into curved
// tubes), ellipsoids (fruits, sepals), triangles (leaf blades) and planes
// (floor, far walls; optionally with a noise cut-out for distant foliage).
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <limits>

namespace cutpoint::synth {

struct Ray {
  Eigen::Vector3f origin, dir;  // dir is unit length
};

struct Aabb {
  Eigen::Vector3f lo{Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity())};
  Eigen::Vector3f hi{Eigen::Vector3f::Constant(-std::numeric_limits<float>::infinity())};
  void grow(const Eigen::Vector3f& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  void grow(const Aabb& b) {
    lo = lo.cwiseMin(b.lo);
    hi = hi.cwiseMax(b.hi);
  }
  bool valid() const { return (lo.array() <= hi.array()).all(); }
  bool finite() const { return lo.allFinite() && hi.allFinite(); }
  // Slab test: does the ray enter the box before tmax?
  bool hitBy(const Ray& ray, float tmax) const;
  float distanceTo(const Eigen::Vector3f& p) const;
};

enum class Shape : std::uint8_t { Sphere, Capsule, Ellipsoid, Triangle, Plane };

struct Primitive {
  Shape shape = Shape::Sphere;
  int object = -1;             // index into Scene::objects
  Eigen::Vector3f a{0, 0, 0};  // sphere/ellipsoid centre, capsule end, triangle vertex, plane point
  Eigen::Vector3f b{0, 0, 0};  // capsule end, triangle vertex, plane normal
  Eigen::Vector3f c{0, 0, 0};  // triangle vertex
  float radius = 0;            // sphere, capsule
  Eigen::Matrix3f to_unit = Eigen::Matrix3f::Identity();  // ellipsoid: world offset -> unit sphere
  // Plane cut-out: the plane is absent where fractalNoise(p * cutout_scale) <
  // cutout_threshold (gaps in a distant hedge of plants).
  float cutout_scale = 0, cutout_threshold = 0;
  std::uint32_t cutout_seed = 0;
};

struct Hit {
  float t = std::numeric_limits<float>::infinity();
  Eigen::Vector3f normal{0, 0, 1};  // unit, facing the ray origin
  int primitive = -1;
};

Primitive makeSphere(const Eigen::Vector3f& center, float radius, int object);
Primitive makeCapsule(const Eigen::Vector3f& a, const Eigen::Vector3f& b, float radius, int object);
// Semi-axes `radii` along the columns of `axes` (orthonormal).
Primitive makeEllipsoid(const Eigen::Vector3f& center, const Eigen::Matrix3f& axes, const Eigen::Vector3f& radii,
                        int object);
Primitive makeTriangle(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c, int object);
Primitive makePlane(const Eigen::Vector3f& point, const Eigen::Vector3f& normal, int object);

// Nearest intersection with t in (tmin, hit.t): updates hit.t and hit.normal
// and returns true when closer than what `hit` held (the caller sets
// hit.primitive).
bool intersect(const Primitive& prim, const Ray& ray, float tmin, Hit& hit);
// Planes are unbounded: their box is not finite.
Aabb bounds(const Primitive& prim);

}  // namespace cutpoint::synth
