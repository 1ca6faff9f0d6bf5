// The chromaticity (r, g, b over their sum) of a set of dense voxels, from
// their mean colours weighted by their points: a colour with the light's
// brightness divided out, so a sunlit and a shaded part of one organ read
// alike. The traced peduncle compares a cut's with the stem's
// (trace_max_stem_chroma_gap, docs/method.md "A cut of the stem's colour").
#pragma once
#include <Eigen/Core>
#include <vector>

#include "cutpoint/pipeline/voxel_grid.h"

namespace cutpoint {

// Zero when the voxels hold no point or only black ones.
Eigen::Vector3f voxelChromaticity(const VoxelGrid& grid, const std::vector<int>& voxels);

// The distance between two chromaticities (voxelChromaticity); 0 when
// either is zero, a set with no colour (nothing to tell them apart by).
float chromaticityGap(const Eigen::Vector3f& a, const Eigen::Vector3f& b);

}  // namespace cutpoint
