#include "cutpoint/scene/shapes.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace cutpoint::scene::shapes {

const std::array<CubeFace, 6>& cubeFaces() {
  static const std::array<CubeFace, 6> faces = [] {
    const int corners[6][4] = {{0, 2, 6, 4}, {1, 5, 7, 3}, {0, 4, 5, 1}, {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 6, 7, 5}};
    const Eigen::Vector3f normals[6] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};
    std::array<CubeFace, 6> out;
    for (int f = 0; f < 6; ++f) {
      std::array<int, 4> c = {corners[f][0], corners[f][1], corners[f][2], corners[f][3]};
      // Counter-clockwise seen from outside: VTK's two-sided lighting flips
      // the normal of faces it sees from behind, which would turn them black.
      if ((cubeCorner(c[1]) - cubeCorner(c[0])).cross(cubeCorner(c[2]) - cubeCorner(c[0])).dot(normals[f]) < 0)
        std::swap(c[1], c[3]);
      out[f] = {c, normals[f]};
    }
    return out;
  }();
  return faces;
}

std::vector<Eigen::Vector3f> discVertices(const Eigen::Vector3f& center, const Eigen::Vector3f& normal, float radius,
                                          int sides) {
  constexpr double kPi = 3.14159265358979323846;
  sides = std::max(3, sides);
  if (normal.norm() < 1e-9f) return {};
  const Eigen::Vector3d n = normal.cast<double>().normalized();
  // In-plane basis with u along the view's x as far as possible, so squares
  // read as squares from the sensor.
  const Eigen::Vector3d ref = std::abs(n.x()) < 0.9 ? Eigen::Vector3d(1, 0, 0) : Eigen::Vector3d(0, 1, 0);
  const Eigen::Vector3d u = (ref - n * n.dot(ref)).normalized(), v = n.cross(u);
  // Vertices sit between the axes; a square's corners then reach radius / cos(45 deg).
  const double r = sides == 4 ? radius / std::cos(kPi / 4) : radius;
  std::vector<Eigen::Vector3f> out;
  for (int k = 0; k < sides; ++k) {
    const double a = 2 * kPi * k / sides + kPi / sides;
    out.push_back((center.cast<double>() + (u * std::cos(a) + v * std::sin(a)) * r).cast<float>());
  }
  return out;
}

}  // namespace cutpoint::scene::shapes
