#include "cutpoint/synth/primitives.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "cutpoint/synth/noise.h"

namespace cutpoint::synth {
using Eigen::Vector3f;

bool Aabb::hitBy(const Ray& ray, float tmax) const {
  float t0 = 0.f, t1 = tmax;
  for (int i = 0; i < 3; ++i) {
    const float inv = 1.f / ray.dir[i];
    float tn = (lo[i] - ray.origin[i]) * inv, tf = (hi[i] - ray.origin[i]) * inv;
    if (tn > tf) std::swap(tn, tf);
    t0 = std::max(t0, tn);
    t1 = std::min(t1, tf);
    if (t0 > t1) return false;
  }
  return true;
}

float Aabb::distanceTo(const Vector3f& p) const {
  const Vector3f d = (lo - p).cwiseMax(p - hi).cwiseMax(Vector3f::Zero());
  return d.norm();
}

Primitive makeSphere(const Vector3f& center, float radius, int object) {
  Primitive p;
  p.shape = Shape::Sphere;
  p.a = center;
  p.radius = radius;
  p.object = object;
  return p;
}

Primitive makeCapsule(const Vector3f& a, const Vector3f& b, float radius, int object) {
  Primitive p;
  p.shape = Shape::Capsule;
  p.a = a;
  p.b = b;
  p.radius = radius;
  p.object = object;
  return p;
}

Primitive makeEllipsoid(const Vector3f& center, const Eigen::Matrix3f& axes, const Vector3f& radii, int object) {
  Primitive p;
  p.shape = Shape::Ellipsoid;
  p.a = center;
  p.b = radii;  // kept for bounds
  p.c = Vector3f::Zero();
  // to_unit = diag(1/r) * axes^T; the rows of axes^T scaled.
  p.to_unit = radii.cwiseInverse().asDiagonal() * axes.transpose();
  p.object = object;
  return p;
}

Primitive makeTriangle(const Vector3f& a, const Vector3f& b, const Vector3f& c, int object) {
  Primitive p;
  p.shape = Shape::Triangle;
  p.a = a;
  p.b = b;
  p.c = c;
  p.object = object;
  return p;
}

Primitive makePlane(const Vector3f& point, const Vector3f& normal, int object) {
  Primitive p;
  p.shape = Shape::Plane;
  p.a = point;
  p.b = normal.normalized();
  p.object = object;
  return p;
}

namespace {

bool accept(float t, float tmin, const Hit& hit) { return t > tmin && t < hit.t; }

void store(Hit& hit, float t, Vector3f n, const Ray& ray) {
  if (n.dot(ray.dir) > 0.f) n = -n;
  hit.t = t;
  hit.normal = n;
}

// Inigo Quilez's ray-capsule intersection, nearest root only.
bool capsule(const Primitive& p, const Ray& ray, float tmin, Hit& hit) {
  const Vector3f ba = p.b - p.a, oa = ray.origin - p.a;
  const float baba = ba.dot(ba), bard = ba.dot(ray.dir), baoa = ba.dot(oa), rdoa = ray.dir.dot(oa), oaoa = oa.dot(oa),
              r2 = p.radius * p.radius;
  const float qa = baba - bard * bard, qb = baba * rdoa - baoa * bard, qc = baba * oaoa - baoa * baoa - r2 * baba;
  float h = qb * qb - qa * qc;
  if (h < 0.f) return false;
  if (qa > 1e-12f) {
    const float t = (-qb - std::sqrt(h)) / qa;
    const float y = baoa + t * bard;
    if (y > 0.f && y < baba) {
      if (!accept(t, tmin, hit)) return false;
      const Vector3f pos = ray.origin + t * ray.dir;
      store(hit, t, (pos - (p.a + ba * (y / baba))) / p.radius, ray);
      return true;
    }
  }
  // Round ends: the sphere on the side the body test left through.
  const float y0 = baoa + ((qa > 1e-12f) ? (-qb - std::sqrt(std::max(h, 0.f))) / qa : 0.f) * bard;
  const Vector3f center = (y0 <= 0.f) ? p.a : p.b;
  const Vector3f oc = ray.origin - center;
  const float b = ray.dir.dot(oc), c = oc.dot(oc) - r2;
  h = b * b - c;
  if (h < 0.f) return false;
  const float t = -b - std::sqrt(h);
  if (!accept(t, tmin, hit)) return false;
  store(hit, t, (ray.origin + t * ray.dir - center) / p.radius, ray);
  return true;
}

}  // namespace

bool intersect(const Primitive& p, const Ray& ray, float tmin, Hit& hit) {
  switch (p.shape) {
    case Shape::Sphere: {
      const Vector3f oc = ray.origin - p.a;
      const float b = ray.dir.dot(oc), c = oc.dot(oc) - p.radius * p.radius, h = b * b - c;
      if (h < 0.f) return false;
      const float t = -b - std::sqrt(h);
      if (!accept(t, tmin, hit)) return false;
      store(hit, t, (ray.origin + t * ray.dir - p.a) / p.radius, ray);
      return true;
    }
    case Shape::Capsule:
      return capsule(p, ray, tmin, hit);
    case Shape::Ellipsoid: {
      const Vector3f o = p.to_unit * (ray.origin - p.a), d = p.to_unit * ray.dir;
      const float qa = d.dot(d), qb = o.dot(d), qc = o.dot(o) - 1.f, h = qb * qb - qa * qc;
      if (h < 0.f) return false;
      const float t = (-qb - std::sqrt(h)) / qa;
      if (!accept(t, tmin, hit)) return false;
      const Vector3f local = o + t * d;
      store(hit, t, (p.to_unit.transpose() * local).normalized(), ray);
      return true;
    }
    case Shape::Triangle: {
      // Moller-Trumbore, two-sided.
      const Vector3f e1 = p.b - p.a, e2 = p.c - p.a, pv = ray.dir.cross(e2);
      const float det = e1.dot(pv);
      if (std::abs(det) < 1e-14f) return false;
      const float inv = 1.f / det;
      const Vector3f tv = ray.origin - p.a;
      const float u = tv.dot(pv) * inv;
      if (u < 0.f || u > 1.f) return false;
      const Vector3f qv = tv.cross(e1);
      const float v = ray.dir.dot(qv) * inv;
      if (v < 0.f || u + v > 1.f) return false;
      const float t = e2.dot(qv) * inv;
      if (!accept(t, tmin, hit)) return false;
      store(hit, t, e1.cross(e2).normalized(), ray);
      return true;
    }
    case Shape::Plane: {
      const float denom = p.b.dot(ray.dir);
      if (std::abs(denom) < 1e-9f) return false;
      const float t = p.b.dot(p.a - ray.origin) / denom;
      if (!accept(t, tmin, hit)) return false;
      if (p.cutout_scale > 0.f) {
        const Vector3f pos = ray.origin + t * ray.dir;
        if (fractalNoise(pos * p.cutout_scale, p.cutout_seed) < p.cutout_threshold) return false;
      }
      store(hit, t, p.b, ray);
      return true;
    }
  }
  return false;
}

Aabb bounds(const Primitive& p) {
  Aabb box;
  switch (p.shape) {
    case Shape::Sphere:
      box.grow(p.a - Vector3f::Constant(p.radius));
      box.grow(p.a + Vector3f::Constant(p.radius));
      break;
    case Shape::Capsule:
      box.grow(p.a.cwiseMin(p.b) - Vector3f::Constant(p.radius));
      box.grow(p.a.cwiseMax(p.b) + Vector3f::Constant(p.radius));
      break;
    case Shape::Ellipsoid: {
      // Half-extent along world axis i: the norm of row i of M^-1 (= axes * diag(r)).
      const Eigen::Matrix3f m = p.to_unit.inverse();
      const Vector3f half(m.row(0).norm(), m.row(1).norm(), m.row(2).norm());
      box.grow(p.a - half);
      box.grow(p.a + half);
      break;
    }
    case Shape::Triangle:
      box.grow(p.a);
      box.grow(p.b);
      box.grow(p.c);
      break;
    case Shape::Plane:
      box.lo = Vector3f::Constant(-std::numeric_limits<float>::infinity());
      box.hi = Vector3f::Constant(std::numeric_limits<float>::infinity());
      break;
  }
  return box;
}

}  // namespace cutpoint::synth
