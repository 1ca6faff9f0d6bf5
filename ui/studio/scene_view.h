// The studio's 3D view: the shared scene builder's Scene drawn by the shared
// VTK backend into a vtkGenericOpenGLRenderWindow that lives in the GLFW
// context, whose colour texture the View panel shows with ImGui::Image.
//
// Work per frame stays small:
// - each stage's layer is built once per trace, into its own VtkScene on the
//   one renderer (the raw cloud's is the base under every stage): a stage
//   step only flips visibility; stages not shown yet are built lazily, or
//   ahead of time in idle frames (prefetch()).
// - the selection and the curve-hover highlight are a tiny scene on a
//   renderer of their own, so clicking never rebuilds the cloud.
// - VTK renders only when something changed; while the camera moves, big
//   point and cube sets are drawn thinned out (a level of detail), and the
//   full picture follows on the first frame after the motion stops.
#pragma once
#include <Eigen/Core>
#include <array>
#include <memory>
#include <optional>
#include <vector>

#include "cutpoint/pipeline/trace.h"
#include "cutpoint/scene/camera.h"
#include "cutpoint/scene/picking.h"
#include "cutpoint/scene/scene_builder.h"
#include "cutpoint/scene/stage.h"
#include "cutpoint/studio/image.h"

namespace cutpoint::studio {

// Defaults are the scene builder's, so the studio and `cutpoint render` look alike.
struct LayerSettings {
  LayerSettings();
  std::array<scene::LayerStyle, scene::kStageCount> layers{};  // multiplies the built opacity
  bool raw_under = true;
  std::array<float, scene::kStageCount> raw_under_opacity{};  // the raw cloud under each stage
  float point_size = 2.f;
  scene::Color background{0.12f, 0.12f, 0.14f};
};

struct LevelOfDetail {
  int max_points = 30000;  // Points structures above this are thinned while the camera moves
  int max_cubes = 1000;    // likewise Cubes (12 triangles each)
  int max_spheres = 200;   // and sphere glyphs (hundreds of triangles each)
};

class SceneView {
 public:
  SceneView();
  ~SceneView();
  SceneView(const SceneView&) = delete;
  SceneView& operator=(const SceneView&) = delete;

  // Needs the GLFW context current.
  void init();

  // A new trace (or none): every layer is rebuilt when next shown.
  void setTrace(std::shared_ptr<const Trace> trace);
  // Options that change geometry (target filter, direction, DAG colouring).
  void setBuildOptions(const scene::SceneOptions& options);
  const scene::SceneOptions& buildOptions() const { return build_options_; }
  void setStage(scene::Stage stage);
  void setLayers(const LayerSettings& layers);
  void setHighlight(std::optional<scene::PickId> selected, std::optional<scene::PickId> hovered);
  void setLevelOfDetail(const LevelOfDetail& lod) { lod_ = lod; }

  // Renders (if anything changed) at width x height and returns the GL
  // texture holding the picture (rows bottom-up, as GL textures are).
  unsigned render(int width, int height);
  // Builds one stage layer not built yet; false when all are. For idle frames.
  bool prefetch();
  int width() const { return width_; }
  int height() const { return height_; }
  bool hasScene() const { return static_cast<bool>(trace_); }

  scene::Camera camera() const { return camera_; }
  // `moving`: part of a continuous motion (drag, wheel, orbit), drawn with
  // the level of detail.
  void setCamera(const scene::Camera& camera, bool moving = false);
  // "front" (the sensor's view), "side", "top", "target N", "reset".
  void applyPreset(const std::string& name);
  // Frames the target of a picked element, keeping the viewing direction.
  void frameSelection(const scene::PickId& id);
  Eigen::Vector3d up() const;

  scene::PickResult pick(double px, double py) const;
  // View pixel (top-left origin) of a world point, if in front of the camera.
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3f& world) const;
  // The last rendered view, top row first.
  RgbImage readPixels();

  double lastBuildMs() const { return last_build_ms_; }
  double lastRenderMs() const { return last_render_ms_; }
  bool lastRenderThinned() const { return last_thinned_; }
  // "name kind elements visible" per structure of the stage's layer (scripts).
  std::string describeStage(scene::Stage stage) const;
  // Nothing to draw or build until something changes.
  bool settled() const;
  // VTK render times (ms) since the last reset, for the frame-time report.
  const std::vector<double>& renderTimes() const { return render_times_; }
  void resetRenderTimes() { render_times_.clear(); }

 private:
  struct Vtk;
  void buildStage(int stage);
  void applyVisibility(bool thinned);
  void rebuildHighlight();
  double aspect() const;
  // The raw stage with everything visible, for camera presets (rebuilt
  // lazily after a re-run, which keeps the raw layer's actors).
  const scene::Scene& framing();

  std::unique_ptr<Vtk> vtk_;
  std::shared_ptr<const Trace> trace_;
  scene::SceneOptions build_options_;
  LayerSettings layers_;
  LevelOfDetail lod_;
  scene::Stage stage_ = scene::Stage::Raw;
  std::optional<scene::PickId> selected_, hovered_;
  scene::Camera camera_;
  bool camera_valid_ = false;
  bool moving_ = false, last_thinned_ = false, framing_stale_ = true;
  bool visibility_dirty_ = true, style_dirty_ = true, highlight_dirty_ = true, render_dirty_ = true;
  int width_ = 0, height_ = 0;
  double last_build_ms_ = 0, last_render_ms_ = 0;
  std::vector<double> render_times_;
};

}  // namespace cutpoint::studio
