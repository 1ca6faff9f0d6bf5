// Ray casting the scene through the pinhole camera, then the RGB-D sensor
// model: colour shading and noise, depth noise, quantisation, dropouts and
// flying pixels.
#pragma once
#include <vector>

#include "cutpoint/synth/random.h"
#include "cutpoint/synth/scene.h"

namespace cutpoint::synth {

struct RenderOutput {
  Cloud cloud;               // organized, camera frame, NaN without depth; labels filled
  std::vector<int> objects;  // object seen at each pixel (-1: nothing)
  std::vector<bool> flying;  // depth mixed across an edge
};

// What each pixel's primary ray hit, before the sensor model.
struct RayCast {
  std::vector<float> t;        // distance along the unit ray (inf: miss)
  std::vector<int> primitive;  // -1: miss
  std::vector<Eigen::Vector3f> normal;
};

RayCast castRays(const Scene& scene);
RenderOutput render(const Scene& scene, const GeneratorParams& params, Rng& sensor_rng);

// Nearest hit along one ray, over every primitive (slow; for visibility tests).
Hit castRay(const Scene& scene, const Ray& ray, float tmax);

}  // namespace cutpoint::synth
