// The greenhouse around the plants: floor cover, heating pipes (the robot's
// rails), substrate slabs, posts, a distant hedge of plants with gaps, and
// the far cover (beyond the sensor's range: colour but no depth).
#pragma once
#include "cutpoint/synth/random.h"
#include "cutpoint/synth/scene.h"

namespace cutpoint::synth {

struct GreenhouseSpec {
  double row_y = 0;  // the target row's plane
  double floor_z = -1.0;
  double slab_top = -0.35;   // substrate slabs stay at least this far below the target truss
  double hedge_y = 1.8;      // next rows, seen as one mottled wall
  double far_y = 12.0;       // greenhouse end wall / cover
  double half_length = 4.0;  // how far pipes and slabs run along x
};

void addGreenhouse(Scene& scene, const GreenhouseSpec& spec, Rng& rng);

}  // namespace cutpoint::synth
