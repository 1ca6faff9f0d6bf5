#include "cutpoint/render/figure.h"

#include <stdexcept>

#include "cutpoint/labels/annotation.h"
#include "cutpoint/pipeline/trace.h"
#include "cutpoint/render/curve_chart.h"
#include "cutpoint/scene/curve.h"
#include "cutpoint/scene/dag_layout.h"

namespace cutpoint::scene {

namespace {
constexpr float kLabelLineWidth = 3.f, kLabelMarkerSize = 10.f;
const char* const kCurve = "curve";
const char* const kScatter = "svm-scatter";
const char* const kDagGraph = "dag-graph";

// Stages whose own layer is the target's graph: `--camera target` frames that
// layer rather than everything the target reached, so the graph fills the view.
bool framesOwnLayer(Stage stage) { return stage == Stage::Slices || stage == Stage::Dag || stage == Stage::Paths; }

// The corners of every element of the stage's own layer (cubes and spheres
// by their size), for framing.
std::vector<Eigen::Vector3f> ownLayerPoints(const Scene& scene, Stage stage) {
  std::vector<Eigen::Vector3f> out;
  for (const Structure& s : scene.structures) {
    if (s.layer != stage || !s.visible || s.kind == StructureKind::Text || s.kind == StructureKind::Markers) continue;
    const bool solid = s.kind == StructureKind::Cubes || s.kind == StructureKind::Spheres;
    for (int e = 0; e < static_cast<int>(s.positions.size()); ++e) {
      if (!solid) {
        out.push_back(s.positions[e]);
        continue;
      }
      const float h = s.sizeOf(e) * 0.5f;
      for (int k = 0; k < 8; ++k)
        out.push_back(s.positions[e] + Eigen::Vector3f((k & 1) ? h : -h, (k & 2) ? h : -h, (k & 4) ? h : -h));
    }
  }
  return out;
}

std::string withTitle(const std::string& caption, const std::string& title) {
  if (title.empty()) return caption;
  return caption.empty() ? title : caption + "  -  " + title;
}

Structure labelStructure(const char* name, StructureKind kind, float size, const Color& c) {
  Structure s;
  s.name = name;
  s.kind = kind;
  s.size = size;
  s.color = c;
  s.layer = Stage::Cut;
  s.pickable = false;
  return s;
}
}  // namespace

std::optional<FigureSpec> figureFromName(const std::string& name) {
  if (const auto stage = stageFromName(name)) return FigureSpec{FigureKind::Stage, *stage, stageName(*stage)};
  if (name == kCurve) return FigureSpec{FigureKind::Curve, Stage::Raw, kCurve};
  if (name == kScatter || name == "scatter") return FigureSpec{FigureKind::SvmScatter, Stage::Svm, kScatter};
  if (name == kDagGraph) return FigureSpec{FigureKind::DagGraph, Stage::Dag, kDagGraph};
  return std::nullopt;
}

std::vector<FigureSpec> allFigures() {
  std::vector<FigureSpec> out;
  for (Stage s : kAllStages) out.push_back({FigureKind::Stage, s, stageName(s)});
  out.push_back({FigureKind::Curve, Stage::Raw, kCurve});
  out.push_back({FigureKind::SvmScatter, Stage::Svm, kScatter});
  out.push_back({FigureKind::DagGraph, Stage::Dag, kDagGraph});
  return out;
}

std::string figureNameList() { return stageNameList() + ", " + kCurve + ", " + kScatter + ", " + kDagGraph; }

int dagGraphTarget(const Trace& trace, const FigureOptions& options) {
  const int n = static_cast<int>(trace.targets.size());
  if (options.scene.target >= 0) return options.scene.target < n ? options.scene.target : -1;
  for (int t = 0; t < n; ++t)
    if (trace.targets[t].accepted) return t;
  for (int t = 0; t < n; ++t)
    if (!layoutDag(trace, t, options.scene.direction).empty()) return t;
  return -1;
}

Scene figureScene(const Trace& trace, const FigureSpec& spec, const FigureOptions& options, const ColorModel* model) {
  if (spec.kind == FigureKind::Curve) throw std::logic_error("figureScene: a curve is not a 3D scene");
  if (spec.kind == FigureKind::SvmScatter) {
    ScatterOptions so = options.scatter;
    so.background = options.scene.background;
    Scene scene = buildSvmScatterScene(trace, model, so);
    if (!options.scene.caption) scene.caption.clear();
    if (options.scene.caption) scene.caption = withTitle(scene.caption, options.title);
    return scene;
  }
  if (spec.kind == FigureKind::DagGraph) {
    DagGraphStyle style;
    style.background = options.scene.background;
    style.caption = options.scene.caption;
    style.title = options.title;
    const int target = dagGraphTarget(trace, options);
    Scene scene = dagGraphScene(layoutDag(trace, target, options.scene.direction), style);
    if (target < 0 && options.scene.caption) scene.caption = withTitle("No target has a slice graph", options.title);
    return scene;
  }
  Scene scene = buildScene(trace, spec.stage, options.scene);
  if (options.scene.caption) scene.caption = withTitle(scene.caption, options.title);
  if (options.ground_truth) addGroundTruth(scene, *options.ground_truth);
  if (options.labels) addLabels(scene, *options.labels);
  return scene;
}

std::vector<CurveData> figureCurves(const Trace& trace, const FigureOptions& options) {
  const int target = options.curve_target >= 0 ? options.curve_target : defaultCurveTarget(trace);
  CurveData none;
  if (target < 0 || target >= static_cast<int>(trace.targets.size()) || trace.targets[target].directions.empty()) {
    none.target = target;
    none.reason = target < 0 ? "no target has a path" : "target has no search direction";
    return {none};
  }
  if (options.curve_direction >= 0) return {curveFor(trace, target, options.curve_direction)};
  return curvesFor(trace, target);
}

Camera figureCamera(const Scene& scene, const FigureSpec& spec, const FigureOptions& options, double aspect) {
  // The scatter lives in RGB space: only its own view or a camera file fit it.
  if (spec.kind == FigureKind::SvmScatter && options.camera.preset != CameraPreset::File)
    return frontCamera(scene, aspect);
  if (spec.kind == FigureKind::DagGraph) {
    if (options.camera.preset == CameraPreset::File) return loadCamera(options.camera.file);
    Eigen::Vector2d lo(0, 0), hi(0, 0);
    if (const Structure* nodes = scene.find("graph_nodes"); nodes && !nodes->positions.empty()) {
      lo = hi = nodes->positions[0].head<2>().cast<double>();
      for (const auto& p : nodes->positions)
        lo = lo.cwiseMin(p.head<2>().cast<double>()), hi = hi.cwiseMax(p.head<2>().cast<double>());
    }
    return dagGraphCamera(lo, hi, aspect);
  }
  if (spec.kind == FigureKind::Stage && options.camera.preset == CameraPreset::Target && options.scene.target >= 0 &&
      framesOwnLayer(spec.stage)) {
    const std::vector<Eigen::Vector3f> own = ownLayerPoints(scene, spec.stage);
    if (!own.empty()) {
      Bounds b;
      for (const auto& p : own) b.extend(p);
      Eigen::Vector3d dir = b.center().cast<double>();
      if (dir.z() <= 1e-3) dir = Eigen::Vector3d(0, 0, 1);
      return framePoints(own, dir.normalized(), scene.up.cast<double>(), aspect);
    }
  }
  return presetCamera(options.camera, scene, aspect);
}

Image renderFigure(OffscreenRenderer& renderer, const Trace& trace, const FigureSpec& spec,
                   const FigureOptions& options, const ColorModel* model) {
  if (spec.kind == FigureKind::Curve) return renderer.renderCurves(figureCurves(trace, options));
  const Scene scene = figureScene(trace, spec, options, model);
  return renderer.render(scene, figureCamera(scene, spec, options, double(renderer.width()) / renderer.height()));
}

void renderFigureToFile(OffscreenRenderer& renderer, const Trace& trace, const FigureSpec& spec,
                        const FigureOptions& options, const ColorModel* model, const std::string& file) {
  if (spec.kind == FigureKind::Curve) {
    renderer.renderCurvesToFile(figureCurves(trace, options), file);
    return;
  }
  const Scene scene = figureScene(trace, spec, options, model);
  renderer.renderToFile(scene, figureCamera(scene, spec, options, double(renderer.width()) / renderer.height()), file);
}

void addLabels(Scene& scene, const CaptureLabels& labels) {
  const Color color = rgb8(0, 160, 255);
  Structure tops = labelStructure("label_fruit_tops", StructureKind::Markers, kLabelMarkerSize, color);
  Structure lines = labelStructure("label_centerlines", StructureKind::Lines, kLabelLineWidth, color);
  Structure widths = labelStructure("label_widths", StructureKind::Lines, kLabelLineWidth, rgb8(255, 200, 0));
  Structure cuts = labelStructure("label_cuts", StructureKind::Markers, kLabelMarkerSize, rgb8(0, 90, 255));
  for (const LabelledTarget& t : labels.targets) {
    if (t.fruit_top) tops.positions.push_back(t.fruit_top->position.cast<float>());
    if (t.centerline.size() >= 2) {
      std::vector<int> poly;
      for (const LabelPoint& p : t.centerline) {
        poly.push_back(static_cast<int>(lines.positions.size()));
        lines.positions.push_back(p.position.cast<float>());
      }
      lines.polylines.push_back(std::move(poly));
    }
    for (const WidthMeasurement& w : t.widths) {
      const int first = static_cast<int>(widths.positions.size());
      widths.positions.push_back(w.a.position.cast<float>());
      widths.positions.push_back(w.b.position.cast<float>());
      widths.polylines.push_back({first, first + 1});
    }
    if (t.cutting_point) cuts.positions.push_back(t.cutting_point->position.cast<float>());
  }
  for (Structure* s : {&lines, &widths, &tops, &cuts})
    if (s->elementCount() > 0) scene.add(std::move(*s));
  if (!labels.targets.empty())
    mergeLegend(scene, {{"labelled centreline / fruit top", color, LegendSwatch::Line},
                        {"labelled cutting point", rgb8(0, 90, 255), LegendSwatch::Dot}});
}

}  // namespace cutpoint::scene
