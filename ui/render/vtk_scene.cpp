#include "cutpoint/render/vtk_scene.h"

#include <vtkActor.h>
#include <vtkActor2D.h>
#include <vtkCamera.h>
#include <vtkCoordinate.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>

#include <filesystem>
#include <map>
#include <stdexcept>

#include "cutpoint/io/assets.h"
#include "cutpoint/render/vtk_geometry.h"

namespace cutpoint::scene {

namespace {
constexpr double kCaptionFontSize = 18;
constexpr double kCaptionMargin = 0.008;  // of the view width, from the top-left corner
constexpr float kMarkerOutline = 4.f;     // pixels of contrasting ring around markers
constexpr double kAmbient = 0.3;

std::string fontFile() {
  const std::string f = resolveAsset("fonts/DejaVuSans.ttf");
  return std::filesystem::is_regular_file(f) ? f : std::string();
}

void applyFont(vtkTextProperty* p, double size, const Color& c) {
  static const std::string font = fontFile();
  if (!font.empty()) {
    p->SetFontFamily(VTK_FONT_FILE);
    p->SetFontFile(font.c_str());
  }
  p->SetFontSize(static_cast<int>(size));
  p->SetColor(c.r, c.g, c.b);
}

vtkSmartPointer<vtkActor> meshActor(vtkPolyData* data, bool cell_colors) {
  auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
  mapper->SetInputData(data);
  mapper->SetColorModeToDirectScalars();
  if (cell_colors)
    mapper->SetScalarModeToUseCellData();
  else
    mapper->SetScalarModeToUsePointData();
  mapper->ScalarVisibilityOn();
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  return actor;
}
}  // namespace

struct VtkScene::Impl {
  vtkSmartPointer<vtkRenderer> renderer;
  vtkSmartPointer<vtkRenderer> overlay;  // layer 1: marker rings, text
  vtkSmartPointer<vtkRenderer> top;      // layer 2: marker cores, over their rings
  Scene scene;
  std::map<std::string, std::vector<vtkSmartPointer<vtkProp>>> props;  // per structure
  std::vector<vtkSmartPointer<vtkProp>> all_main, all_overlay, all_top;
  vtkSmartPointer<vtkTextActor> caption;

  void clear() {
    for (auto& p : all_main) renderer->RemoveViewProp(p);
    for (auto& p : all_overlay) overlay->RemoveViewProp(p);
    for (auto& p : all_top) top->RemoveViewProp(p);
    all_main.clear();
    all_overlay.clear();
    all_top.clear();
    props.clear();
    if (caption) renderer->RemoveViewProp(caption);
    caption = nullptr;
  }

  void addMain(const std::string& name, vtkProp* p) {
    renderer->AddViewProp(p);
    all_main.emplace_back(p);
    props[name].emplace_back(p);
  }
  void addOverlay(const std::string& name, vtkProp* p) {
    overlay->AddViewProp(p);
    all_overlay.emplace_back(p);
    props[name].emplace_back(p);
  }
  void addTop(const std::string& name, vtkProp* p) {
    top->AddViewProp(p);
    all_top.emplace_back(p);
    props[name].emplace_back(p);
  }

