#include "cutpoint/studio/scene_view.h"

#define GL_GLEXT_PROTOTYPES
#include <GL/gl.h>
#include <vtkCallbackCommand.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkNew.h>
#include <vtkOpenGLFramebufferObject.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkTextureObject.h>

#include <chrono>

#include "cutpoint/render/vtk_scene.h"

namespace cutpoint::studio {
using scene::PickId;
using scene::Stage;

namespace {
// Layers of the render window: 0 the scene, 1 the backend's overlays
// (markers, text), 2 our selection highlight, drawn last so it is never hidden.
constexpr int kHighlightLayer = 2;
constexpr int kLayerCount = 3;
constexpr std::size_t kMaxRenderSamples = 100000;
constexpr int kRaw = 0;
const scene::Color kHoverColor = scene::rgb8(0, 230, 255);
const char* const kLodSuffix = "@lod";

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// Every k-th element of a big structure: drawn instead of it while the camera moves.
scene::Structure thinned(const scene::Structure& s, int max_elements) {
  const int n = s.elementCount();
  const int stride = (n + max_elements - 1) / max_elements;
  scene::Structure t = s;
  t.name = s.name + kLodSuffix;
  auto keep = [&](auto& v) {
    if (v.empty()) return;
    std::size_t out = 0;
    for (std::size_t i = 0; i < v.size(); i += stride) v[out++] = v[i];
    v.resize(out);
  };
  keep(t.positions);
  keep(t.colors);
  keep(t.sizes);
  keep(t.picks);
  keep(t.normals);
  keep(t.texts);
  return t;
}
}  // namespace

LayerSettings::LayerSettings() {
  const scene::SceneOptions defaults;
  raw_under = defaults.raw_under;
  raw_under_opacity = defaults.raw_under_opacity;
  point_size = defaults.point_size;
}

struct SceneView::Vtk {
  struct Entry {
    std::string name;
    bool visible;     // as built
    float opacity;    // as built
    std::string lod;  // name of its thinned twin, if any
    bool is_lod;
  };
  struct StageLayer {
    std::unique_ptr<scene::VtkScene> vtk;
    bool built = false;
    std::vector<Entry> entries;
  };
  vtkSmartPointer<vtkGenericOpenGLRenderWindow> window;
  vtkSmartPointer<vtkRenderer> renderer, highlight_renderer;
  std::array<StageLayer, scene::kStageCount> stages;
  scene::VtkScene highlight;
  scene::Scene framing;  // the raw stage, everything visible: camera presets fit it
  bool context_ready = false;
};

SceneView::SceneView() : vtk_(std::make_unique<Vtk>()) {}
SceneView::~SceneView() {
  if (!vtk_ || !vtk_->window) return;
  for (auto& layer : vtk_->stages)
    if (layer.vtk) layer.vtk->detach();
  vtk_->highlight.detach();
  if (vtk_->context_ready) vtk_->window->Finalize();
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
  for (auto& layer : v.stages) {
    layer.vtk = std::make_unique<scene::VtkScene>();
    layer.vtk->attach(v.renderer);  // every stage's props share the renderer and its depth buffer
  }
  v.highlight.attach(v.highlight_renderer);
  if (v.window->GetNumberOfLayers() < kLayerCount) v.window->SetNumberOfLayers(kLayerCount);
}

void SceneView::setTrace(std::shared_ptr<const Trace> trace) {
  const bool first = !trace_;
  // A re-run of the same capture keeps the raw cloud's layer: it depends on
  // the cloud alone (point indices are its pick ids), and it is the biggest.
  const bool same_cloud = trace_ && trace && trace_->cloud == trace->cloud;
  trace_ = std::move(trace);
  for (int i = 0; i < scene::kStageCount; ++i) {
    Vtk::StageLayer& layer = vtk_->stages[i];
    if (i == kRaw && same_cloud && layer.built) continue;
    layer.built = false;
    layer.entries.clear();
    if (layer.vtk) layer.vtk->setScene({});
  }
  framing_stale_ = true;  // its target bounds are the trace's
  visibility_dirty_ = highlight_dirty_ = render_dirty_ = true;
  moving_ = true;                               // a new trace shows thinned first, in full on the next frame
  if (first || !trace_) camera_valid_ = false;  // a re-run of the same capture keeps the view
}

void SceneView::setBuildOptions(const scene::SceneOptions& options) {
  build_options_ = options;
  setTrace(trace_);
}

void SceneView::setStage(Stage stage) {
  if (stage == stage_) return;
  stage_ = stage;
  // The first frame of a new stage is drawn thinned, so the step shows at once.
  moving_ = true;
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

void SceneView::buildStage(int stage) {
  const auto t0 = std::chrono::steady_clock::now();
  Vtk::StageLayer& layer = vtk_->stages[stage];
  scene::SceneOptions options = build_options_;
  options.caption = false;  // the View panel names the stage itself
  options.selected.reset();
  options.point_size = layers_.point_size;
  options.background = layers_.background;
  scene::Scene built;
  if (stage == kRaw) {
    built = scene::buildScene(*trace_, Stage::Raw, options);
    vtk_->framing = built;
    framing_stale_ = false;
  } else {
    built.up = trace_->up;
    built.background = layers_.background;
    scene::appendLayer(built, *trace_, scene::kAllStages[stage], options);
  }
  layer.entries.clear();
  std::vector<scene::Structure> twins;
  for (scene::Structure& s : built.structures) {
    const int n = s.elementCount();
    const int limit = s.kind == scene::StructureKind::Points    ? lod_.max_points
                      : s.kind == scene::StructureKind::Cubes   ? lod_.max_cubes
                      : s.kind == scene::StructureKind::Spheres ? lod_.max_spheres
                                                                : 0;
    Vtk::Entry entry{s.name, s.visible, s.opacity, "", false};
    if (limit > 0 && n > limit) {
      twins.push_back(thinned(s, limit));
      entry.lod = twins.back().name;
      layer.entries.push_back({entry.lod, s.visible, s.opacity, "", true});
    }
    layer.entries.push_back(entry);
    s.visible = false;  // applyVisibility decides
  }
  for (scene::Structure& t : twins) {
    t.visible = false;
    built.add(std::move(t));
  }
  layer.vtk->setScene(std::move(built));
  layer.built = true;
  visibility_dirty_ = true;
  last_build_ms_ = msSince(t0);
}

bool SceneView::prefetch() {
  if (!trace_ || !vtk_->context_ready) return false;
  const int current = scene::stageIndex(stage_);
  for (int k = 1; k < scene::kStageCount; ++k) {
    const int s = (current + k) % scene::kStageCount;
    if (!vtk_->stages[s].built) {
      buildStage(s);
      return true;
    }
  }
  return false;
}

std::string SceneView::describeStage(Stage stage) const {
  const Vtk::StageLayer& layer = vtk_->stages[scene::stageIndex(stage)];
  if (!layer.built) return "(not built)\n";
  std::string out;
  for (const scene::Structure& s : layer.vtk->scene().structures)
    out += "  " + s.name + " " + scene::structureKindName(s.kind) + " " + std::to_string(s.elementCount()) +
           (s.visible ? " visible" : "") + "\n";
  return out;
}

bool SceneView::settled() const {
  if (render_dirty_ || moving_ || visibility_dirty_ || highlight_dirty_) return false;
  if (!trace_) return true;
  for (const auto& layer : vtk_->stages)
    if (!layer.built) return false;
  return true;
}

void SceneView::applyVisibility(bool thin) {
  const int current = scene::stageIndex(stage_);
  const scene::LayerStyle& style = layers_.layers[current];
  // The svm stage's labelled points are the cloud itself.
  const bool svm_points = stage_ == Stage::Svm && !build_options_.svm_as_voxels;
  for (int i = 0; i < scene::kStageCount; ++i) {
    Vtk::StageLayer& layer = vtk_->stages[i];
    if (vtkRenderer* overlay = layer.vtk->overlayRenderer()) overlay->SetDraw(i == current);
    if (!layer.built) continue;
    for (const Vtk::Entry& e : layer.entries) {
      bool visible = false;
      float opacity = e.opacity;
      if (i == current) {
        visible = e.visible && style.visible;
        opacity = e.opacity * style.opacity;
      } else if (i == kRaw) {
        visible = layers_.raw_under && !svm_points && e.visible;
        opacity = layers_.raw_under_opacity[current];
      }
      if (e.is_lod)
        visible = visible && thin;
      else if (!e.lod.empty())
        visible = visible && !thin;
      layer.vtk->setVisible(e.name, visible);
      if (visible) layer.vtk->setOpacity(e.name, opacity);
    }
  }
  visibility_dirty_ = false;
}

void SceneView::rebuildHighlight() {
  scene::Scene highlight;
  highlight.background = layers_.background;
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
        highlight.add(std::move(s));
      }
    }
    if (selected_ && selected_->valid()) scene::appendSelection(highlight, *trace_, *selected_, options);
    for (scene::Structure& s : highlight.structures) s.pickable = false;
  }
  vtk_->highlight.setScene(std::move(highlight));
  highlight_dirty_ = false;
}

