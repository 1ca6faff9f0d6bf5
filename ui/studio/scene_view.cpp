#include "scene_view.h"

#define GL_GLEXT_PROTOTYPES
#include <GL/gl.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkNew.h>
#include <vtkOpenGLFramebufferObject.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkTextureObject.h>

#include <chrono>
#include <map>

#include "vtk_scene.h"

namespace cutpoint::studio {
using scene::PickId;
using scene::Stage;

namespace {
// Layers of the render window: 0 the scene, 1 the backend's overlay
// (markers, text), 2 our selection highlight, drawn last so it is never hidden.
constexpr int kHighlightLayer = 2;
constexpr int kLayerCount = 3;
const scene::Color kHoverColor = scene::rgb8(0, 230, 255);

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

LayerSettings::LayerSettings() {
  const scene::SceneOptions defaults;
  raw_under = defaults.raw_under;
  raw_under_opacity = defaults.raw_under_opacity;
  point_size = defaults.point_size;
}

struct SceneView::Vtk {
  vtkSmartPointer<vtkGenericOpenGLRenderWindow> window;
  vtkSmartPointer<vtkRenderer> renderer, highlight_renderer;
  scene::VtkScene main, highlight;
  bool context_ready = false;
  struct Base {
    bool visible;
    float opacity;
    Stage layer;
  };
  std::map<std::string, Base> base;  // each structure as built
};

SceneView::SceneView() : vtk_(std::make_unique<Vtk>()) {}
SceneView::~SceneView() {
  if (vtk_ && vtk_->window && vtk_->context_ready) {
    vtk_->main.detach();
    vtk_->highlight.detach();
    vtk_->window->Finalize();
  }
}

void SceneView::init() {
  Vtk& v = *vtk_;
  v.window = vtkSmartPointer<vtkGenericOpenGLRenderWindow>::New();
  // The GLFW context is ours and always current on this thread.
  vtkNew<vtkCallbackCommand> is_current;
  is_current->SetCallback([](vtkObject*, unsigned long, void*, void* data) { *static_cast<bool*>(data) = true; });
  v.window->AddObserver(vtkCommand::WindowIsCurrentEvent, is_current);
  v.window->SetOffScreenRendering(true);
  v.window->SetFrameBlitModeToNoBlit();  // the View panel shows the texture itself
  v.window->SwapBuffersOn();             // Frame() resolves into the display framebuffer
  v.window->SetMultiSamples(0);          // MSAA is costly on a software rasteriser
  v.window->SetNumberOfLayers(kLayerCount);
  v.window->SetSize(64, 64);

  v.renderer = vtkSmartPointer<vtkRenderer>::New();
  v.renderer->SetBackgroundAlpha(1.0);  // the texture is shown opaque
  v.window->AddRenderer(v.renderer);
  v.highlight_renderer = vtkSmartPointer<vtkRenderer>::New();
  v.highlight_renderer->SetLayer(kHighlightLayer);
  v.highlight_renderer->InteractiveOff();
  v.highlight_renderer->SetActiveCamera(v.renderer->GetActiveCamera());
  v.window->AddRenderer(v.highlight_renderer);
  v.main.attach(v.renderer);
  v.highlight.attach(v.highlight_renderer);
  if (v.window->GetNumberOfLayers() < kLayerCount) v.window->SetNumberOfLayers(kLayerCount);
}

void SceneView::setTrace(std::shared_ptr<const Trace> trace) {
  const bool first = !trace_;
  trace_ = std::move(trace);
  scene_dirty_ = highlight_dirty_ = render_dirty_ = true;
  if (first) camera_valid_ = false;  // later traces of the same capture keep the view
}

void SceneView::setBuildOptions(const scene::SceneOptions& options) {
  build_options_ = options;
  scene_dirty_ = highlight_dirty_ = render_dirty_ = true;
}

void SceneView::setStage(Stage stage) {
  if (stage == stage_) return;
  stage_ = stage;
  visibility_dirty_ = render_dirty_ = true;
}

void SceneView::setLayers(const LayerSettings& layers) {
  layers_ = layers;
  visibility_dirty_ = style_dirty_ = render_dirty_ = true;
}

void SceneView::setHighlight(std::optional<PickId> selected, std::optional<PickId> hovered) {
  if (selected == selected_ && hovered == hovered_) return;
  selected_ = selected;
  hovered_ = hovered;
  highlight_dirty_ = render_dirty_ = true;
}

void SceneView::rebuild() {
  const auto t0 = std::chrono::steady_clock::now();
  scene::Scene combined;
  vtk_->base.clear();
  if (trace_) {
    scene::SceneOptions options = build_options_;
    options.caption = false;  // the View panel names the stage itself
    options.selected.reset();
    options.point_size = layers_.point_size;
    options.background = layers_.background;
    // Every layer's structures, once; visibility picks the stage's.
    combined = scene::buildScene(*trace_, Stage::Raw, options);
    for (Stage stage : scene::kAllStages)
      if (stage != Stage::Raw) scene::appendLayer(combined, *trace_, stage, options);
    for (const scene::Structure& s : combined.structures) vtk_->base[s.name] = {s.visible, s.opacity, s.layer};
  }
  combined.background = layers_.background;
  vtk_->main.setScene(std::move(combined));
  scene_dirty_ = false;
  visibility_dirty_ = true;
  last_build_ms_ = msSince(t0);
}

void SceneView::applyVisibility() {
  const int stage = scene::stageIndex(stage_);
  const scene::LayerStyle& style = layers_.layers[stage];
  for (const auto& [name, base] : vtk_->base) {
    bool visible = false;
    float opacity = base.opacity;
    if (base.layer == stage_) {
      visible = base.visible && style.visible;
      opacity = base.opacity * style.opacity;
    } else if (name == "raw") {
      // The svm stage's labelled points are the cloud itself.
      const bool svm_points = stage_ == Stage::Svm && !build_options_.svm_as_voxels;
      visible = layers_.raw_under && !svm_points && base.visible;
      opacity = layers_.raw_under_opacity[stage];
    }
    vtk_->main.setVisible(name, visible);
    if (visible) vtk_->main.setOpacity(name, opacity);
  }
  visibility_dirty_ = false;
}

void SceneView::rebuildHighlight() {
  scene::Scene highlight;
  if (trace_) {
    scene::SceneOptions options = build_options_;
    options.point_size = layers_.point_size;
    if (hovered_ && hovered_->valid() && hovered_ != selected_) {
      scene::Scene hover;
      scene::appendSelection(hover, *trace_, *hovered_, options);
      for (scene::Structure& s : hover.structures) {
        s.name = "hover_" + s.name;
        s.colors.clear();
        s.color = kHoverColor;
        s.pickable = false;
        highlight.add(std::move(s));
      }
    }
    if (selected_ && selected_->valid()) scene::appendSelection(highlight, *trace_, *selected_, options);
    for (scene::Structure& s : highlight.structures) s.pickable = false;
  }
  vtk_->highlight.setScene(std::move(highlight));
  highlight_dirty_ = false;
}

unsigned SceneView::render(int width, int height) {
  Vtk& v = *vtk_;
  width = std::max(width, 1);
  height = std::max(height, 1);
  if (!v.context_ready) {
    v.window->InitializeFromCurrentContext();
    v.context_ready = true;
  }
  if (width != width_ || height != height_) {
    width_ = width;
    height_ = height;
    v.window->SetSize(width, height);
    render_dirty_ = true;
  }
  if (scene_dirty_) rebuild();
  if (visibility_dirty_) applyVisibility();
  if (style_dirty_) {
    v.main.setPointSize(layers_.point_size);
    v.highlight.setPointSize(layers_.point_size);
    v.main.setBackground(layers_.background);
    style_dirty_ = false;
  }
  if (highlight_dirty_) rebuildHighlight();
  if (!camera_valid_ && trace_) {
    camera_ = scene::frontCamera(v.main.scene(), static_cast<double>(width_) / height_);
    camera_valid_ = true;
  }
  if (render_dirty_) {
    const auto t0 = std::chrono::steady_clock::now();
    v.main.setCamera(camera_);
    v.window->Render();
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    render_dirty_ = false;
    last_render_ms_ = msSince(t0);
  }
  vtkOpenGLFramebufferObject* fbo = v.window->GetDisplayFramebuffer();
  vtkTextureObject* texture = fbo ? fbo->GetColorAttachmentAsTextureObject(0) : nullptr;
  return texture ? texture->GetHandle() : 0;
}

void SceneView::setCamera(const scene::Camera& camera) {
  camera_ = camera;
  camera_valid_ = true;
  render_dirty_ = true;
}

Eigen::Vector3d SceneView::up() const {
  return trace_ ? trace_->up.cast<double>() : Eigen::Vector3d(0, -1, 0);
}

void SceneView::applyPreset(const std::string& name) {
  if (!trace_) return;
  const double aspect = width_ > 0 && height_ > 0 ? static_cast<double>(width_) / height_ : 1.0;
  if (name == "reset") {
    camera_valid_ = false;
    render_dirty_ = true;
    return;
  }
  setCamera(scene::presetCamera(scene::parseCameraSpec(name), vtk_->main.scene(), aspect));
}

void SceneView::frameSelection(const PickId& id) {
  if (!trace_ || id.target < 0 || id.target >= static_cast<int>(vtk_->main.scene().target_bounds.size())) return;
  const double aspect = width_ > 0 && height_ > 0 ? static_cast<double>(width_) / height_ : 1.0;
  // Keep the current viewing direction; only move to the target's bounds.
  Eigen::Vector3d right, up, forward;
  scene::cameraFrame(camera_, &right, &up, &forward);
  scene::Camera framed =
      scene::frameBounds(vtk_->main.scene().target_bounds[id.target], forward, up, aspect);
  framed.view_angle_deg = camera_.view_angle_deg;
  setCamera(framed);
}

scene::PickResult SceneView::pick(double px, double py) const {
  if (!trace_ || width_ <= 0 || height_ <= 0) return {};
  return scene::pickScene(vtk_->main.scene(), camera_, width_, height_, px, py);
}

std::optional<Eigen::Vector2d> SceneView::project(const Eigen::Vector3f& world) const {
  if (width_ <= 0 || height_ <= 0) return std::nullopt;
  const auto p = scene::projectToPixel(camera_, world.cast<double>(), width_, height_);
  if (!p) return std::nullopt;
  return p->pixel;
}

RgbImage SceneView::readPixels() {
  RgbImage image;
  vtkOpenGLFramebufferObject* fbo = vtk_->window ? vtk_->window->GetDisplayFramebuffer() : nullptr;
  if (!fbo || width_ <= 0 || height_ <= 0) return image;
  std::vector<std::uint8_t> rgba(static_cast<std::size_t>(width_) * height_ * 4);
  fbo->Bind(GL_READ_FRAMEBUFFER);
  fbo->ActivateReadBuffer(0);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width_, height_, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
  fbo->UnBind(GL_READ_FRAMEBUFFER);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  return fromGlRgba(width_, height_, rgba);
}

}  // namespace cutpoint::studio