  void build(const Structure& s) {
    if (s.elementCount() == 0) return;
    switch (s.kind) {
      case StructureKind::Points: {
        auto a = meshActor(vtkgeom::points(s), false);
        a->GetProperty()->SetPointSize(s.size);
        a->GetProperty()->LightingOff();
        addMain(s.name, a);
        break;
      }
      case StructureKind::Cubes:
      case StructureKind::Spheres:
      case StructureKind::Discs: {
        auto data = s.kind == StructureKind::Cubes     ? vtkgeom::cubes(s)
                    : s.kind == StructureKind::Spheres ? vtkgeom::spheres(s)
                                                       : vtkgeom::discs(s);
        auto a = meshActor(data, s.kind == StructureKind::Discs);
        a->GetProperty()->SetLighting(scene.lighting);
        // Some ambient light so faces seen at a grazing angle keep their colour.
        a->GetProperty()->SetAmbient(kAmbient);
        a->GetProperty()->SetDiffuse(1.0 - kAmbient);
        addMain(s.name, a);
        break;
      }
      case StructureKind::Lines: {
        auto a = meshActor(vtkgeom::lines(s), true);
        a->GetProperty()->SetLineWidth(s.size);
        a->GetProperty()->LightingOff();
        addMain(s.name, a);
        break;
      }
      case StructureKind::Markers: {
        // A contrasting ring first, then the marker itself, both on top.
        Structure ring = s;
        ring.colors.clear();
        ring.color = Color{1.f - scene.background.r, 1.f - scene.background.g, 1.f - scene.background.b};
        auto outline = meshActor(vtkgeom::points(ring), false);
        outline->GetProperty()->SetPointSize(s.size + kMarkerOutline);
        outline->GetProperty()->SetRenderPointsAsSpheres(true);
        outline->GetProperty()->LightingOff();
        auto a = meshActor(vtkgeom::points(s), false);
        a->GetProperty()->SetPointSize(s.size);
        a->GetProperty()->SetRenderPointsAsSpheres(true);
        a->GetProperty()->LightingOff();
        // Sphere impostors write their own depth, so the core goes on the
        // layer above its ring instead of relying on draw order.
        addOverlay(s.name, outline);
        addTop(s.name, a);
        break;
      }
      case StructureKind::Text:
        for (int e = 0; e < s.elementCount(); ++e) {
          auto t = vtkSmartPointer<vtkTextActor>::New();
          t->SetInput(e < static_cast<int>(s.texts.size()) ? s.texts[e].c_str() : "");
          t->GetPositionCoordinate()->SetCoordinateSystemToWorld();
          const auto& p = s.positions[e];
          t->GetPositionCoordinate()->SetValue(p.x(), p.y(), p.z());
          applyFont(t->GetTextProperty(), s.size, s.colorOf(e));
          addOverlay(s.name, t);
        }
        break;
    }
    style(s);
  }

  void style(const Structure& s) {
    for (auto& p : props[s.name]) {
      p->SetVisibility(s.visible);
      p->SetPickable(false);  // picking is done on the Scene (picking.h)
      if (auto* a = vtkActor::SafeDownCast(p)) a->GetProperty()->SetOpacity(s.opacity);
      if (auto* t = vtkTextActor::SafeDownCast(p)) t->GetTextProperty()->SetOpacity(s.opacity);
    }
  }

  void buildCaption() {
    if (scene.caption.empty()) return;
    caption = vtkSmartPointer<vtkTextActor>::New();
    caption->SetInput(scene.caption.c_str());
    applyFont(caption->GetTextProperty(), kCaptionFontSize,
              Color{scene.background.r < 0.5f ? 1.f : 0.f, scene.background.g < 0.5f ? 1.f : 0.f,
                    scene.background.b < 0.5f ? 1.f : 0.f});
    caption->GetTextProperty()->SetVerticalJustificationToTop();
    // Normalized so it stays in the corner when the studio resizes the view.
    caption->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
    caption->GetPositionCoordinate()->SetValue(kCaptionMargin, 1.0 - kCaptionMargin * 16.0 / 9.0);
    renderer->AddViewProp(caption);
  }

