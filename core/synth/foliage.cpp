// Stems with support twine, and compound leaves: a drooping rachis with
// pairs of curved, folded leaflet blades (triangle meshes).
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "cutpoint/synth/palette.h"
#include "cutpoint/synth/plant.h"

namespace cutpoint::synth {
using Eigen::Vector3d;
using Eigen::Vector3f;

namespace {

constexpr double kStemSegment = 0.03;  // m per capsule (tight screen bins)
constexpr double kTwineRadius = 0.0008;
constexpr int kLeafletRows = 7, kLeafletColumns = 5;
const Vector3d kUp(0, 0, 1);

void addLeaflet(Scene& scene, const Vector3d& base, const Vector3d& along, const Vector3d& across_hint, double length,
                double half_width, int object, Rng& rng) {
  const Vector3d u = along.normalized();
  Vector3d v = (across_hint - u * across_hint.dot(u)).normalized();
  v = Eigen::AngleAxisd(degToRad(rng.uniform(-40, 40)), u) * v;  // roll about the midrib
  const Vector3d n = u.cross(v);
  const double fold = rng.uniform(0.05, 0.35);  // V-shape across the midrib
  const double sag = rng.uniform(0.05, 0.3);    // droop towards the tip
  auto point = [&](double s, double t) {
    const double w = half_width * std::pow(std::sin(3.14159265 * std::min(s, 0.999)), 0.75) * (1 - 0.25 * s);
    return Vector3d(base + u * (s * length) + v * (t * w) + n * (fold * std::abs(t) * w) -
                    kUp * (sag * s * s * length));
  };
  std::vector<Vector3f> grid;
  for (int i = 0; i < kLeafletRows; ++i)
    for (int j = 0; j < kLeafletColumns; ++j)
      grid.push_back(point(double(i) / (kLeafletRows - 1), -1.0 + 2.0 * j / (kLeafletColumns - 1)).cast<float>());
  auto at = [&](int i, int j) { return grid[i * kLeafletColumns + j]; };
  for (int i = 0; i + 1 < kLeafletRows; ++i) {
    for (int j = 0; j + 1 < kLeafletColumns; ++j) {
      const Vector3f a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
      if ((b - a).cross(c - a).squaredNorm() > 1e-14f) scene.add(makeTriangle(a, b, c, object));
      if ((c - a).cross(d - a).squaredNorm() > 1e-14f) scene.add(makeTriangle(a, c, d, object));
    }
  }
}

}  // namespace

int addStem(Scene& scene, const StemSpec& spec, Rng& rng) {
  StemRecord rec;
  rec.direction = spec.direction.normalized();
  rec.through = spec.through;
  rec.bottom = spec.through - spec.below * rec.direction;
  rec.top = spec.through + spec.above * rec.direction;
  rec.radius = spec.radius;
  rec.plant = spec.plant;
  const int index = int(scene.stems.size());
  scene.stems.push_back(rec);

  const int group = scene.newGroup();
  const int obj = scene.addObject(kLabelStem, scene.addMaterial(stemMaterial(rng)), Role::Stem, group);
  const double total = spec.below + spec.above;
  const int segments = std::max(1, int(std::ceil(total / kStemSegment)));
  for (int i = 0; i < segments; ++i) {
    const Vector3d a = rec.bottom + rec.direction * (total * i / segments);
    const Vector3d b = rec.bottom + rec.direction * (total * (i + 1) / segments);
    scene.add(makeCapsule(a.cast<float>(), b.cast<float>(), float(spec.radius), obj));
  }
  if (spec.twine) {
    // Twine wound loosely around the stem, touching it: a thin helix.
    const int twine = scene.addObject(kLabelBackground, scene.addMaterial(twineMaterial(rng)), Role::Support, group);
    const Vector3d side = (std::abs(rec.direction.x()) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY());
    const Vector3d e1 = (side - rec.direction * side.dot(rec.direction)).normalized(), e2 = rec.direction.cross(e1);
    const double pitch = rng.uniform(0.12, 0.3), phase = rng.uniform(0, 6.283);
    const double helix_radius = spec.radius + kTwineRadius;
    std::vector<Vector3d> pts;
    for (double s = 0; s <= total; s += 0.01) {
      const double a = phase + 6.283185 * s / pitch;
      pts.push_back(rec.bottom + rec.direction * s + helix_radius * (std::cos(a) * e1 + std::sin(a) * e2));
    }
    addTube(scene, pts, std::vector<double>(pts.size(), kTwineRadius), twine);
  }
  return index;
}

void addLeaf(Scene& scene, const LeafSpec& spec, Rng& rng) {
  const StemRecord stem = scene.stems[spec.stem];
  const int group = scene.newGroup();
  const int mat = scene.addMaterial(leafMaterial(rng));
  const int obj = scene.addObject(kLabelLeaf, mat, Role::Leaf, group);
  Vector3d h = spec.outward - kUp * spec.outward.dot(kUp);
  h.normalize();
  // Rachis: rises from the stem and droops under its own weight.
  const double e0 = degToRad(rng.uniform(15, 50)), e1 = -degToRad(rng.uniform(20, 65));
  const double bend = degToRad(rng.uniform(-25, 25));
  const int steps = std::max(6, int(spec.length / 0.01));
  std::vector<Vector3d> rachis{stem.at(spec.attach)};
  std::vector<Vector3d> tangent{h};
  for (int k = 0; k < steps; ++k) {
    const double s = (k + 0.5) / steps;
    const double e = e0 + (e1 - e0) * s;
    const Vector3d hs = Eigen::AngleAxisd(bend * s, kUp) * h;
    const Vector3d d = std::cos(e) * hs + std::sin(e) * kUp;
    rachis.push_back(rachis.back() + d * (spec.length / steps));
    tangent.push_back(d);
  }
  std::vector<double> radii;
  const double r0 = rng.uniform(0.002, 0.0032);
  for (std::size_t i = 0; i < rachis.size(); ++i)
    radii.push_back(r0 * (1.0 - 0.6 * double(i) / static_cast<double>(rachis.size() - 1)));
  addTube(scene, rachis, radii, obj);

  // Leaflet pairs along the outer part, and one at the tip.
  for (int k = 0; k < spec.leaflet_pairs; ++k) {
    const double s = 0.3 + 0.6 * (k + 0.5) / spec.leaflet_pairs;
    const std::size_t i = std::min(rachis.size() - 1, std::size_t(s * static_cast<double>(rachis.size() - 1)));
    const Vector3d t = tangent[i];
    Vector3d side = t.cross(kUp);
    if (side.norm() < 1e-6) side = Vector3d::UnitX();
    side.normalize();
    for (double sign : {-1.0, 1.0}) {
      const double forward = degToRad(rng.uniform(20, 60)), droop = degToRad(rng.uniform(0, 35));
      Vector3d along = std::cos(forward) * sign * side + std::sin(forward) * t;
      along = (along - kUp * std::sin(droop)).normalized();
      const double len = spec.leaflet_length * rng.uniform(0.7, 1.15);
      addLeaflet(scene, rachis[i], along, t, len, len * rng.uniform(0.2, 0.3), obj, rng);
    }
  }
  const double len = spec.leaflet_length * rng.uniform(1.0, 1.3);
  addLeaflet(scene, rachis.back(), tangent.back(), tangent.back().cross(kUp) + 1e-3 * Vector3d::UnitX(), len,
             len * rng.uniform(0.2, 0.3), obj, rng);
}

}  // namespace cutpoint::synth
