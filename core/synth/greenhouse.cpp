#include "cutpoint/synth/greenhouse.h"

#include <algorithm>

#include "cutpoint/synth/palette.h"
#include "cutpoint/synth/plant.h"

namespace cutpoint::synth {
using Eigen::Vector3d;
using Eigen::Vector3f;

namespace {

constexpr double kPipeRadius = 0.0255;  // 51 mm heating pipe
constexpr double kRunSegment = 0.4;     // long runs split for tight screen bins

void addRun(Scene& scene, double y, double z, double half_length, double radius, int object) {
  std::vector<Vector3d> axis;
  for (double x = -half_length; x <= half_length + 1e-9; x += kRunSegment) axis.emplace_back(x, y, z);
  addTube(scene, axis, std::vector<double>(axis.size(), radius), object);
}

}  // namespace

void addGreenhouse(Scene& scene, const GreenhouseSpec& spec, Rng& rng) {
  const int group = scene.newGroup();
  auto object = [&](const Material& m, std::uint16_t label = kLabelBackground) {
    return scene.addObject(label, scene.addMaterial(m), Role::Background, group);
  };
  scene.add(makePlane(Vector3f(0, 0, float(spec.floor_z)), Vector3f::UnitZ(), object(plasticMaterial(rng))));
  Material cover = plasticMaterial(rng);
  cover.albedo = Vector3f::Constant(float(rng.uniform(0.6, 0.9)));
  scene.add(makePlane(Vector3f(0, float(spec.far_y), 0), -Vector3f::UnitY(), object(cover)));

  // The next rows: a hedge of foliage with gaps onto the far cover.
  Primitive hedge =
      makePlane(Vector3f(0, float(spec.hedge_y), 0), -Vector3f::UnitY(), object(hedgeMaterial(rng), kLabelLeaf));
  hedge.cutout_scale = float(rng.uniform(5, 12));
  hedge.cutout_threshold = float(rng.uniform(0.35, 0.55));
  hedge.cutout_seed = rng.bits();
  scene.add(hedge);

  // Heating pipes under this row and the next, and a substrate slab.
  const int pipe = object(metalMaterial(rng));
  const double pipe_z = spec.floor_z + rng.uniform(0.08, 0.15);
  for (double dy : {-0.3, 0.3}) addRun(scene, spec.row_y + dy, pipe_z, spec.half_length, kPipeRadius, pipe);
  const int slab = object(plasticMaterial(rng));
  const double slab_radius = rng.uniform(0.06, 0.09);
  const double slab_z = std::min(spec.floor_z + rng.uniform(0.3, 0.5), spec.slab_top - slab_radius);
  addRun(scene, spec.row_y + rng.uniform(-0.05, 0.05), slab_z, spec.half_length, slab_radius, slab);

  // Posts of the greenhouse frame between the rows.
  const int post = object(metalMaterial(rng));
  const int posts = rng.integer(1, 3);
  for (int i = 0; i < posts; ++i) {
    const double x = rng.uniform(-1.5, 1.5), y = spec.row_y + rng.uniform(0.8, spec.hedge_y - spec.row_y - 0.1);
    std::vector<Vector3d> axis;
    for (double z = spec.floor_z; z <= spec.floor_z + 4.0; z += kRunSegment) axis.emplace_back(x, y, z);
    addTube(scene, axis, std::vector<double>(axis.size(), rng.uniform(0.02, 0.04)), post);
  }
}

}  // namespace cutpoint::synth