const scene::Scene& SceneView::framing() {
  if (trace_ && (framing_stale_ || !vtk_->stages[kRaw].built)) {
    if (!vtk_->stages[kRaw].built) {
      buildStage(kRaw);
    } else {
      scene::SceneOptions options = build_options_;
      options.caption = false;
      options.selected.reset();
      vtk_->framing = scene::buildScene(*trace_, Stage::Raw, options);
      framing_stale_ = false;
    }
  }
  return vtk_->framing;
}

double SceneView::aspect() const { return width_ > 0 && height_ > 0 ? static_cast<double>(width_) / height_ : 1.0; }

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
  if (trace_) {
    const int current = scene::stageIndex(stage_);
    if (!v.stages[kRaw].built) buildStage(kRaw);
    if (!v.stages[current].built) buildStage(current);
  }
  const bool thin = moving_;
  if (thin != last_thinned_) visibility_dirty_ = true;
  if (visibility_dirty_) applyVisibility(thin);
  if (style_dirty_) {
    for (auto& layer : v.stages) {
      layer.vtk->setPointSize(layers_.point_size);
      layer.vtk->setBackground(layers_.background);
    }
    v.highlight.setPointSize(layers_.point_size);
    style_dirty_ = false;
  }
  if (highlight_dirty_) rebuildHighlight();
  if (!camera_valid_ && trace_) {
    camera_ = scene::frontCamera(framing(), aspect());
    camera_valid_ = true;
    render_dirty_ = true;
  }
  if (render_dirty_) {
    const auto t0 = std::chrono::steady_clock::now();
    scene::applyCamera(camera_, v.renderer);
    v.window->Render();
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    render_dirty_ = false;
    last_thinned_ = thin;
    last_render_ms_ = msSince(t0);
    if (render_times_.size() < kMaxRenderSamples) render_times_.push_back(last_render_ms_);
  }
  if (moving_) {
    // The full picture follows as soon as a frame passes without motion.
    moving_ = false;
    render_dirty_ = true;
  }
  vtkOpenGLFramebufferObject* fbo = v.window->GetDisplayFramebuffer();
  vtkTextureObject* texture = fbo ? fbo->GetColorAttachmentAsTextureObject(0) : nullptr;
  return texture ? texture->GetHandle() : 0;
}

