// Picking on the Scene itself (no GL): the ray through a pixel against the
// visible, pickable structures, so a click maps to a PickId the same way in
// the studio, in tests and for any render window.
#pragma once
#include <string>

#include "cutpoint/scene/camera.h"
#include "cutpoint/scene/scene.h"

namespace cutpoint::scene {

struct PickResult {
  PickId id;                  // kind None when nothing was hit
  std::string structure;      // name of the structure hit
  int element = -1;           // element index in that structure
  double depth = 0;           // along the viewing direction
  double pixel_distance = 0;  // from the cursor to the element's projection
  bool hit() const { return element >= 0; }
};

struct PickOptions {
  double tolerance_px = 6;  // Points, Markers, Lines and Text are hit within this
};

// px, py: image pixel coordinates (top-left origin, y down) in a width x height
// view. Cubes, Spheres and Discs are hit by the ray; Points, Markers, Lines and
// Text within tolerance of their projection. Among hits the highest
// pick_priority wins, then the nearest to the camera, then the nearest to the
// cursor.
PickResult pickScene(const Scene& scene, const Camera& camera, int width, int height, double px, double py,
                     const PickOptions& options = {});

}  // namespace cutpoint::scene
