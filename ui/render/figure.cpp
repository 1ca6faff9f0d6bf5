#include "cutpoint/render/figure.h"

#include <stdexcept>

#include "cutpoint/labels/annotation.h"
#include "cutpoint/pipeline/trace.h"
#include "cutpoint/render/curve_chart.h"
#include "cutpoint/scene/curve.h"

namespace cutpoint::scene {

namespace {
constexpr float kLabelLineWidth = 3.f, kLabelMarkerSize = 10.f;
const char* const kCurve = "curve";
const char* const kScatter = "svm-scatter";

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
  return std::nullopt;
}

std::vector<FigureSpec> allFigures() {
  std::vector<FigureSpec> out;
  for (Stage s : kAllStages) out.push_back({FigureKind::Stage, s, stageName(s)});
  out.push_back({FigureKind::Curve, Stage::Raw, kCurve});
  out.push_back({FigureKind::SvmScatter, Stage::Svm, kScatter});
  return out;
}

std::string figureNameList() { return stageNameList() + ", " + kCurve + ", " + kScatter; }

Scene figureScene(const Trace& trace, const FigureSpec& spec, const FigureOptions& options, const ColourModel* model) {
  if (spec.kind == FigureKind::Curve) throw std::logic_error("figureScene: a curve is not a 3D scene");
  if (spec.kind == FigureKind::SvmScatter) {
    ScatterOptions so = options.scatter;
    so.background = options.scene.background;
    Scene scene = buildSvmScatterScene(trace, model, so);
    if (!options.scene.caption) scene.caption.clear();
    return scene;
  }
  Scene scene = buildScene(trace, spec.stage, options.scene);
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
  return presetCamera(options.camera, scene, aspect);
}

Image renderFigure(OffscreenRenderer& renderer, const Trace& trace, const FigureSpec& spec,
                   const FigureOptions& options, const ColourModel* model) {
  if (spec.kind == FigureKind::Curve) return renderer.renderCurves(figureCurves(trace, options));
  const Scene scene = figureScene(trace, spec, options, model);
  return renderer.render(scene, figureCamera(scene, spec, options, double(renderer.width()) / renderer.height()));
}

void renderFigureToFile(OffscreenRenderer& renderer, const Trace& trace, const FigureSpec& spec,
                        const FigureOptions& options, const ColourModel* model, const std::string& file) {
  if (spec.kind == FigureKind::Curve) {
    renderer.renderCurvesToFile(figureCurves(trace, options), file);
    return;
  }
  const Scene scene = figureScene(trace, spec, options, model);
  renderer.renderToFile(scene, figureCamera(scene, spec, options, double(renderer.width()) / renderer.height()), file);
}

void addLabels(Scene& scene, const CaptureLabels& labels) {
  const Color colour = rgb8(0, 160, 255);
  Structure tops = labelStructure("label_fruit_tops", StructureKind::Markers, kLabelMarkerSize, colour);
  Structure lines = labelStructure("label_centerlines", StructureKind::Lines, kLabelLineWidth, colour);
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
}

}  // namespace cutpoint::scene
