// Trusses: a peduncle grown from the stem by integrating a direction profile
// over its arc length (so its length is exact), the top fruit hanging from
// its end, further fruits touching the cluster, calyces and pedicels.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "cutpoint/io/ground_truth.h"
#include "cutpoint/synth/fruit.h"
#include "cutpoint/synth/palette.h"
#include "cutpoint/synth/plant.h"

namespace cutpoint::synth {
using Eigen::Vector3d;
using Eigen::Vector3f;

namespace {

constexpr double kTurtleStep = 0.00025;        // m; the gt centerline keeps every 2nd point (0.5 mm)
constexpr double kMaxVerticalChordDeg = 40;    // "near-vertical": fruit top -> stem end within this of up
constexpr double kMinHorizontalChordDeg = 55;  // "landscape": at least this far from up
constexpr double kAdjacentGap = 0.002;         // peduncle surface within this of the stem surface (under one
constexpr double kAdjacentShare = 0.2;         // 3 mm voxel) along at least this share of its length
// Scoring (docs/format.md "Scoring") counts a cut within stem radius + 3 mm of the stem axis as a stem cut,
// so the cutting point (mid-length) keeps that much plus a margin: a harvester
// could not cut closer without hurting the plant either.
constexpr double kCutClearance = 0.003 + 0.0015;
constexpr int kShapeAttempts = 60;
constexpr double kRestingLeanDeg = 15;  // calyx axis off up, when nothing pulls
constexpr double kMaxLeanDeg = 40;      // short peduncles pull the fruit's calyx towards the stem
const Vector3d kUp(0, 0, 1);

struct Knot {
  double s, elevation_deg;  // s in [0, 1] from the stem; elevation below the outward horizontal
};

double elevationAt(const std::vector<Knot>& knots, double s) {
  if (s <= knots.front().s) return knots.front().elevation_deg;
  for (std::size_t i = 0; i + 1 < knots.size(); ++i) {
    if (s <= knots[i + 1].s) {
      double t = (s - knots[i].s) / std::max(1e-9, knots[i + 1].s - knots[i].s);
      t = t * t * (3 - 2 * t);
      return knots[i].elevation_deg + t * (knots[i + 1].elevation_deg - knots[i].elevation_deg);
    }
  }
  return knots.back().elevation_deg;
}

std::vector<Knot> profileFor(PeduncleKind kind, Rng& rng) {
  switch (kind) {
    case PeduncleKind::Vertical:
      return {{0, rng.uniform(20, 55)}, {rng.uniform(0.25, 0.45), rng.uniform(55, 80)}, {1, rng.uniform(78, 95)}};
    case PeduncleKind::Horizontal:
      return {{0, rng.uniform(-30, 5)}, {rng.uniform(0.45, 0.7), rng.uniform(-5, 20)}, {1, rng.uniform(35, 75)}};
    case PeduncleKind::Adjacent: {
      // Leaves the stem at an acute angle and runs down beside it before
      // bending out to the fruit: the case that broke the layer method.
      const double along = rng.uniform(0.15, 0.4), e0 = rng.uniform(76, 88);
      return {{0, e0},
              {along, e0 + rng.uniform(-3, 2)},
              {std::min(along + rng.uniform(0.15, 0.25), 0.9), rng.uniform(15, 45)},
              {1, rng.uniform(55, 90)}};
    }
  }
  return {};
}

// Points from the stem surface outwards, kTurtleStep apart.
std::vector<Vector3d> growPeduncle(const Vector3d& start, const Vector3d& axis, const Vector3d& outward, double length,
                                   const std::vector<Knot>& knots, double twist_rad) {
  const int steps = std::max(8, int(std::ceil(length / kTurtleStep)));
  const double ds = length / steps;
  std::vector<Vector3d> pts{start};
  Vector3d p = start;
  for (int k = 0; k < steps; ++k) {
    const double s = (k + 0.5) / steps;
    const double e = degToRad(elevationAt(knots, s));
    const Vector3d h = Eigen::AngleAxisd(twist_rad * s, axis) * outward;
    p += ds * (std::cos(e) * h - std::sin(e) * axis);
    pts.push_back(p);
  }
  return pts;
}

double angleFromUpDeg(const Vector3d& v) {
  return std::acos(std::clamp(v.normalized().dot(kUp), -1.0, 1.0)) / degToRad(1);
}

Vector3d horizontalPart(const Vector3d& v, const Vector3d& axis) { return (v - axis * v.dot(axis)).normalized(); }

}  // namespace

void addTube(Scene& scene, const std::vector<Vector3d>& axis, const std::vector<double>& radii, int object) {
  for (std::size_t i = 0; i + 1 < axis.size(); ++i)
    scene.add(
        makeCapsule(axis[i].cast<float>(), axis[i + 1].cast<float>(), float(0.5 * (radii[i] + radii[i + 1])), object));
}

int addTruss(Scene& scene, const TrussSpec& spec, Rng& rng) {
  const StemRecord stem = scene.stems[spec.stem];
  const Vector3d axis = stem.direction;
  const Vector3d outward = horizontalPart(spec.outward, axis);
  const Vector3d on_axis = stem.at(spec.attach);
  const Vector3d start = on_axis + stem.radius * outward;  // stem surface: the gt centerline's stem end

  for (int attempt = 0; attempt < kShapeAttempts; ++attempt) {
    const double radius = rng.uniform(0.0015, 0.003);  // 3-6 mm thick
    const std::vector<Knot> knots = profileFor(spec.kind, rng);
    const double twist = degToRad(rng.uniform(-20, 20));
    const std::vector<Vector3d> grown = growPeduncle(start, axis, outward, spec.length, knots, twist);
    const Vector3d top = grown.back();
    const Vector3d chord = start - top;  // fruit top -> stem end
    const double chord_deg = angleFromUpDeg(chord);
    if (spec.kind == PeduncleKind::Vertical && chord_deg > kMaxVerticalChordDeg) continue;
    if (spec.kind == PeduncleKind::Horizontal && chord_deg < kMinHorizontalChordDeg) continue;

    // Keep clear of the stem once away from the junction; the adjacent kind
    // may touch it (and must, along part of its length).
    bool clear = true;
    int close = 0;
    for (std::size_t i = 0; i < grown.size(); ++i) {
      const double s = static_cast<double>(i) * spec.length / static_cast<double>(grown.size() - 1);
      const double gap = stem.distance(grown[i]) - stem.radius - radius;
      if (gap <= kAdjacentGap) ++close;
      const double min_gap = spec.kind == PeduncleKind::Adjacent ? -0.6 * radius : 0.0003;
      if (s > 0.005 && gap < min_gap) clear = false;
    }
    if (!clear) continue;
    if (spec.kind == PeduncleKind::Adjacent && close < kAdjacentShare * static_cast<double>(grown.size())) continue;
    if (stem.distance(grown[grown.size() / 2]) < stem.radius + kCutClearance) continue;

    const double flatness = rng.uniform(0.82, 0.97);
    const Vector3d off_axis = (top - stem.through) - axis * (top - stem.through).dot(axis);
    const Vector3d toward_stem = -horizontalPart(off_axis, kUp);
    const double wanted = rng.uniform(spec.min_fruit_radius + 0.001, spec.max_fruit_radius);
    const Fruit first = fitFruit(stem, top, toward_stem, flatness, wanted, spec.min_fruit_radius,
                                 degToRad(rng.uniform(0, kRestingLeanDeg)), degToRad(kMaxLeanDeg));
    if (first.radius <= 0) continue;
    // The peduncle must not run through its own fruit away from the calyx.
    bool through_fruit = false;
    for (std::size_t i = 0; i < grown.size(); ++i) {
      const double from_top =
          static_cast<double>(grown.size() - 1 - i) * spec.length / static_cast<double>(grown.size() - 1);
      if (from_top > 0.004 && (grown[i] - first.center).norm() < first.radius + 0.5 * radius) through_fruit = true;
    }
    if (through_fruit) continue;

    // The rest of the cluster: each fruit touches one placed before it,
    // hangs lower than the top fruit's top and keeps off stem and peduncle.
    std::vector<Fruit> fruits{first};
    std::vector<int> parent{-1};
    for (int n = 1; n < spec.fruits; ++n) {
      for (int tries = 0; tries < 25; ++tries) {
        const int p = rng.integer(std::max(0, int(fruits.size()) - 2), int(fruits.size()) - 1);
        const double r =
            std::clamp(fruits[p].radius * rng.uniform(0.85, 1.1), spec.min_fruit_radius, spec.max_fruit_radius + 0.002);
        const double az = degToRad(rng.uniform(-80, 80)), el = degToRad(rng.uniform(-70, 0));
        const Vector3d h = Eigen::AngleAxisd(az, kUp) * horizontalPart(outward, kUp);
        const Vector3d dir = std::cos(el) * h + std::sin(el) * kUp;
        Fruit f{fruits[p].center + dir * (fruits[p].radius + r - rng.uniform(0, 0.0015)), r, rng.uniform(0.82, 0.97)};
        const double lean = degToRad(rng.uniform(0, kMaxLeanDeg)), spin = rng.uniform(0, 6.283);
        f.axis = (std::cos(lean) * kUp + std::sin(lean) * Vector3d(std::cos(spin), std::sin(spin), 0)).normalized();
        bool ok = clearOfStem(stem, f) && f.top().z() <= first.top().z() - 0.001;
        for (std::size_t j = 0; ok && j < fruits.size(); ++j)
          if ((fruits[j].center - f.center).norm() < fruits[j].radius + f.radius - 0.002) ok = false;
        for (std::size_t i = 0; ok && i < grown.size(); i += 4)
          if ((grown[i] - f.center).norm() < f.radius + radius) ok = false;
        if (!ok) continue;
        fruits.push_back(f);
        parent.push_back(p);
        break;
      }
    }

    // Commit the geometry.
    const int group = scene.newGroup();
    const int index = int(scene.trusses.size());
    TrussRecord rec;
    rec.ripe = spec.ripe;
    rec.primary = spec.primary;
    rec.kind = spec.kind;
    rec.length = spec.length;
    rec.bin = binForLength(spec.length);
    rec.radius = radius;
    rec.stem = spec.stem;
    rec.group = group;
    rec.fruit_center = first.center;
    rec.fruit_radius = first.radius;
    rec.fruit_top = first.top();
    rec.fruit_count = int(fruits.size());
    for (std::size_t i = grown.size(); i-- > 0;)
      if ((grown.size() - 1 - i) % 2 == 0 || i == 0) rec.centerline.push_back(grown[i]);

    const Material stem_look = stemMaterial(rng);
    const int ped_mat = scene.addMaterial(peduncleMaterial(rng, stem_look));
    rec.peduncle_object = scene.addObject(kLabelPeduncle, ped_mat, Role::Peduncle, group, index);
    // Tube: 2 mm into the fruit, the centerline, then into the stem's core.
    std::vector<Vector3d> tube{top - 0.002 * first.axis};
    for (const Vector3d& p : rec.centerline) tube.push_back(p);
    tube.push_back(on_axis + 0.3 * stem.radius * outward);
    std::vector<Vector3d> coarse;  // ~1 mm capsules
    for (std::size_t i = 0; i < tube.size(); i += 2) coarse.push_back(tube[i]);
    if (coarse.back() != tube.back()) coarse.push_back(tube.back());
    std::vector<double> radii;
    const double wobble = rng.uniform(0, 6.283);
    for (std::size_t i = 0; i < coarse.size(); ++i) {
      const double t = double(i) / static_cast<double>(coarse.size() - 1);  // 0 at the fruit, 1 at the stem
      radii.push_back(radius * (0.9 + 0.2 * t) * (1.0 + 0.05 * std::sin(wobble + 9.0 * t)));
    }
    rec.max_radius = *std::max_element(radii.begin(), radii.end());
    rec.tube_axis = coarse;
    addTube(scene, coarse, radii, rec.peduncle_object);

    const int calyx_mat = scene.addMaterial(calyxMaterial(rng));
    for (std::size_t n = 0; n < fruits.size(); ++n) {
      const bool turning = spec.ripe && n > 0 && rng.chance(0.15);
      const bool ripe = spec.ripe && !turning;
      const int mat = scene.addMaterial(ripe ? ripeFruitMaterial(rng) : unripeFruitMaterial(rng, turning));
      const int fruit_obj = scene.addObject(ripe ? kLabelRipeFruit : kLabelUnripeFruit, mat, Role::Fruit, group, index);
      addFruitBody(scene, fruits[n], fruit_obj, rng);
      addCalyx(scene, fruits[n], scene.addObject(kLabelCalyx, calyx_mat, Role::Calyx, group, index), rng);
      if (parent[n] >= 0) {
        // Pedicel: an arched stalk from this fruit's top to its parent's.
        const Vector3d a = fruits[n].calyx(), b = fruits[parent[n]].calyx();
        const Vector3d mid = 0.5 * (a + b) + rng.uniform(0.002, 0.006) * kUp;
        std::vector<Vector3d> stalk;
        for (int k = 0; k <= 8; ++k) {
          const double t = k / 8.0;
          stalk.push_back((1 - t) * (1 - t) * a + 2 * t * (1 - t) * mid + t * t * b);
        }
        const double pr = rng.uniform(0.001, 0.0016);
        const int obj = scene.addObject(kLabelBackground, ped_mat, Role::Pedicel, group, index);
        addTube(scene, stalk, std::vector<double>(stalk.size(), pr), obj);
      }
    }
    scene.trusses.push_back(rec);
    return index;
  }
  return -1;
}

}  // namespace cutpoint::synth
