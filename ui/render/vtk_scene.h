// The VTK backend: draws a Scene as actors in a vtkRenderer. It does not
// care which render window holds the renderer (an off-screen vtkRenderWindow
// for `cutpoint render`, a vtkGenericOpenGLRenderWindow inside the studio's
// ImGui window), so "populate a renderer", "camera" and "pick" work the same.
//
// Typical use (studio):
//   VtkScene view;                  // once
//   view.attach(renderer);          // renderer already added to its window
//   view.setScene(buildScene(trace, stage, options));   // on every change
//   view.setCamera(presetCamera(spec, view.scene(), aspect));
//   ... window->Render();
//   PickResult r = view.pick(mouse_x, mouse_y);  // pixels in the renderer's viewport, y down
#pragma once
#include <memory>
#include <string>

#include "cutpoint/scene/camera.h"
#include "cutpoint/scene/picking.h"
#include "cutpoint/scene/scene.h"

class vtkRenderer;

namespace cutpoint::scene {

class VtkScene {
 public:
  VtkScene();
  ~VtkScene();
  VtkScene(const VtkScene&) = delete;
  VtkScene& operator=(const VtkScene&) = delete;

  // Adds the scene's props to `renderer`, which must already belong to a
  // render window: markers and text go to overlay renderers on layers 1 and
  // 2 of that window (sharing the renderer's camera and viewport) so they
  // are never hidden by geometry. The window gets at least 3 layers.
  // Detaches from a previous renderer. Do not replace the renderer's active
  // camera afterwards (use setCamera), or the overlays keep the old one.
  void attach(vtkRenderer* renderer);
  void detach();
  vtkRenderer* renderer() const;
  vtkRenderer* overlayRenderer() const;  // layer 1: marker rings, text
  vtkRenderer* markerRenderer() const;   // layer 2: marker cores

  // Replaces every actor with those of `scene` (kept as scene()).
  void setScene(Scene scene);
  const Scene& scene() const;

  // Cheap updates without rebuilding geometry.
  bool setVisible(const std::string& structure, bool visible);  // false: no such structure
  bool setOpacity(const std::string& structure, float opacity);
  void setPointSize(float pixels);  // every Points structure
  void setBackground(const Color& color);

  // The renderer's active camera (shared with the overlay).
  void setCamera(const Camera& camera);
  Camera camera() const;
  // Width / height of the renderer's viewport in pixels (1 before the window has a size).
  double aspect() const;
  int viewportWidth() const;
  int viewportHeight() const;

  // Pick at pixel (px, py) of the renderer's viewport, top-left origin, y down.
  PickResult pick(double px, double py, const PickOptions& options = {}) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Camera <-> vtkCamera of `renderer`. Also resets the clipping range.
void applyCamera(const Camera& camera, vtkRenderer* renderer);
Camera readCamera(vtkRenderer* renderer);

}  // namespace cutpoint::scene