  void syncOverlay() {
    if (!renderer || !overlay) return;
    double vp[4];
    renderer->GetViewport(vp);
    for (vtkRenderer* r : {overlay.Get(), top.Get()}) {
      r->SetActiveCamera(renderer->GetActiveCamera());
      r->SetViewport(vp);
    }
  }
};

VtkScene::VtkScene() : impl_(std::make_unique<Impl>()) {}
VtkScene::~VtkScene() { detach(); }

void VtkScene::attach(vtkRenderer* renderer) {
  if (!renderer || !renderer->GetRenderWindow())
    throw std::logic_error("VtkScene::attach: the renderer must belong to a render window");
  detach();
  impl_->renderer = renderer;
  vtkRenderWindow* window = renderer->GetRenderWindow();
  if (window->GetNumberOfLayers() < 3) window->SetNumberOfLayers(3);
  impl_->overlay = vtkSmartPointer<vtkRenderer>::New();
  impl_->overlay->SetLayer(1);
  impl_->overlay->InteractiveOff();
  window->AddRenderer(impl_->overlay);
  impl_->top = vtkSmartPointer<vtkRenderer>::New();
  impl_->top->SetLayer(2);
  impl_->top->InteractiveOff();
  window->AddRenderer(impl_->top);
  impl_->syncOverlay();
  renderer->SetBackgroundAlpha(1.0);
  setScene(std::move(impl_->scene));
}

void VtkScene::detach() {
  if (!impl_->renderer) return;
  impl_->clear();
  if (vtkRenderWindow* w = impl_->renderer->GetRenderWindow()) {
    w->RemoveRenderer(impl_->overlay);
    w->RemoveRenderer(impl_->top);
  }
  impl_->overlay = nullptr;
  impl_->top = nullptr;
  impl_->renderer = nullptr;
}

vtkRenderer* VtkScene::renderer() const { return impl_->renderer; }
vtkRenderer* VtkScene::overlayRenderer() const { return impl_->overlay; }
vtkRenderer* VtkScene::markerRenderer() const { return impl_->top; }

void VtkScene::setScene(Scene scene) {
  impl_->scene = std::move(scene);
  if (!impl_->renderer) return;
  impl_->clear();
  impl_->syncOverlay();
  setBackground(impl_->scene.background);
  for (const Structure& s : impl_->scene.structures) impl_->build(s);
  impl_->buildCaption();
}

const Scene& VtkScene::scene() const { return impl_->scene; }

bool VtkScene::setVisible(const std::string& name, bool visible) {
  Structure* s = impl_->scene.find(name);
  if (!s) return false;
  s->visible = visible;
  impl_->style(*s);
  return true;
}

bool VtkScene::setOpacity(const std::string& name, float opacity) {
  Structure* s = impl_->scene.find(name);
  if (!s) return false;
  s->opacity = opacity;
  impl_->style(*s);
  return true;
}

void VtkScene::setPointSize(float pixels) {
  for (Structure& s : impl_->scene.structures) {
    if (s.kind != StructureKind::Points) continue;
    s.size = pixels;
    for (auto& p : impl_->props[s.name])
      if (auto* a = vtkActor::SafeDownCast(p)) a->GetProperty()->SetPointSize(pixels);
  }
}

void VtkScene::setBackground(const Color& c) {
  impl_->scene.background = c;
  if (!impl_->renderer) return;
  impl_->renderer->SetBackground(c.r, c.g, c.b);
  impl_->renderer->SetBackgroundAlpha(1.0);
}

void VtkScene::setCamera(const Camera& camera) {
  if (!impl_->renderer) return;
  impl_->syncOverlay();
  applyCamera(camera, impl_->renderer);
}

Camera VtkScene::camera() const { return impl_->renderer ? readCamera(impl_->renderer) : Camera{}; }

int VtkScene::viewportWidth() const { return impl_->renderer ? std::max(1, impl_->renderer->GetSize()[0]) : 1; }
int VtkScene::viewportHeight() const { return impl_->renderer ? std::max(1, impl_->renderer->GetSize()[1]) : 1; }
double VtkScene::aspect() const { return double(viewportWidth()) / viewportHeight(); }

PickResult VtkScene::pick(double px, double py, const PickOptions& options) const {
  return pickScene(impl_->scene, camera(), viewportWidth(), viewportHeight(), px, py, options);
}

void applyCamera(const Camera& c, vtkRenderer* renderer) {
  vtkCamera* cam = renderer->GetActiveCamera();
  cam->SetPosition(c.position.data());
  cam->SetFocalPoint(c.focal_point.data());
  cam->SetViewUp(c.view_up.data());
  cam->SetViewAngle(c.view_angle_deg);
  cam->SetParallelProjection(c.parallel);
  cam->SetParallelScale(c.parallel_scale);
  cam->OrthogonalizeViewUp();
  renderer->ResetCameraClippingRange();
}

Camera readCamera(vtkRenderer* renderer) {
  vtkCamera* cam = renderer->GetActiveCamera();
  Camera c;
  cam->GetPosition(c.position.data());
  cam->GetFocalPoint(c.focal_point.data());
  cam->GetViewUp(c.view_up.data());
  c.view_angle_deg = cam->GetViewAngle();
  c.parallel = cam->GetParallelProjection() != 0;
  c.parallel_scale = cam->GetParallelScale();
  return c;
}

}  // namespace cutpoint::scene
