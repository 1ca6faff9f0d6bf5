#include "cutpoint/pipeline/geometry.h"

#include <Eigen/Geometry>
#include <cmath>

namespace cutpoint {

namespace {

Eigen::Vector3f rotateAboutView(const Eigen::Vector3f& v, float degrees) {
  const float a = degrees * static_cast<float>(M_PI) / 180.f;
  return Eigen::AngleAxisf(a, kViewAxis) * v;
}

}  // namespace

std::vector<SearchDirection> searchDirections(const DetectorConfig& config, const Eigen::Vector3f& up_in) {
  const Eigen::Vector3f up = up_in.normalized();
  Eigen::Vector3f horizontal = kViewAxis.cross(up);  // camera x when up is -y
  horizontal = horizontal.norm() < 1e-6f ? up.unitOrthogonal() : horizontal.normalized();
  std::vector<SearchDirection> out;
  if (config.search_vertical)
    out.push_back({"vertical", rotateAboutView(up, config.end_effector_angle_deg).normalized()});
  if (config.search_horizontal) {
    const Eigen::Vector3f h = rotateAboutView(horizontal, config.end_effector_angle_deg).normalized();
    out.push_back({"horizontal+", h});
    out.push_back({"horizontal-", -h});
  }
  return out;
}

}  // namespace cutpoint
