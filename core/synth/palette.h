// Colours of greenhouse materials, calibrated against the real Azure Kinect
// frames in shared/real (label.png masks, mean RGB under greenhouse light):
//   ripe fruit   206  87  53   (orange-red; highlights saturate to white)
//   unripe fruit 125 122  55   (yellow-green; most fruit in those frames)
//   leaf          90 103  76   (dull grey-green)
//   stem         115 117  85
//   background   139 137 135   (white plastic, grey structures, sky)
// The albedos were tuned until the rendered means matched: over 30 table1
// scenes (label.png masks) ripe 211 88 51, unripe 129 133 60, leaf 92 107 78,
// stem 116 119 86. The spread is a little narrower than the real frames'
// (ripe red p10/50/90: 150/219/255 here, 113/204/255 there). Each draw is
// varied per object.
#pragma once
#include "cutpoint/synth/random.h"
#include "cutpoint/synth/scene.h"

namespace cutpoint::synth {

Material ripeFruitMaterial(Rng& rng);
Material unripeFruitMaterial(Rng& rng, bool turning);
Material leafMaterial(Rng& rng);
Material stemMaterial(Rng& rng);
Material peduncleMaterial(Rng& rng, const Material& stem);
Material calyxMaterial(Rng& rng);
Material twineMaterial(Rng& rng);
Material plasticMaterial(Rng& rng);  // white/grey floor cover, slabs, greenhouse film
Material metalMaterial(Rng& rng);    // heating pipes, posts
Material hedgeMaterial(Rng& rng);    // far plants, seen as a mottled wall

}  // namespace cutpoint::synth
