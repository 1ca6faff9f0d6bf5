// Beyond the paper (step 1, dense half): far pixels of an organized cloud
// take the median depth of their 3x3 neighbours that lie near them in
// depth. One view's depth noise grows with the square of range (table1:
// 0.5 + 4 z^2 mm, mostly white per pixel), so beyond about 0.7 m a
// peduncle's points scatter along the line of sight further than its width
// and hardly a 2.5 mm voxel holds two of them; the median leaves an edge
// where the neighbours lie far apart in depth (docs/method.md, "Far fruit").
#pragma once
#include <vector>

#include "cutpoint/io/cloud.h"

namespace cutpoint {

// Whether any of `indices` is a finite point of `cloud` farther than
// `from_depth` along +z.
bool anyFartherThan(const Cloud& cloud, const std::vector<int>& indices, float from_depth);

// The median of a pixel's 3x3 neighbourhood: of the `count` finite values
// among `values`, the others +infinity, the one of rank count / 2 (from 0).
// `values` is left sorted.
constexpr int kMedianNeighbourhood = 9;
float medianOfNine(float (&values)[kMedianNeighbourhood], int count);
// The same of nine finite values (count 9, most pixels of a far surface),
// by fewer compares; `values` is left in some other order.
float medianOfAllNine(float (&values)[kMedianNeighbourhood]);

// A copy of `cloud` where each of `indices` that is a finite point farther
// than `from_depth` is moved along its ray to the median depth of the finite
// points of its 3x3 neighbourhood within `tolerance_per_m2` * z^2 of its own
// depth (read from `cloud`, so the order does not matter). Other points are
// copied unchanged; an unorganized cloud comes back as it is.
Cloud smoothFarDepth(const Cloud& cloud, const std::vector<int>& indices, float from_depth, float tolerance_per_m2);

}  // namespace cutpoint
