// Building plants into a Scene: stems (with their support twine), trusses
// (peduncle, fruits, calyces, pedicels) and compound leaves.
#pragma once
#include <Eigen/Core>

#include "cutpoint/synth/random.h"
#include "cutpoint/synth/scene.h"

namespace cutpoint::synth {

struct StemSpec {
  Eigen::Vector3d through{0, 0, 0};    // a point on the axis
  Eigen::Vector3d direction{0, 0, 1};  // towards the growing tip (up-ish)
  double below = 0.6, above = 0.6;     // axis extent from `through`
  double radius = 0.006;
  int plant = 0;
  bool twine = true;  // support twine wound around it
};
int addStem(Scene& scene, const StemSpec& spec, Rng& rng);  // returns the stem record

struct TrussSpec {
  int stem = 0;
  double attach = 0;                  // along the stem axis from StemSpec::through
  Eigen::Vector3d outward{0, -1, 0};  // horizontal side the truss grows to
  PeduncleKind kind = PeduncleKind::Vertical;
  double length = 0.02;  // peduncle arc length
  bool ripe = true;
  bool primary = false;
  int fruits = 3;
  double min_fruit_radius = 0.009, max_fruit_radius = 0.030;
};
// Returns the truss record, or -1 when no peduncle of this kind and length
// fits (the caller picks another side or kind).
int addTruss(Scene& scene, const TrussSpec& spec, Rng& rng);

struct LeafSpec {
  int stem = 0;
  double attach = 0;
  Eigen::Vector3d outward{1, 0, 0};
  double length = 0.25;  // rachis
  double leaflet_length = 0.05;
  int leaflet_pairs = 3;
};
void addLeaf(Scene& scene, const LeafSpec& spec, Rng& rng);

// Helpers shared by the builders.
// A chain of capsules along `axis` with per-point radii.
void addTube(Scene& scene, const std::vector<Eigen::Vector3d>& axis, const std::vector<double>& radii, int object);

}  // namespace cutpoint::synth
