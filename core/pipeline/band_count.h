// The stem search's inner loop (stem_model.cpp): how many voxel centroids
// lie in a band about a line and in the shells beside it. The RANSAC scores
// every hypothesis over up to a few hundred centroids; stored as three
// arrays of floats, one per axis, the loop compiles to packed SSE2 (four
// centroids at a time) where an array of Eigen::Vector3f kept it scalar.
#pragma once
#include <Eigen/Core>
#include <vector>

namespace cutpoint {

// Eigen's dot of two 3-vectors as Eigen 3.4 adds it up: a0*b0 + (a1*b1 +
// a2*b2). Float addition does not associate, so another order would move a
// centroid at a band's edge across it now and then.
inline float dotAsEigen(float ax, float ay, float az, float bx, float by, float bz) {
  return ax * bx + (ay * by + az * bz);
}

// Points as three arrays of coordinates.
struct PointColumns {
  std::vector<float> x, y, z;
  int size() const { return static_cast<int>(x.size()); }
  void push_back(const Eigen::Vector3f& p) {
    x.push_back(p.x());
    y.push_back(p.y());
    z.push_back(p.z());
  }
};

struct BandCounts {
  int in = 0;     // |lateral offset| <= band
  int left = 0;   // -2 band <= offset < -band
  int right = 0;  // band < offset <= 2 band
};

// Of `points` within `depth_band` of p along `depth` (|r . depth| not above
// it, r = point - p), those in the band of half-width `band` along `lateral`
// and in either shell beside it: the same counts, bit for bit, as the loop
// over Eigen::Vector3f centroids with r.dot(depth) and r.dot(lateral).
BandCounts countInBand(const PointColumns& points, const Eigen::Vector3f& p, const Eigen::Vector3f& lateral,
                       const Eigen::Vector3f& depth, float band, float depth_band);

}  // namespace cutpoint
