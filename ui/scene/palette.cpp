// Colours of the scene builder, shared with the studio's panels.
#include <algorithm>
#include <array>

#include "cutpoint/scene/scene_builder.h"

namespace cutpoint::scene::palette {

namespace {
// Qualitative palette (Tableau 10 without its red, which means "tomato").
constexpr std::array<std::array<int, 3>, 9> kClusters = {{{31, 119, 180},
                                                          {255, 127, 14},
                                                          {44, 160, 44},
                                                          {148, 103, 189},
                                                          {140, 86, 75},
                                                          {227, 119, 194},
                                                          {127, 127, 127},
                                                          {188, 189, 34},
                                                          {23, 190, 207}}};
// Slice colours: neighbours differ strongly in hue and brightness.
constexpr std::array<std::array<int, 3>, 8> kSlices = {{{230, 25, 75},
                                                        {60, 180, 75},
                                                        {0, 130, 200},
                                                        {245, 130, 48},
                                                        {145, 30, 180},
                                                        {70, 240, 240},
                                                        {240, 50, 230},
                                                        {210, 245, 60}}};
Color fromTable(const std::array<int, 3>& c) { return rgb8(c[0], c[1], c[2]); }
Color mix(const Color& a, const Color& b, float t) {
  return {a.r + (b.r - a.r) * t, a.g + (b.g - a.g) * t, a.b + (b.b - a.b) * t};
}
}  // namespace

Color cluster(int index) {
  const int n = static_cast<int>(kClusters.size());
  return fromTable(kClusters[((index % n) + n) % n]);
}
Color slice(int slice_index) {
  const int n = static_cast<int>(kSlices.size());
  return fromTable(kSlices[((slice_index % n) + n) % n]);
}
Color tomato() { return rgb8(214, 39, 40); }
Color notTomato() { return rgb8(170, 170, 170); }
Color role(int node_role) {
  switch (node_role) {
    case 1:
      return rgb8(0, 170, 60);  // peduncle
    case 2:
      return rgb8(120, 70, 20);  // stem
    case 3:
      return rgb8(214, 39, 40);  // fruit (as the SVM's tomato)
    case 4:
      return rgb8(160, 90, 200);  // calyx
    default:
      return rgb8(150, 150, 160);  // other
  }
}
Color mahalanobis(double d, double max_d) {
  // Blue (D = 0, a perfect peduncle) through yellow to red (D >= max_d).
  const float t = max_d > 0 ? static_cast<float>(std::clamp(d / max_d, 0.0, 1.0)) : 1.f;
  const Color blue = rgb8(40, 80, 220), yellow = rgb8(240, 220, 40), red = rgb8(220, 30, 30);
  return t < 0.5f ? mix(blue, yellow, t * 2.f) : mix(yellow, red, (t - 0.5f) * 2.f);
}
Color grown(const Color& cluster_color) { return mix(cluster_color, Color{1.f, 1.f, 1.f}, 0.55f); }
Color keptPath() { return rgb8(255, 140, 0); }
Color path() { return rgb8(60, 110, 200); }
Color edge() { return rgb8(60, 60, 60); }
Color cutPlane() { return rgb8(255, 200, 0); }
Color cutPlaneOutline() { return rgb8(200, 120, 0); }
Color cutMarker() { return rgb8(255, 0, 255); }
Color selection() { return rgb8(0, 230, 255); }
Color groundTruth() { return rgb8(0, 200, 120); }
Color contrast(const Color& background) {
  const float luminance = 0.299f * background.r + 0.587f * background.g + 0.114f * background.b;
  return luminance > 0.5f ? Color{0.f, 0.f, 0.f} : Color{1.f, 1.f, 1.f};
}

}  // namespace cutpoint::scene::palette
