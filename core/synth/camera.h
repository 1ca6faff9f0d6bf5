// The pinhole RGB-D camera: intrinsics for an image size and the pose that
// aims it at the target truss.
#pragma once
#include <Eigen/Core>

#include "cutpoint/synth/random.h"
#include "cutpoint/synth/scene.h"

namespace cutpoint::synth {

Intrinsics intrinsicsFor(int width, int height, double focal_per_width, double depth_unit);

// World-from-camera rotation for a camera looking along world +y (row
// perpendicular), turned by yaw about world z, then pitched about its own x
// axis and rolled about its own optical axis.
Eigen::Matrix3f cameraRotation(double yaw_deg, double pitch_deg, double roll_deg);

// Places the camera `distance` metres from `aim` so that `aim` appears at
// pixel (u, v).
void aimCamera(CameraModel& camera, const Eigen::Vector3f& aim, double distance, double u, double v);

}  // namespace cutpoint::synth
