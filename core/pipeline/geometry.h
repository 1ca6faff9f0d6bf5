// Fixed directions of the camera frame the pipeline works in (docs/format.md
// "Frames and units": metres, x right, y down, z forward).
#pragma once
#include <Eigen/Core>

namespace cutpoint {

// The viewing axis: the camera looks along +z of its optical frame.
inline const Eigen::Vector3f kViewAxis = Eigen::Vector3f::UnitZ();

}  // namespace cutpoint
