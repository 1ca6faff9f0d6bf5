// Internal: the shapes both backends draw (VTK meshes and the SVG writer),
// in one place so a vector figure matches the raster one.
#pragma once
#include <Eigen/Core>
#include <array>
#include <vector>

namespace cutpoint::scene::shapes {

// Unit cube faces: corner indices (bit 0 = +x, bit 1 = +y, bit 2 = +z),
// counter-clockwise seen from outside, and their outward normals.
struct CubeFace {
  std::array<int, 4> corners;
  Eigen::Vector3f normal;
};
const std::array<CubeFace, 6>& cubeFaces();
inline Eigen::Vector3f cubeCorner(int c) {
  return {(c & 1) ? 0.5f : -0.5f, (c & 2) ? 0.5f : -0.5f, (c & 4) ? 0.5f : -0.5f};
}

// Vertices of a disc (regular polygon) of `radius` around `center` in the
// plane normal to `normal`; with 4 sides a square of half-size `radius`.
std::vector<Eigen::Vector3f> discVertices(const Eigen::Vector3f& center, const Eigen::Vector3f& normal, float radius,
                                          int sides);

}  // namespace cutpoint::scene::shapes
