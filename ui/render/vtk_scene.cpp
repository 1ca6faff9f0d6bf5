#include "cutpoint/render/vtk_scene.h"

#include <vtkActor.h>
#include <vtkActor2D.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCoordinate.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkPolyDataMapper2D.h>
#include <vtkProperty.h>
#include <vtkProperty2D.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <stdexcept>

#include "cutpoint/io/assets.h"
#include "cutpoint/render/vtk_geometry.h"
#include "cutpoint/scene/label_placement.h"
#include "cutpoint/scene/scene_builder.h"

namespace cutpoint::scene {

namespace {
constexpr double kCaptionFontSize = 18;
constexpr double kCaptionMargin = 0.008;  // of the view width, from the top-left corner
constexpr float kMarkerOutline = 4.f;     // pixels of contrasting ring around markers
constexpr double kAmbient = 0.3;
// Text over the cloud reads on a backing box in the background colour.
constexpr unsigned char kBackingAlpha = 215, kFrameAlpha = 150, kLeaderAlpha = 220;
constexpr double kTextBackingOpacity = 0.75;
constexpr float kLeaderWidth = 1.5f, kLegendLineWidth = 3.f;
constexpr int kSwatchCircleSides = 24;
constexpr double kPi = 3.14159265358979323846;

Color contrastOf(const Color& bg) { return palette::contrast(bg); }

// 2D geometry in viewport pixels (origin bottom left), RGBA per cell.
struct Canvas {
  vtkSmartPointer<vtkPoints> points = vtkSmartPointer<vtkPoints>::New();
  vtkSmartPointer<vtkCellArray> polys = vtkSmartPointer<vtkCellArray>::New();
  vtkSmartPointer<vtkCellArray> lines = vtkSmartPointer<vtkCellArray>::New();
  std::vector<std::array<unsigned char, 4>> poly_colors, line_colors;
  int height = 1;  // image rows: y is flipped from top-down pixels

  vtkIdType point(double x, double y) { return points->InsertNextPoint(x, height - y, 0.0); }
  static std::array<unsigned char, 4> rgba(const Color& c, unsigned char a) {
    const auto b = [](float v) { return static_cast<unsigned char>(std::lround(std::clamp(v, 0.f, 1.f) * 255.f)); };
    return {b(c.r), b(c.g), b(c.b), a};
  }
  void box(const LabelBox& r, const Color& fill, unsigned char alpha) {
    const vtkIdType ids[4] = {point(r.x, r.y), point(r.x + r.w, r.y), point(r.x + r.w, r.y + r.h),
                              point(r.x, r.y + r.h)};
    polys->InsertNextCell(4, ids);
    poly_colors.push_back(rgba(fill, alpha));
  }
  void polyline(const std::vector<Eigen::Vector2d>& p, const Color& c, unsigned char alpha) {
    std::vector<vtkIdType> ids;
    for (const auto& q : p) ids.push_back(point(q.x(), q.y()));
    lines->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
    line_colors.push_back(rgba(c, alpha));
  }
  void frame(const LabelBox& r, const Color& c, unsigned char alpha) {
    polyline({{r.x, r.y}, {r.x + r.w, r.y}, {r.x + r.w, r.y + r.h}, {r.x, r.y + r.h}, {r.x, r.y}}, c, alpha);
  }
  std::vector<Eigen::Vector2d> circle(const Eigen::Vector2d& c, double r) {
    std::vector<Eigen::Vector2d> out;
    for (int k = 0; k <= kSwatchCircleSides; ++k) {
      const double a = 2 * kPi * k / kSwatchCircleSides;
      out.emplace_back(c.x() + r * std::cos(a), c.y() + r * std::sin(a));
    }
    return out;
  }
  void disc(const Eigen::Vector2d& c, double r, const Color& fill) {
    std::vector<vtkIdType> ids;
    for (const auto& q : circle(c, r)) ids.push_back(point(q.x(), q.y()));
    ids.pop_back();
    polys->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
    poly_colors.push_back(rgba(fill, 255));
  }
  void fill(vtkActor2D* actor) {
    auto data = vtkSmartPointer<vtkPolyData>::New();
    data->SetPoints(points);
    data->SetPolys(polys);
    data->SetLines(lines);
    auto colors = vtkSmartPointer<vtkUnsignedCharArray>::New();
    colors->SetNumberOfComponents(4);
    // VTK orders cell data as verts, lines, polys, strips.
    for (const auto& c : line_colors) colors->InsertNextTypedTuple(c.data());
    for (const auto& c : poly_colors) colors->InsertNextTypedTuple(c.data());
    data->GetCellData()->SetScalars(colors);
    vtkPolyDataMapper2D::SafeDownCast(actor->GetMapper())->SetInputData(data);
  }
};

vtkSmartPointer<vtkActor2D> canvasActor(float line_width) {
  auto coordinate = vtkSmartPointer<vtkCoordinate>::New();
  coordinate->SetCoordinateSystemToViewport();
  auto mapper = vtkSmartPointer<vtkPolyDataMapper2D>::New();
  mapper->SetTransformCoordinate(coordinate);
  mapper->SetColorModeToDirectScalars();
  mapper->SetScalarModeToUseCellData();
  mapper->ScalarVisibilityOn();
  auto actor = vtkSmartPointer<vtkActor2D>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetLineWidth(line_width);
  actor->SetPickable(false);
  return actor;
}

// The point of `box` nearest `p`: where a leader line meets the box.
Eigen::Vector2d nearestOnBox(const LabelBox& box, const Eigen::Vector2d& p) {
  return {std::clamp(p.x(), box.x, box.x + box.w), std::clamp(p.y(), box.y, box.y + box.h)};
}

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

