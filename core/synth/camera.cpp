#include "cutpoint/synth/camera.h"

#include <Eigen/Geometry>

namespace cutpoint::synth {

Intrinsics intrinsicsFor(int width, int height, double focal_per_width, double depth_unit) {
  Intrinsics k;
  k.width = width;
  k.height = height;
  k.fx = k.fy = focal_per_width * width;
  k.cx = (width - 1) * 0.5;
  k.cy = (height - 1) * 0.5;
  k.depth_scale = depth_unit;
  return k;
}

Eigen::Matrix3f cameraRotation(double yaw_deg, double pitch_deg, double roll_deg) {
  // Level camera: x = world x, y (down) = world -z, z (forward) = world y.
  Eigen::Matrix3f level;
  level.col(0) = Eigen::Vector3f(1, 0, 0);
  level.col(1) = Eigen::Vector3f(0, 0, -1);
  level.col(2) = Eigen::Vector3f(0, 1, 0);
  const float yaw = float(degToRad(yaw_deg)), pitch = float(degToRad(pitch_deg)), roll = float(degToRad(roll_deg));
  return Eigen::AngleAxisf(yaw, Eigen::Vector3f::UnitZ()).toRotationMatrix() * level *
         Eigen::AngleAxisf(pitch, Eigen::Vector3f::UnitX()).toRotationMatrix() *
         Eigen::AngleAxisf(roll, Eigen::Vector3f::UnitZ()).toRotationMatrix();
}

Eigen::Vector3f CameraModel::rayDirection(double u, double v) const {
  const Eigen::Vector3f d(float((u - intrinsics.cx) / intrinsics.fx), float((v - intrinsics.cy) / intrinsics.fy), 1.f);
  return (world_from_camera * d).normalized();
}

bool CameraModel::project(const Eigen::Vector3f& world, double& u, double& v) const {
  const Eigen::Vector3f p = toCamera(world);
  if (p.z() <= 1e-4f) return false;
  u = intrinsics.fx * p.x() / p.z() + intrinsics.cx;
  v = intrinsics.fy * p.y() / p.z() + intrinsics.cy;
  return true;
}

void aimCamera(CameraModel& camera, const Eigen::Vector3f& aim, double distance, double u, double v) {
  camera.center = aim - float(distance) * camera.rayDirection(u, v);
}

}  // namespace cutpoint::synth
