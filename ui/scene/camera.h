// Cameras as plain data (no VTK): presets computed from a Scene, JSON files,
// and the projection VTK uses, so tests and the picker map world points to
// image pixels exactly as the renderer does.
#pragma once
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "cutpoint/scene/scene.h"

namespace cutpoint::scene {

struct Camera {
  Eigen::Vector3d position{0, 0, 0};
  Eigen::Vector3d focal_point{0, 0, 1};
  Eigen::Vector3d view_up{0, -1, 0};
  double view_angle_deg = 30;  // vertical field of view (VTK's ViewAngle)
  bool parallel = false;
  double parallel_scale = 1;  // half the view height in metres (parallel only)
};

enum class CameraPreset { Front, Side, Top, Target, File };
struct CameraSpec {
  CameraPreset preset = CameraPreset::Front;
  int target = 0;    // Target; -1 = Scene::preferred_target
  std::string file;  // File
};
// "front" | "side" | "top" | "target" | "target N" | "target:N" | a JSON file path.
// Throws InputError("--camera", ...) on a malformed target or a missing file.
CameraSpec parseCameraSpec(const std::string& text);

struct CameraFit {
  double margin = 1.08;        // framed extent grows by this factor
  double view_angle_deg = 30;  // for side / top / target
  double min_front_angle_deg = 10, max_front_angle_deg = 120;
};

// front: at the sensor origin looking at the middle of the cloud's extent
// (about +z), view-up = the capture's up, field of view fitted to the scene.
Camera frontCamera(const Scene& scene, double aspect, const CameraFit& fit = {});
// Width / height of what the front camera frames (its fitted quantile of the
// cloud), for choosing an image size that the cloud fills: a rolled capture
// (up = -x) is portrait. 0 when there is nothing to frame.
double framedAspect(const Scene& scene);
// side: from the right of the view (the in-image horizontal), view-up = up.
Camera sideCamera(const Scene& scene, double aspect, const CameraFit& fit = {});
// top: from above (along up) looking down, the sensor at the image bottom.
Camera topCamera(const Scene& scene, double aspect, const CameraFit& fit = {});
// target N: the sensor's viewing direction, framing Scene::target_bounds[N].
// Throws InputError("--camera", ...) if there is no such target.
Camera targetCamera(const Scene& scene, int target, double aspect, const CameraFit& fit = {});
// Looks along `direction` at the middle of `points` from just far enough to
// see every one (tighter than their bounding box when it is deep).
Camera framePoints(const std::vector<Eigen::Vector3f>& points, const Eigen::Vector3d& direction,
                   const Eigen::Vector3d& view_up, double aspect, const CameraFit& fit = {});
// Looks along `direction` at `bounds` from far enough to see all of it.
Camera frameBounds(const Bounds& bounds, const Eigen::Vector3d& direction, const Eigen::Vector3d& view_up,
                   double aspect, const CameraFit& fit = {});
Camera presetCamera(const CameraSpec& spec, const Scene& scene, double aspect, const CameraFit& fit = {});

// {"position":[..], "focal_point":[..], "view_up":[..], "view_angle":30,
//  "parallel":false, "parallel_scale":1}
Camera loadCamera(const std::string& file);                      // throws InputError
void saveCamera(const Camera& camera, const std::string& file);  // atomic
std::string cameraToJson(const Camera& camera);
Camera cameraFromJson(const std::string& text, const std::string& origin);

// Image pixel coordinates: x to the right, y DOWN from the top-left corner of a
// width x height image (PNG rows), continuous (pixel (i,j) covers [i,i+1)x[j,j+1)).
struct Projection {
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  double depth = 0;  // distance along the viewing direction
};
std::optional<Projection> projectToPixel(const Camera& camera, const Eigen::Vector3d& world, int width, int height);
// The viewing ray through an image pixel (origin, unit direction).
void pixelRay(const Camera& camera, double px, double py, int width, int height, Eigen::Vector3d* origin,
              Eigen::Vector3d* direction);

// Orthonormal camera frame: right, true up, forward (towards the focal point).
void cameraFrame(const Camera& camera, Eigen::Vector3d* right, Eigen::Vector3d* up, Eigen::Vector3d* forward);

}  // namespace cutpoint::scene
