// Assembling one greenhouse scene from a plan: the target plant and its
// ripe truss, the camera aimed at it, more trusses, leaves, neighbouring
// plants, the second row and the greenhouse; then leaves that would cover the
// lens or hide most of the target are taken away, as a picker would part them.
#pragma once
#include "cutpoint/synth/random.h"
#include "cutpoint/synth/scene.h"

namespace cutpoint::synth {

struct BuildResult {
  Scene scene;
  int primary = -1;                            // truss the camera aims at
  double distance = 0;                         // camera centre to the aim point
  PeduncleKind kind = PeduncleKind::Vertical;  // what the primary became (short ones cannot stand upright)
};

BuildResult buildScene(const ScenePlan& plan, const GeneratorParams& params, Rng& rng);

}  // namespace cutpoint::synth
