// The studio's 3D view: the shared scene builder's Scene drawn by the shared
// VTK backend into a vtkGenericOpenGLRenderWindow that lives in the GLFW
// context, whose colour texture the View panel shows with ImGui::Image.
//
// Work per frame stays small: every stage's layer of the current trace is
// built once (when the trace or the build options change) into one scene,
// and a stage step only flips visibility and opacity. The selection and the
// curve-hover highlight are a second, tiny scene on their own renderer, so
// clicking never rebuilds the cloud. VTK renders only when something changed.
#pragma once
#include <Eigen/Core>
#include <memory>
#include <optional>

#include "camera.h"
#include "picking.h"
#include "image.h"
#include "scene_builder.h"
#include "stage.h"
#include "trace.h"

namespace cutpoint::studio {

// What the user chose about layers; cheap to change (no rebuild).
// Defaults are the scene builder's, so the studio and `cutpoint render` look alike.
struct LayerSettings {
  LayerSettings();
  std::array<scene::LayerStyle, scene::kStageCount> layers{};  // multiplies the built opacity
  bool raw_under = true;
  std::array<float, scene::kStageCount> raw_under_opacity{};  // the raw cloud under each stage
  float point_size = 2.f;
  scene::Color background{0.12f, 0.12f, 0.14f};
};

class SceneView {
 public:
  SceneView();
  ~SceneView();
  SceneView(const SceneView&) = delete;
  SceneView& operator=(const SceneView&) = delete;

  // Needs the GLFW context current.
  void init();

  // A new trace (or none): rebuilds every layer on the next render.
  void setTrace(std::shared_ptr<const Trace> trace);
  // Options that change geometry (target filter, direction, DAG colouring).
  void setBuildOptions(const scene::SceneOptions& options);
  const scene::SceneOptions& buildOptions() const { return build_options_; }
  void setStage(scene::Stage stage);
  void setLayers(const LayerSettings& layers);
  void setHighlight(std::optional<scene::PickId> selected, std::optional<scene::PickId> hovered);

  // Renders (if anything changed) at width x height and returns the GL
  // texture holding the picture (rows bottom-up, as GL textures are).
  unsigned render(int width, int height);
  int width() const { return width_; }
  int height() const { return height_; }
  bool hasScene() const { return static_cast<bool>(trace_); }

  scene::Camera camera() const { return camera_; }
  void setCamera(const scene::Camera& camera);
  // "front" (the sensor's view), "side", "top", "target N"; `selection`
  // frames the bounds of the picked element's target.
  void applyPreset(const std::string& name);
  void frameSelection(const scene::PickId& id);
  Eigen::Vector3d up() const;

  scene::PickResult pick(double px, double py) const;
  // View pixel (top-left origin) of a world point, if in front of the camera.
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3f& world) const;
  // The last rendered view, top row first.
  RgbImage readPixels();

  double lastBuildMs() const { return last_build_ms_; }
  double lastRenderMs() const { return last_render_ms_; }

 private:
  void rebuild();
  void applyVisibility();
  void rebuildHighlight();

  struct Vtk;
  std::unique_ptr<Vtk> vtk_;
  std::shared_ptr<const Trace> trace_;
  scene::SceneOptions build_options_;
  LayerSettings layers_;
  scene::Stage stage_ = scene::Stage::Raw;
  std::optional<scene::PickId> selected_, hovered_;
  scene::Camera camera_;
  bool camera_valid_ = false;
  bool scene_dirty_ = true, visibility_dirty_ = true, style_dirty_ = true, highlight_dirty_ = true, render_dirty_ = true;
  int width_ = 0, height_ = 0;
  double last_build_ms_ = 0, last_render_ms_ = 0;
};

}  // namespace cutpoint::studio
