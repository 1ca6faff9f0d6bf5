// A Scene as a true vector SVG: every element projected with the same
// camera as the renderer (camera.h) and painted back to front, cube faces
// and discs flat-shaded with the renderer's headlight model. VTK's GL2PS path
// would put the 3D geometry into an embedded raster, which Debian's gl2ps
// cannot do for SVG; this writer needs no GL at all.
#pragma once
#include <string>

#include "cutpoint/scene/camera.h"
#include "cutpoint/scene/scene.h"

namespace cutpoint::scene {

struct SvgOptions {
  double ambient = 0.3;  // as the VTK backend's mesh lighting
  std::string font_family = "DejaVu Sans";
  double caption_font_px = 18;
};

std::string sceneToSvg(const Scene& scene, const Camera& camera, int width, int height, const SvgOptions& options = {});

}  // namespace cutpoint::scene
