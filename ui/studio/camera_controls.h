// Mouse-driven camera moves on the plain-data scene::Camera: a turntable
// orbit about the capture's up (so gravity stays down on screen), panning in
// the view plane by pixels, and dolly towards the focal point.
#pragma once
#include <Eigen/Core>

#include "cutpoint/scene/camera.h"

namespace cutpoint::studio {

struct CameraControlSettings {
  double orbit_deg_per_px = 0.4;
  double zoom_per_wheel_step = 1.15;  // distance factor per wheel notch
  double min_distance = 1e-3;         // metres from the focal point
  double max_elevation_deg = 89.0;    // the orbit never flips over the up axis
};

// Azimuth about `up` by `yaw_deg`, elevation about the camera's right axis by
// `pitch_deg` (clamped so the view never crosses the up axis).
void orbitCamera(scene::Camera& camera, const Eigen::Vector3d& up, double yaw_deg, double pitch_deg,
                 const CameraControlSettings& settings = {});
// Moves position and focal point so the scene follows the cursor: dx, dy in
// pixels (x right, y down) of a view `viewport_height` pixels tall.
void panCamera(scene::Camera& camera, double dx, double dy, int viewport_height);
// factor < 1 moves closer. Parallel cameras scale instead.
void dollyCamera(scene::Camera& camera, double factor, const CameraControlSettings& settings = {});

}  // namespace cutpoint::studio
