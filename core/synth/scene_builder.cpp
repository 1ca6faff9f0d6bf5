#include "cutpoint/synth/scene_builder.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>

#include "cutpoint/synth/camera.h"
#include "cutpoint/synth/greenhouse.h"
#include "cutpoint/synth/plant.h"
#include "cutpoint/synth/render.h"

namespace cutpoint::synth {
using Eigen::Vector3d;
using Eigen::Vector3f;

namespace {

constexpr double kAnyMin = 0.011, kAnyMax = 0.042;  // Table 1's whole range
constexpr double kUnripeMin = 0.012, kUnripeMax = 0.055;
constexpr int kPrimaryAttempts = 24;
constexpr double kFruitVisibleFraction = 0.5;
// Most trusses around the target are still green (as in the real frames);
// a ripe one with a visible peduncle becomes a target too.
constexpr double kNeighbourRipe = 0.15, kBackRowRipe = 0.08;

Vector3d horizontal(double azimuth_deg) {
  // azimuth 0 faces the camera (-y), positive turns towards +x.
  const double a = degToRad(azimuth_deg);
  return {std::sin(a), -std::cos(a), 0};
}

Vector3d tilted(Rng& rng, double max_deg) {
  const double tilt = degToRad(rng.uniform(0, max_deg)), az = rng.uniform(0, 6.283185);
  return {std::sin(tilt) * std::cos(az), std::sin(tilt) * std::sin(az), std::cos(tilt)};
}

double ripeLength(const ScenePlan& plan, Rng& rng) {
  double lo = kAnyMin, hi = kAnyMax;
  if (!plan.bin.empty() && plan.bin != "any") binRange(plan.bin, lo, hi);
  return rng.uniform(lo, hi);
}

PeduncleKind randomKind(Rng& rng) { return PeduncleKind(rng.integer(0, 2)); }

// Another truss somewhere on a stem; ripe ones take a length from the
// scene's bin, so every target of a table1 scene falls in that bin.
void addOtherTruss(Scene& scene, int stem, double attach, bool ripe, const ScenePlan& plan, Rng& rng) {
  TrussSpec spec;
  spec.stem = stem;
  spec.attach = attach;
  spec.outward = horizontal(rng.uniform(-180, 180));
  spec.ripe = ripe;
  spec.fruits = rng.integer(1, 6);
  for (int tries = 0; tries < 4; ++tries) {
    spec.kind = randomKind(rng);
    spec.length = ripe ? ripeLength(plan, rng) : rng.uniform(kUnripeMin, kUnripeMax);
    if (addTruss(scene, spec, rng) >= 0) return;
    spec.outward = horizontal(rng.uniform(-180, 180));
  }
}

void addLeaves(Scene& scene, int stem, int count, double spread, Rng& rng) {
  for (int i = 0; i < count; ++i) {
    LeafSpec leaf;
    leaf.stem = stem;
    do leaf.attach = rng.uniform(-spread, spread);
    while (std::abs(leaf.attach) < 0.03);
    leaf.outward = horizontal(rng.uniform(-180, 180));
    leaf.length = rng.uniform(0.2, 0.45);
    leaf.leaflet_length = rng.uniform(0.04, 0.09);
    leaf.leaflet_pairs = rng.integer(3, 5);
    addLeaf(scene, leaf, rng);
  }
}

int addPlant(Scene& scene, const Vector3d& at, double max_tilt_deg, int plant, Rng& rng) {
  StemSpec stem;
  stem.through = at;
  stem.direction = tilted(rng, max_tilt_deg);
  stem.radius = rng.uniform(0.005, 0.007);
  stem.plant = plant;
  stem.twine = rng.chance(0.7);
  return addStem(scene, stem, rng);
}

bool removable(const Scene& scene, int group, int primary_group, int keep_stem_group) {
  if (group == primary_group || group == keep_stem_group) return false;
  for (const SceneObject& o : scene.objects)
    if (o.group == group)
      return o.role == Role::Leaf || o.role == Role::Fruit || o.role == Role::Peduncle || o.role == Role::Calyx ||
             o.role == Role::Pedicel;
  return false;
}

void removeGroup(Scene& scene, int group) {
  for (SceneObject& o : scene.objects)
    if (o.group == group) o.removed = true;
  for (TrussRecord& t : scene.trusses)
    if (t.group == group) t.removed = true;
  scene.compact();
}

// Leaves (and other trusses) in front of the lens or hiding most of the
// target are parted away; the target's own fruits and stem stay.
void clearView(Scene& scene, const TrussRecord& target, int stem_group, const GeneratorParams& params, Rng& rng) {
  const Vector3f eye = scene.camera.center;
  std::map<int, Aabb> boxes;
  for (const Primitive& p : scene.primitives) {
    const Aabb b = bounds(p);
    if (b.finite()) boxes[scene.objects[p.object].group].grow(b);
  }
  for (const auto& [group, box] : boxes)
    if (box.distanceTo(eye) < params.camera_clearance && removable(scene, group, target.group, stem_group))
      removeGroup(scene, group);

  std::vector<Vector3f> peduncle, fruit;
  for (std::size_t i = 0; i < target.centerline.size(); i += 2) peduncle.push_back(target.centerline[i].cast<float>());
  const Vector3d toward = (eye.cast<double>() - target.fruit_center).normalized();
  const Vector3d side = toward.cross(Vector3d::UnitZ()).normalized(), lift = side.cross(toward);
  for (int k = -1; k < 8; ++k) {
    Vector3d n = toward;
    if (k >= 0) n = (toward + 0.6 * (std::cos(k * 0.785) * side + std::sin(k * 0.785) * lift)).normalized();
    fruit.push_back((target.fruit_center + 0.97 * target.fruit_radius * n).cast<float>());
  }
  const double wanted = rng.uniform(params.min_target_visible_fraction, 1.0);
  for (int round = 0; round < 40; ++round) {
    std::map<int, int> blockers;
    auto visible = [&](const std::vector<Vector3f>& samples) {
      int seen = 0;
      for (const Vector3f& s : samples) {
        const Vector3f d = s - eye;
        const float dist = d.norm();
        const Hit hit = castRay(scene, {eye, d / dist}, dist - 0.0015f);
        if (hit.primitive < 0) {
          ++seen;
          continue;
        }
        const int group = scene.objects[scene.primitives[hit.primitive].object].group;
        if (group == target.group) {
          ++seen;  // its own fruit or calyx in front: that is the real difficulty, keep it
          continue;
        }
        if (removable(scene, group, target.group, stem_group)) ++blockers[group];
      }
      return double(seen) / static_cast<double>(samples.size());
    };
    const double ped = visible(peduncle), fr = visible(fruit);
    if ((ped >= wanted && fr >= kFruitVisibleFraction) || blockers.empty()) return;
    const auto worst = std::max_element(blockers.begin(), blockers.end(),
                                        [](const auto& a, const auto& b) { return a.second < b.second; });
    removeGroup(scene, worst->first);
  }
}

}  // namespace

BuildResult buildScene(const ScenePlan& plan, const GeneratorParams& params, Rng& rng) {
  BuildResult out;
  Scene& scene = out.scene;
  scene.camera.intrinsics = intrinsicsFor(plan.width, plan.height, params.focal_per_width, params.depth_unit);
  const double elevation = degToRad(rng.uniform(25, 75)), azimuth = rng.uniform(0, 6.283185);
  scene.lighting.key_direction = Vector3f(float(std::cos(elevation) * std::cos(azimuth)),
                                          float(std::cos(elevation) * std::sin(azimuth)), float(std::sin(elevation)));
  scene.lighting.ambient = float(rng.uniform(0.85, 1.1));
  scene.lighting.key = float(rng.uniform(0.44, 0.69));
  scene.lighting.background = Vector3f::Constant(float(rng.uniform(0.7, 0.9)));
  scene.lighting.dapple_scale = float(rng.uniform(6, 14));
  scene.lighting.ambient_dapple = float(rng.uniform(0.4, 0.7));
  scene.lighting.dapple_seed = rng.bits();

  // The target plant, its ripe truss at the origin.
  const int target_stem = addPlant(scene, Vector3d::Zero(), 10, 0, rng);
  const int stem_group = scene.objects.back().group;
  TrussSpec primary;
  primary.stem = target_stem;
  primary.length = plan.peduncle_length_m;
  primary.ripe = true;
  primary.primary = true;
  for (int attempt = 0; attempt < kPrimaryAttempts && out.primary < 0; ++attempt) {
    // Short peduncles cannot stand upright or run along the stem and still
    // hold a fruit clear of it: after a few tries they come out landscape,
    // as the paper observes (cutting point level with the fruit).
    primary.kind = attempt < kPrimaryAttempts / 2 ? plan.kind : PeduncleKind::Horizontal;
    double az = 0;
    switch (primary.kind) {
      case PeduncleKind::Vertical:
        az = rng.uniform(-70, 70);
        break;
      case PeduncleKind::Horizontal: {
        const double side = rng.sign();
        az = side * rng.uniform(55, 90);
        break;
      }
      case PeduncleKind::Adjacent: {
        const double side = rng.sign();
        az = side * rng.uniform(40, 100);
        break;
      }
    }
    primary.outward = horizontal(az);
    primary.fruits = rng.integer(1, 6);
    out.primary = addTruss(scene, primary, rng);
  }
  if (out.primary < 0) return out;
  out.kind = scene.trusses[out.primary].kind;

  // The camera: aimed between fruit top and peduncle middle, a little off centre.
  const TrussRecord& t = scene.trusses[out.primary];
  const Vector3d aim = 0.5 * (t.fruit_top + t.centerline[t.centerline.size() / 2]);
  CameraModel& cam = scene.camera;
  cam.yaw_deg = rng.uniform(-params.max_yaw_deg, params.max_yaw_deg);
  cam.pitch_deg = rng.uniform(-params.max_pitch_deg, params.max_pitch_deg);
  cam.roll_deg = rng.uniform(-params.max_roll_deg, params.max_roll_deg);
  cam.world_from_camera = cameraRotation(cam.yaw_deg, cam.pitch_deg, cam.roll_deg);
  out.distance = rng.uniform(params.min_distance, params.max_distance);
  const Intrinsics& k = cam.intrinsics;
  const double aim_v = rng.uniform(-1, 1), aim_u = rng.uniform(-1, 1);
  aimCamera(cam, aim.cast<float>(), out.distance, k.cx + aim_u * params.aim_offset * k.width,
            k.cy + aim_v * params.aim_offset * k.height);

  // More trusses on the target plant: younger (green) above, sometimes one below.
  if (rng.chance(0.85)) addOtherTruss(scene, target_stem, rng.uniform(0.14, 0.28), false, plan, rng);
  if (rng.chance(0.35)) {
    const bool ripe = rng.chance(0.5);
    addOtherTruss(scene, target_stem, -rng.uniform(0.14, 0.25), ripe, plan, rng);
  }
  addLeaves(scene, target_stem, rng.integer(3, 5), 0.4, rng);

  // Neighbours in the row.
  int plant = 1;
  for (double side : {-1.0, 1.0}) {
    if (!rng.chance(0.85)) continue;
    const double dz = rng.uniform(-0.1, 0.1), dy = rng.uniform(-0.08, 0.1), dx = rng.uniform(0.2, 0.45);
    const Vector3d at(side * dx, dy, dz);
    const int stem = addPlant(scene, at, 20, plant++, rng);
    const int trusses = rng.integer(1, 2);
    for (int i = 0; i < trusses; ++i) {
      const bool ripe = rng.chance(kNeighbourRipe);
      addOtherTruss(scene, stem, rng.uniform(-0.25, 0.25), ripe, plan, rng);
    }
    addLeaves(scene, stem, rng.integer(2, 4), 0.4, rng);
  }
  // The other half of the double row, behind.
  const double back_y = rng.uniform(0.45, 0.8);
  for (double x = -1.0 + rng.uniform(0, 0.3); x < 1.0; x += rng.uniform(0.25, 0.45)) {
    const double z = rng.uniform(-0.2, 0.2), y = back_y + rng.uniform(-0.05, 0.05);
    const int stem = addPlant(scene, Vector3d(x, y, z), 20, plant++, rng);
    const bool ripe = rng.chance(kBackRowRipe);
    addOtherTruss(scene, stem, rng.uniform(-0.3, 0.3), ripe, plan, rng);
    addLeaves(scene, stem, rng.integer(2, 3), 0.4, rng);
  }
  GreenhouseSpec house;
  house.floor_z = -rng.uniform(0.7, 1.4);
  house.hedge_y = back_y + rng.uniform(0.8, 1.6);
  house.far_y = rng.uniform(8, 20);
  addGreenhouse(scene, house, rng);

  const TrussRecord target = scene.trusses[out.primary];
  clearView(scene, target, stem_group, params, rng);
  return out;
}

}  // namespace cutpoint::synth
