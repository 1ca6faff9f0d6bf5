#include "cutpoint/synth/palette.h"

namespace cutpoint::synth {
using Eigen::Vector3f;

namespace {

Vector3f jitter(Rng& rng, const Vector3f& base, double relative) {
  const float scale = float(rng.uniform(1.0 - relative, 1.0 + relative));
  Vector3f c = base * scale;
  for (int i = 0; i < 3; ++i) c[i] *= float(rng.uniform(1.0 - relative * 0.5, 1.0 + relative * 0.5));
  return c.cwiseMin(Vector3f::Ones()).cwiseMax(Vector3f::Zero());
}

Material base(Rng& rng, const Vector3f& albedo, double variation, float texture_amplitude, float texture_scale) {
  Material m;
  m.albedo = jitter(rng, albedo, variation);
  m.texture_amplitude = texture_amplitude;
  m.texture_scale = texture_scale;
  m.texture_seed = rng.bits();
  return m;
}

}  // namespace

Material ripeFruitMaterial(Rng& rng) {
  // From deep red to orange-red.
  const float t = float(rng.uniform());
  const Vector3f red(0.90f, 0.26f, 0.17f), orange(0.95f, 0.45f, 0.24f);
  Material m = base(rng, red + t * (orange - red), 0.12, 0.05f, 60.f);
  m.specular = float(rng.uniform(0.35, 0.7));
  m.shininess = float(rng.uniform(25, 70));
  m.shoulder = Vector3f(0.92f, 0.55f, 0.25f);  // yellowish shoulders near the calyx
  m.shoulder_strength = float(rng.uniform(0.0, 0.4));
  return m;
}

Material unripeFruitMaterial(Rng& rng, bool turning) {
  Vector3f c;
  if (turning) {
    c = Vector3f(0.74f, 0.52f, 0.24f);  // orange-green "breaker"
  } else {
    const float t = float(rng.uniform());  // green .. yellow-green
    c = Vector3f(0.45f, 0.56f, 0.27f) + t * (Vector3f(0.62f, 0.60f, 0.24f) - Vector3f(0.45f, 0.56f, 0.27f));
  }
  Material m = base(rng, c, 0.08, 0.06f, 60.f);
  m.specular = float(rng.uniform(0.3, 0.6));
  m.shininess = float(rng.uniform(25, 60));
  m.shoulder = Vector3f(0.36f, 0.48f, 0.22f);  // darker green shoulders
  m.shoulder_strength = float(rng.uniform(0.2, 0.6));
  return m;
}

Material leafMaterial(Rng& rng) {
  Material m = base(rng, Vector3f(0.44f, 0.52f, 0.37f), 0.25, 0.2f, 120.f);
  m.specular = 0.08f;
  m.shininess = 12.f;
  return m;
}

Material stemMaterial(Rng& rng) {
  Material m = base(rng, Vector3f(0.52f, 0.54f, 0.38f), 0.1, 0.12f, 150.f);
  m.specular = 0.05f;
  return m;
}

Material peduncleMaterial(Rng& rng, const Material& stem) {
  Material m = base(rng, stem.albedo.cwiseProduct(Vector3f(0.95f, 1.0f, 0.92f)), 0.06, 0.12f, 250.f);
  m.specular = 0.05f;
  return m;
}

Material calyxMaterial(Rng& rng) {
  Material m = base(rng, Vector3f(0.37f, 0.50f, 0.26f), 0.12, 0.12f, 300.f);
  m.specular = 0.05f;
  return m;
}

Material twineMaterial(Rng& rng) { return base(rng, Vector3f(0.85f, 0.83f, 0.75f), 0.08, 0.1f, 300.f); }

Material plasticMaterial(Rng& rng) {
  const float grey = float(rng.uniform(0.45, 0.9));
  Material m = base(rng, Vector3f(grey, grey, grey * 0.98f), 0.05, 0.25f, 6.f);
  m.specular = 0.1f;
  return m;
}

Material metalMaterial(Rng& rng) {
  const float grey = float(rng.uniform(0.5, 0.8));
  Material m = base(rng, Vector3f(grey, grey, grey * 1.02f), 0.05, 0.1f, 20.f);
  m.specular = 0.5f;
  m.shininess = 40.f;
  return m;
}

Material hedgeMaterial(Rng& rng) { return base(rng, Vector3f(0.41f, 0.48f, 0.34f), 0.15, 0.45f, 25.f); }

}  // namespace cutpoint::synth
