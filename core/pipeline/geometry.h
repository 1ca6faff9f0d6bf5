// Fixed directions of the camera frame the pipeline works in (docs/format.md
// "Frames and units": metres, x right, y down, z forward), and the search
// directions derived from "up".
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

#include "cutpoint/pipeline/config.h"

namespace cutpoint {

// The viewing axis: the camera looks along +z of its optical frame.
inline const Eigen::Vector3f kViewAxis = Eigen::Vector3f::UnitZ();

// Whether the far steps (config.h, far_from) apply at `p`: they are on and
// `p` lies beyond far_from along the viewing axis.
inline bool beyondFarFrom(const DetectorConfig& config, const Eigen::Vector3f& p) {
  return config.far_from > 0.f && p.dot(kViewAxis) > config.far_from;
}

// Search directions for `up` and the end-effector angle (degrees, about the
// viewing axis): vertical = up, horizontal = +/- the in-image perpendicular.
struct SearchDirection {
  std::string name;
  Eigen::Vector3f axis;
};
std::vector<SearchDirection> searchDirections(const DetectorConfig& config, const Eigen::Vector3f& up);

}  // namespace cutpoint