void SceneView::setCamera(const scene::Camera& camera, bool moving) {
  camera_ = camera;
  camera_valid_ = true;
  render_dirty_ = true;
  if (moving) moving_ = true;
}

Eigen::Vector3d SceneView::up() const { return trace_ ? trace_->up.cast<double>() : Eigen::Vector3d(0, -1, 0); }

void SceneView::applyPreset(const std::string& name) {
  if (!trace_) return;
  if (name == "reset") {
    camera_valid_ = false;
    render_dirty_ = true;
    return;
  }
  setCamera(scene::presetCamera(scene::parseCameraSpec(name), framing(), aspect()));
}

void SceneView::frameSelection(const PickId& id) {
  if (!trace_) return;
  const auto& bounds = framing().target_bounds;
  if (id.target < 0 || id.target >= static_cast<int>(bounds.size()) || !bounds[id.target].valid()) return;
  // Keep the current viewing direction; only move to the target's bounds.
  Eigen::Vector3d right, up, forward;
  scene::cameraFrame(camera_, &right, &up, &forward);
  scene::Camera framed = scene::frameBounds(bounds[id.target], forward, up, aspect());
  setCamera(framed);
}

scene::PickResult SceneView::pick(double px, double py) const {
  scene::PickResult best;
  if (!trace_ || width_ <= 0 || height_ <= 0) return best;
  int best_priority = 0;
  const int current = scene::stageIndex(stage_);
  const std::vector<int> searched = current == kRaw ? std::vector<int>{kRaw} : std::vector<int>{current, kRaw};
  for (int i : searched) {
    const Vtk::StageLayer& layer = vtk_->stages[i];
    if (!layer.built) continue;
    const scene::Scene& s = layer.vtk->scene();
    const scene::PickResult r = scene::pickScene(s, camera_, width_, height_, px, py);
    if (!r.hit()) continue;
    const scene::Structure* hit = s.find(r.structure);
    const int priority = hit ? hit->pick_priority : 0;
    if (!best.hit() || priority > best_priority || (priority == best_priority && r.depth < best.depth)) {
      best = r;
      best_priority = priority;
    }
  }
  return best;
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
