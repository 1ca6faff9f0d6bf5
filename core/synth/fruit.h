// Fruits of a truss: oblate ellipsoids whose calyx axis may lean, their
// calyx of sepals, and fitting a fruit beside a stem.
#pragma once
#include <Eigen/Core>

#include "cutpoint/synth/random.h"
#include "cutpoint/synth/scene.h"

namespace cutpoint::synth {

// An oblate fruit whose calyx axis may lean towards the stem, as fruits do
// when a short peduncle pulls them in.
struct Fruit {
  Eigen::Vector3d center{0, 0, 0};
  double radius = 0, flatness = 1;
  Eigen::Vector3d axis{0, 0, 1};  // centre -> calyx
  Eigen::Vector3d calyx() const { return center + flatness * radius * axis; }
  // Highest point along up (world z): the support point of the ellipsoid.
  Eigen::Vector3d top() const;
};

// Fruit surface at least this far from the stem surface.
constexpr double kFruitStemGap = 0.001;

bool clearOfStem(const StemRecord& stem, const Fruit& f);
Fruit hangingFrom(const Eigen::Vector3d& calyx, double radius, double flatness, const Eigen::Vector3d& toward_stem,
                  double lean_rad);
// The fruit hanging from `calyx` that is closest to `wanted` in size and
// leans the least, without touching the stem; radius 0 if none fits.
Fruit fitFruit(const StemRecord& stem, const Eigen::Vector3d& calyx, const Eigen::Vector3d& toward_stem,
               double flatness, double wanted, double lo, double min_lean, double max_lean);

void addFruitBody(Scene& scene, const Fruit& f, int object, Rng& rng);
// 5-6 sepals, each two flattened ellipsoids so they can curl up (hiding the
// peduncle's base) or drape over the shoulder.
void addCalyx(Scene& scene, const Fruit& f, int object, Rng& rng);

}  // namespace cutpoint::synth
