// Figures of one Trace by name, as `cutpoint render --stage NAME` makes
// them: every step-bar stage (the studio's scene, same builder), the
// Mahalanobis curves ("curve"), the RGB scatter of the SVM ("svm-scatter",
// alias "scatter", paper Fig. 5) and the slice graph drawn as a graph
// ("dag-graph", paper Figs. 9 and 10: dag_layout.h). Note `svm` is the step-bar stage (the 3D
// SVM-label view), not the scatter.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "cutpoint/render/offscreen.h"
#include "cutpoint/scene/camera.h"
#include "cutpoint/scene/scene_builder.h"

namespace cutpoint {
struct CaptureLabels;
}

namespace cutpoint::scene {

enum class FigureKind { Stage, Curve, SvmScatter, DagGraph };
struct FigureSpec {
  FigureKind kind = FigureKind::Stage;
  Stage stage = Stage::Raw;  // for FigureKind::Stage
  std::string name;          // canonical: "raw" ... "cut", "curve", "svm-scatter"
};
std::optional<FigureSpec> figureFromName(const std::string& name);
// Every canonical figure name, step-bar order first ("all" on the command line).
std::vector<FigureSpec> allFigures();
std::string figureNameList();  // "raw, svm, ..., cut, curve, svm-scatter, dag-graph"

struct FigureOptions {
  SceneOptions scene;
  ScatterOptions scatter;
  CameraSpec camera;                          // 3D figures; the scatter uses its own view unless a file is given
  int curve_target = -1;                      // -1: defaultCurveTarget
  int curve_direction = -1;                   // -1: every direction side by side
  const GroundTruth* ground_truth = nullptr;  // overlaid on 3D stages when set
  const CaptureLabels* labels = nullptr;      // overlaid on 3D stages when set
  std::string title;                          // the capture (captureTitle), appended to the caption
};

// The target the dag-graph figure shows: options.scene.target, else the
// first accepted one, else the first with a slice graph (-1: none).
int dagGraphTarget(const Trace& trace, const FigureOptions& options);

// The Scene of a 3D figure (stages and scatter); throws std::logic_error for Curve.
Scene figureScene(const Trace& trace, const FigureSpec& spec, const FigureOptions& options, const ColorModel* model);
// The curves of a curve figure (one entry, possibly empty, when nothing can be plotted).
std::vector<CurveData> figureCurves(const Trace& trace, const FigureOptions& options);
// The camera a 3D figure uses at this aspect.
Camera figureCamera(const Scene& scene, const FigureSpec& spec, const FigureOptions& options, double aspect);

Image renderFigure(OffscreenRenderer& renderer, const Trace& trace, const FigureSpec& spec,
                   const FigureOptions& options, const ColorModel* model);
// PNG, or SVG/PDF/EPS by extension; atomic.
void renderFigureToFile(OffscreenRenderer& renderer, const Trace& trace, const FigureSpec& spec,
                        const FigureOptions& options, const ColorModel* model, const std::string& file);

// Labelled fruit tops, centrelines, width pairs and cutting points of a
// `<capture>.labels.json` (drawn even when incomplete): "label_*" structures.
void addLabels(Scene& scene, const CaptureLabels& labels);

}  // namespace cutpoint::scene