  // Labels placed on screen (Structure::place_labels) and the legend: laid
  // out again before a render whenever the camera, the size or what is
  // visible changed, so the studio and the off-screen renderer agree.
  struct PlacedText {
    std::string structure;
    vtkSmartPointer<vtkActor2D> boxes, leaders;
    std::vector<vtkSmartPointer<vtkTextActor>> texts;
  };
  std::vector<PlacedText> placed;
  vtkSmartPointer<vtkActor2D> legend_box, legend_lines;
  std::vector<vtkSmartPointer<vtkTextActor>> legend_texts;
  bool layout_dirty = true;
  int laid_w = -1, laid_h = -1;
  Camera laid_camera;
  unsigned long observer = 0;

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
    placed.clear();
    legend_box = legend_lines = nullptr;
    legend_texts.clear();
    layout_dirty = true;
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
        if (s.on_top)
          addOverlay(s.name, a);
        else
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
        if (s.place_labels) {
          buildPlacedText(s);
          break;
        }
        for (int e = 0; e < s.elementCount(); ++e) {
          auto t = vtkSmartPointer<vtkTextActor>::New();
          t->SetInput(e < static_cast<int>(s.texts.size()) ? s.texts[e].c_str() : "");
          t->GetPositionCoordinate()->SetCoordinateSystemToWorld();
          const auto& p = s.positions[e];
          t->GetPositionCoordinate()->SetValue(p.x(), p.y(), p.z());
          applyFont(t->GetTextProperty(), s.size, s.colorOf(e));
          applyBacking(t->GetTextProperty());
          addOverlay(s.name, t);
        }
        break;
    }
    style(s);
  }

  void applyBacking(vtkTextProperty* p) const {
    const Color& bg = scene.background;
    p->SetBackgroundColor(bg.r, bg.g, bg.b);
    p->SetBackgroundOpacity(kTextBackingOpacity);
  }

  // Boxes and leaders first, the texts over them; positions come with layout().
  void buildPlacedText(const Structure& s) {
    PlacedText p;
    p.structure = s.name;
    p.boxes = canvasActor(1.f);
    p.leaders = canvasActor(kLeaderWidth);
    addOverlay(s.name, p.leaders);
    addOverlay(s.name, p.boxes);
    for (int e = 0; e < s.elementCount() && e < static_cast<int>(s.texts.size()); ++e) {
      auto t = vtkSmartPointer<vtkTextActor>::New();
      t->SetInput(s.texts[e].c_str());
      t->GetPositionCoordinate()->SetCoordinateSystemToViewport();
      applyFont(t->GetTextProperty(), s.size, s.colorOf(e));
      t->GetTextProperty()->SetJustificationToCentered();
      t->GetTextProperty()->SetVerticalJustificationToCentered();
      addOverlay(s.name, t);
      p.texts.push_back(t);
    }
    placed.push_back(std::move(p));
  }

  void buildLegend() {
    if (scene.legend.empty()) return;
    legend_box = canvasActor(1.f);
    legend_lines = canvasActor(kLegendLineWidth);
    overlay->AddViewProp(legend_box);
    overlay->AddViewProp(legend_lines);
    all_overlay.emplace_back(legend_box);
    all_overlay.emplace_back(legend_lines);
    const Color ink = contrastOf(scene.background);
    for (const LegendEntry& e : scene.legend) {
      auto t = vtkSmartPointer<vtkTextActor>::New();
      t->SetInput(e.label.c_str());
      t->GetPositionCoordinate()->SetCoordinateSystemToViewport();
      applyFont(t->GetTextProperty(), 13, ink);
      t->GetTextProperty()->SetVerticalJustificationToCentered();
      overlay->AddViewProp(t);
      all_overlay.emplace_back(t);
      legend_texts.push_back(t);
    }
  }

  // Places the labels and the legend for the renderer's camera and size.
  void layout() {
    if (!renderer) return;
    const int w = std::max(1, renderer->GetSize()[0]), h = std::max(1, renderer->GetSize()[1]);
    const Camera cam = readCamera(renderer);
    if (!layout_dirty && w == laid_w && h == laid_h && cam.position == laid_camera.position &&
        cam.focal_point == laid_camera.focal_point && cam.view_up == laid_camera.view_up &&
        cam.view_angle_deg == laid_camera.view_angle_deg && cam.parallel == laid_camera.parallel &&
        cam.parallel_scale == laid_camera.parallel_scale)
      return;
    laid_w = w;
    laid_h = h;
    laid_camera = cam;
    layout_dirty = false;
    const Color ink = contrastOf(scene.background);
    if (!placed.empty()) {
      const std::vector<StructureLabels> all = placeSceneLabels(scene, cam, w, h);
      for (PlacedText& p : placed) {
        const auto it =
            std::find_if(all.begin(), all.end(), [&](const StructureLabels& l) { return l.structure == p.structure; });
        Canvas boxes, leaders;
        boxes.height = leaders.height = h;
        for (std::size_t i = 0; i < p.texts.size(); ++i) {
          const PlacedLabel* label = it != all.end() && i < it->labels.size() ? &it->labels[i] : nullptr;
          const bool shown = label && label->shown;
          p.texts[i]->SetVisibility(shown && isVisible(p.structure));
          if (!shown) continue;
          const Eigen::Vector2d c = label->box.center();
          p.texts[i]->GetPositionCoordinate()->SetValue(c.x(), h - c.y());
          boxes.box(label->box, scene.background, kBackingAlpha);
          boxes.frame(label->box, ink, kFrameAlpha);
          if (label->leader)
            leaders.polyline({label->anchor, nearestOnBox(label->box, label->anchor)}, ink, kLeaderAlpha);
        }
        boxes.fill(p.boxes);
        leaders.fill(p.leaders);
      }
    }
    if (legend_box) {
      const LegendLayout l = layoutLegend(scene, w, h);
      Canvas box, lines;
      box.height = lines.height = h;
      box.box(l.box, scene.background, kBackingAlpha);
      box.frame(l.box, ink, kFrameAlpha);
      for (std::size_t i = 0; i < scene.legend.size() && i < l.swatches.size(); ++i) {
        const LegendEntry& e = scene.legend[i];
        const LabelBox& r = l.swatches[i];
        const Eigen::Vector2d c = r.center();
        switch (e.swatch) {
          case LegendSwatch::Box:
            box.box(r, e.color, 255);
            box.frame(r, ink, kFrameAlpha);
            break;
          case LegendSwatch::Dot:
            box.disc(c, r.w * 0.5, e.color);
            break;
          case LegendSwatch::Ring:
            lines.polyline(lines.circle(c, r.w * 0.4), e.color, 255);
            break;
          case LegendSwatch::Line:
            lines.polyline({{r.x, c.y()}, {r.x + r.w, c.y()}}, e.color, 255);
            break;
        }
        legend_texts[i]->GetPositionCoordinate()->SetValue(l.texts[i].x, h - l.texts[i].center().y());
      }
      box.fill(legend_box);
      lines.fill(legend_lines);
    }
  }

  bool isVisible(const std::string& name) const {
    const Structure* s = scene.find(name);
    return s && s->visible;
  }

  static void onStart(vtkObject*, unsigned long, void* client, void*) { static_cast<Impl*>(client)->layout(); }

  void style(const Structure& s) {
    if (s.kind == StructureKind::Text && s.place_labels) layout_dirty = true;  // what shows decides the spots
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
    applyFont(caption->GetTextProperty(), kCaptionFontSize, contrastOf(scene.background));
    applyBacking(caption->GetTextProperty());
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
  auto observer = vtkSmartPointer<vtkCallbackCommand>::New();
  observer->SetCallback(&Impl::onStart);
  observer->SetClientData(impl_.get());
  impl_->observer = renderer->AddObserver(vtkCommand::StartEvent, observer);
  setScene(std::move(impl_->scene));
}

void VtkScene::detach() {
  if (!impl_->renderer) return;
  impl_->clear();
  impl_->renderer->RemoveObserver(impl_->observer);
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
  impl_->buildLegend();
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
