// Small analytic clouds built inside tests: spheres and tubes sampled on
// their surfaces, and a colour model trained on obvious red vs green/grey.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "cutpoint/io/cloud.h"
#include "cutpoint/pipeline/color_model.h"
#include "cutpoint/pipeline/peduncle_stats.h"

namespace cutpoint::testing {

// The statistics shipped in assets/stats.json, without reading the file.
inline PeduncleStats shippedStats() {
  PeduncleStats s;
  s.mu_w = 0.0045;
  s.sigma_w = 0.0010;
  s.mu_d = 0.013;
  s.sigma_d = 0.0039;
  return s;
}

inline const Rgb kRed{200, 30, 25};
inline const Rgb kGreen{60, 140, 50};

inline void addSphere(Cloud& c, const Eigen::Vector3f& center, float r, const Rgb& rgb, float spacing = 0.001f) {
  const int rings = std::max(4, static_cast<int>(M_PI * r / spacing));
  for (int i = 0; i <= rings; ++i) {
    const float theta = static_cast<float>(M_PI) * static_cast<float>(i) / static_cast<float>(rings);
    const int around = std::max(1, static_cast<int>(2 * M_PI * r * std::sin(theta) / spacing));
    for (int k = 0; k < around; ++k) {
      const float phi = 2.f * static_cast<float>(M_PI) * static_cast<float>(k) / static_cast<float>(around);
      c.points.push_back(center + r * Eigen::Vector3f(std::sin(theta) * std::cos(phi), std::cos(theta),
                                                      std::sin(theta) * std::sin(phi)));
      c.colors.push_back(rgb);
    }
  }
}

// A tube of radius r along the segment a-b.
inline void addTube(Cloud& c, const Eigen::Vector3f& a, const Eigen::Vector3f& b, float r, const Rgb& rgb,
                    float spacing = 0.001f) {
  const Eigen::Vector3f axis = (b - a).normalized();
  const Eigen::Vector3f u = axis.unitOrthogonal(), v = axis.cross(u);
  const int steps = std::max(1, static_cast<int>((b - a).norm() / spacing));
  const int around = std::max(6, static_cast<int>(2 * M_PI * r / spacing));
  for (int i = 0; i <= steps; ++i) {
    const Eigen::Vector3f p = a + (b - a) * (static_cast<float>(i) / static_cast<float>(steps));
    for (int k = 0; k < around; ++k) {
      const float phi = 2.f * static_cast<float>(M_PI) * static_cast<float>(k) / static_cast<float>(around);
      c.points.push_back(p + r * (std::cos(phi) * u + std::sin(phi) * v));
      c.colors.push_back(rgb);
    }
  }
}

inline void finish(Cloud& c) {
  c.width = static_cast<int>(c.points.size());
  c.height = 1;
}

inline ColorModel trainedRedModel(int lut_bits = 5) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> u(0, 255);
  std::vector<ColorSample> samples;
  for (int i = 0; i < 600; ++i) {
    const Rgb rgb{static_cast<std::uint8_t>(u(rng)), static_cast<std::uint8_t>(u(rng)),
                  static_cast<std::uint8_t>(u(rng))};
    // "Tomato": clearly red, red well above green and blue.
    const bool red = rgb[0] > 120 && rgb[0] > rgb[1] + 60 && rgb[0] > rgb[2] + 60;
    samples.push_back({rgb, red});
  }
  for (int i = 0; i < 100; ++i) {  // make sure both pure colours are represented
    samples.push_back({kRed, true});
    samples.push_back({kGreen, false});
  }
  SvmTrainParams params;
  params.c = 10;
  params.gamma = 2e-4;
  return ColorModel::train(samples, params, lut_bits);
}

}  // namespace cutpoint::testing
