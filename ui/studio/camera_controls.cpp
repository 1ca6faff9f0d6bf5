#include "cutpoint/studio/camera_controls.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace cutpoint::studio {
namespace {
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
}

void orbitCamera(scene::Camera& camera, const Eigen::Vector3d& up_in, double yaw_deg, double pitch_deg,
                 const CameraControlSettings& settings) {
  const Eigen::Vector3d up = up_in.norm() > 0 ? up_in.normalized() : Eigen::Vector3d(0, -1, 0);
  Eigen::Vector3d offset = camera.position - camera.focal_point;
  const double distance = offset.norm();
  if (distance <= 0) return;
  // Yaw about the world up through the focal point.
  offset = Eigen::AngleAxisd(-yaw_deg * kDegToRad, up) * offset;
  // Pitch about the camera's right axis, clamped away from the poles.
  const double current = std::asin(std::clamp(offset.normalized().dot(up), -1.0, 1.0)) / kDegToRad;
  const double target = std::clamp(current + pitch_deg, -settings.max_elevation_deg, settings.max_elevation_deg);
  Eigen::Vector3d right = up.cross(offset);
  if (right.norm() < 1e-12) right = camera.view_up.cross(offset);
  if (right.norm() > 1e-12) offset = Eigen::AngleAxisd((target - current) * kDegToRad, right.normalized()) * offset;
  camera.position = camera.focal_point + offset;
  // Keep the up vector the capture's up, made perpendicular to the view.
  const Eigen::Vector3d forward = -offset.normalized();
  Eigen::Vector3d view_up = up - up.dot(forward) * forward;
  if (view_up.norm() > 1e-9) camera.view_up = view_up.normalized();
}

void panCamera(scene::Camera& camera, double dx, double dy, int viewport_height) {
  if (viewport_height <= 0) return;
  Eigen::Vector3d right, up, forward;
  scene::cameraFrame(camera, &right, &up, &forward);
  const double distance = (camera.focal_point - camera.position).norm();
  const double view_height = camera.parallel ? 2.0 * camera.parallel_scale
                                             : 2.0 * distance * std::tan(0.5 * camera.view_angle_deg * kDegToRad);
  const double metres_per_px = view_height / viewport_height;
  // Dragging right moves the scene right, so the camera goes left.
  const Eigen::Vector3d shift = (-dx * right + dy * up) * metres_per_px;
  camera.position += shift;
  camera.focal_point += shift;
}

void dollyCamera(scene::Camera& camera, double factor, const CameraControlSettings& settings) {
  if (!(factor > 0)) return;
  if (camera.parallel) {
    camera.parallel_scale = std::max(settings.min_distance, camera.parallel_scale * factor);
    return;
  }
  const Eigen::Vector3d offset = camera.position - camera.focal_point;
  const double distance = std::max(settings.min_distance, offset.norm() * factor);
  camera.position = camera.focal_point + offset.normalized() * distance;
}

}  // namespace cutpoint::studio
