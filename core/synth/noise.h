// Procedural value noise for textures and cut-out masks: a hash of the
// lattice cell, so it needs no tables and is identical on every platform.
#pragma once
#include <Eigen/Core>
#include <cmath>
#include <cstdint>

namespace cutpoint::synth {

inline float latticeValue(int x, int y, int z, std::uint32_t seed) {
  std::uint32_t h =
      seed ^ (std::uint32_t(x) * 73856093u) ^ (std::uint32_t(y) * 19349663u) ^ (std::uint32_t(z) * 83492791u);
  h ^= h >> 13;
  h *= 0x5bd1e995u;
  h ^= h >> 15;
  h *= 0x27d4eb2du;
  h ^= h >> 16;
  return float(h) * (1.0f / 4294967296.0f);
}

// Smooth noise in [0, 1] with unit feature size.
inline float valueNoise(const Eigen::Vector3f& p, std::uint32_t seed) {
  const float fx = std::floor(p.x()), fy = std::floor(p.y()), fz = std::floor(p.z());
  const int x = int(fx), y = int(fy), z = int(fz);
  auto smooth = [](float t) { return t * t * (3.f - 2.f * t); };
  const float tx = smooth(p.x() - fx), ty = smooth(p.y() - fy), tz = smooth(p.z() - fz);
  auto lerp = [](float a, float b, float t) { return a + (b - a) * t; };
  const float c00 = lerp(latticeValue(x, y, z, seed), latticeValue(x + 1, y, z, seed), tx);
  const float c10 = lerp(latticeValue(x, y + 1, z, seed), latticeValue(x + 1, y + 1, z, seed), tx);
  const float c01 = lerp(latticeValue(x, y, z + 1, seed), latticeValue(x + 1, y, z + 1, seed), tx);
  const float c11 = lerp(latticeValue(x, y + 1, z + 1, seed), latticeValue(x + 1, y + 1, z + 1, seed), tx);
  return lerp(lerp(c00, c10, ty), lerp(c01, c11, ty), tz);
}

// Three octaves, still in [0, 1].
inline float fractalNoise(const Eigen::Vector3f& p, std::uint32_t seed) {
  return (valueNoise(p, seed) * 4.f + valueNoise(p * 2.03f, seed + 1) * 2.f + valueNoise(p * 4.11f, seed + 2)) / 7.f;
}

}  // namespace cutpoint::synth
