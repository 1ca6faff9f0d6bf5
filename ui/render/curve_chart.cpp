#include "cutpoint/render/curve_chart.h"

#include <vtkAxis.h>
#include <vtkBrush.h>
#include <vtkChartLegend.h>
#include <vtkChartXY.h>
#include <vtkContextActor.h>
#include <vtkContextScene.h>
#include <vtkFloatArray.h>
#include <vtkPen.h>
#include <vtkPlot.h>
#include <vtkPlotArea.h>
#include <vtkPlotPoints.h>
#include <vtkRect.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkTable.h>
#include <vtkTextProperty.h>

#include <algorithm>
#include <cstdio>
#include <memory>

#include "cutpoint/io/errors.h"
#include "cutpoint/render/display.h"
#include "cutpoint/scene/scene_builder.h"

namespace cutpoint::scene {

namespace {
constexpr float kLineWidth = 2.f;
constexpr float kMinimumMarker = 10.f, kChosenMarker = 18.f;
constexpr unsigned char kBandAlpha = 50;
constexpr int kTitleFont = 14;
constexpr double kMmHeadroom = 1.1;                            // right axis top over the largest w, d or band
constexpr double kLimitHeadroom = 1.5, kMaxShownLimits = 5.0;  // D axis top, in peduncle limits
constexpr std::size_t kMaxReasonChars = 44;                    // fits a third of a 1280-pixel figure

unsigned char b(float v) { return static_cast<unsigned char>(std::clamp(v, 0.f, 1.f) * 255.f + 0.5f); }

vtkSmartPointer<vtkTable> makeTable(const std::vector<const char*>& names, int rows) {
  auto t = vtkSmartPointer<vtkTable>::New();
  for (const char* n : names) {
    auto a = vtkSmartPointer<vtkFloatArray>::New();
    a->SetName(n);
    t->AddColumn(a);
  }
  t->SetNumberOfRows(rows);
  return t;
}

vtkPlot* line(vtkChartXY* chart, vtkTable* table, const char* y, const Color& c, int corner) {
  // A one-node path has no line to draw: show its point.
  vtkPlot* p = chart->AddPlot(table->GetNumberOfRows() >= 2 ? vtkChart::LINE : vtkChart::POINTS);
  p->SetInputData(table, "position", y);
  p->SetColor(b(c.r), b(c.g), b(c.b), 255);
  p->SetWidth(kLineWidth);
  chart->SetPlotCorner(p, corner);
  return p;
}

void band(vtkChartXY* chart, vtkTable* table, const char* lo, const char* hi, const Color& c, const char* label) {
  if (table->GetNumberOfRows() < 2) return;
  auto* area = vtkPlotArea::SafeDownCast(chart->AddPlot(vtkChart::AREA));
  if (!area) return;
  area->SetInputData(table);
  area->SetInputArray(0, "position");
  area->SetInputArray(1, lo);
  area->SetInputArray(2, hi);
  area->GetBrush()->SetColor(b(c.r), b(c.g), b(c.b), kBandAlpha);
  area->GetPen()->SetLineType(vtkPen::NO_PEN);
  area->SetLabel(label);
  chart->SetPlotCorner(area, 1);
}

void markers(vtkChartXY* chart, const CurveData& c, const std::vector<int>& positions, const Color& color, int style,
             float size, const char* label) {
  if (positions.empty()) return;
  auto t = makeTable({"position", "D"}, static_cast<int>(positions.size()));
  for (std::size_t i = 0; i < positions.size(); ++i) {
    t->SetValue(i, 0, positions[i]);
    t->SetValue(i, 1, c.mahalanobis[positions[i]]);
  }
  auto* p = vtkPlotPoints::SafeDownCast(chart->AddPlot(vtkChart::POINTS));
  p->SetInputData(t, "position", "D");
  p->SetColor(b(color.r), b(color.g), b(color.b), 255);
  p->SetMarkerStyle(style);
  p->SetMarkerSize(size);
  p->SetLabel(label);
}

std::string title(const CurveData& curve) {
  CurveData c = curve;
  if (c.reason.size() > kMaxReasonChars) c.reason = c.reason.substr(0, kMaxReasonChars - 3) + "...";
  char buf[256];
  if (c.empty())
    std::snprintf(buf, sizeof buf, "T%d %s: no path%s%s", c.target, c.direction_name.c_str(),
                  c.reason.empty() ? "" : "\n", c.reason.c_str());
  else if (c.accepted && c.chosen >= 0)
    std::snprintf(buf, sizeof buf, "T%d %s: chosen node %d, D=%.2f", c.target, c.direction_name.c_str(),
                  c.nodes[c.chosen], c.mahalanobis[c.chosen]);
  else
    std::snprintf(buf, sizeof buf, "T%d %s: rejected%s%s", c.target, c.direction_name.c_str(),
                  c.reason.empty() ? "" : "\n", c.reason.c_str());
  return buf;
}

void addChart(vtkContextScene* scene, const CurveData& c, const vtkRectf& rect) {
  auto chart = vtkSmartPointer<vtkChartXY>::New();
  chart->SetAutoSize(false);
  chart->SetSize(rect);
  chart->SetTitle(title(c));
  chart->GetTitleProperties()->SetFontSize(kTitleFont);
  chart->SetShowLegend(true);
  chart->GetAxis(vtkAxis::BOTTOM)->SetTitle("node on the kept path (low -> high along the search axis)");
  chart->GetAxis(vtkAxis::LEFT)->SetTitle("Mahalanobis D");
  chart->GetAxis(vtkAxis::RIGHT)->SetTitle("w, d (mm)");
  scene->AddItem(chart);
  const int n = static_cast<int>(c.nodes.size());
  if (n == 0) return;
  auto t = makeTable({"position", "D", "w", "d", "w_lo", "w_hi", "d_lo", "d_hi", "threshold"}, n);
  for (int i = 0; i < n; ++i) {
    const float row[] = {float(i),
                         float(c.mahalanobis[i]),
                         float(c.width_mm[i]),
                         float(c.distance_mm[i]),
                         float(c.mu_w_mm - c.sigma_w_mm),
                         float(c.mu_w_mm + c.sigma_w_mm),
                         float(c.mu_d_mm - c.sigma_d_mm),
                         float(c.mu_d_mm + c.sigma_d_mm),
                         float(c.max_mahalanobis)};
    for (int k = 0; k < 9; ++k) t->SetValue(i, k, row[k]);
  }
  // D explodes on fruit and stem nodes; the axis shows the range around the
  // peduncle limit where the choice is made (lines above are clipped).
  const double d_max = *std::max_element(c.mahalanobis.begin(), c.mahalanobis.end());
  const double d_top =
      std::max(c.max_mahalanobis * kLimitHeadroom, std::min(d_max, c.max_mahalanobis * kMaxShownLimits));
  vtkAxis* bottom = chart->GetAxis(vtkAxis::BOTTOM);
  bottom->SetBehavior(vtkAxis::FIXED);
  bottom->SetRange(-0.5, n - 0.5);
  vtkAxis* left = chart->GetAxis(vtkAxis::LEFT);
  left->SetBehavior(vtkAxis::FIXED);
  left->SetRange(0, d_top > 0 ? d_top : 1);
  double mm_top = std::max(c.mu_w_mm + c.sigma_w_mm, c.mu_d_mm + c.sigma_d_mm);
  for (int i = 0; i < n; ++i) mm_top = std::max({mm_top, c.width_mm[i], c.distance_mm[i]});
  vtkAxis* right = chart->GetAxis(vtkAxis::RIGHT);
  right->SetBehavior(vtkAxis::FIXED);
  right->SetRange(0, mm_top * kMmHeadroom);
  band(chart, t, "w_lo", "w_hi", rgb8(0, 160, 60), "mu_w +/- sigma_w");
  band(chart, t, "d_lo", "d_hi", rgb8(255, 140, 0), "mu_d +/- sigma_d");
  line(chart, t, "w", rgb8(0, 140, 50), 1)->SetLabel("w(n) mm");
  line(chart, t, "d", rgb8(230, 120, 0), 1)->SetLabel("d(n) mm");
  vtkPlot* threshold = line(chart, t, "threshold", rgb8(120, 120, 120), 0);
  threshold->GetPen()->SetLineType(vtkPen::DASH_LINE);
  threshold->SetLabel("peduncle limit");
  line(chart, t, "D", rgb8(30, 60, 200), 0)->SetLabel("D(n)");
  markers(chart, c, c.local_minima, rgb8(30, 60, 200), vtkPlotPoints::CIRCLE, kMinimumMarker, "local minima");
  if (c.chosen >= 0)
    markers(chart, c, {c.chosen}, palette::cutMarker(), vtkPlotPoints::DIAMOND, kChosenMarker, "chosen");
}

// A context scene in a plain off-screen window. (vtkContextView would also
// make an X interactor, whose initialisation on an off-screen window
// crashes intermittently in XSync.)
struct ChartWindow {
  vtkSmartPointer<vtkRenderWindow> window = vtkSmartPointer<vtkRenderWindow>::New();
  vtkSmartPointer<vtkRenderer> renderer = vtkSmartPointer<vtkRenderer>::New();
  vtkSmartPointer<vtkContextActor> actor = vtkSmartPointer<vtkContextActor>::New();
  ~ChartWindow() { window->Finalize(); }
};

std::unique_ptr<ChartWindow> makeView(const std::vector<CurveData>& curves, int width, int height) {
  if (width < 1 || height < 1) throw InputError("--size", "invalid image size for the curve");
  ensureDisplay();
  auto view = std::make_unique<ChartWindow>();
  view->renderer->SetBackground(1, 1, 1);
  view->renderer->SetBackgroundAlpha(1.0);
  view->window->SetOffScreenRendering(1);
  view->window->SetMultiSamples(0);
  view->window->SetSize(width, height);
  view->window->AddRenderer(view->renderer);
  view->renderer->AddActor(view->actor);
  vtkContextScene* scene = view->actor->GetScene();
  scene->SetRenderer(view->renderer);
  const int n = std::max<int>(1, static_cast<int>(curves.size()));
  const float w = float(width) / static_cast<float>(n);
  for (int i = 0; i < static_cast<int>(curves.size()); ++i)
    addChart(scene, curves[i], vtkRectf(w * static_cast<float>(i), 0.f, w, float(height)));
  return view;
}
}  // namespace

Image renderCurveImage(const std::vector<CurveData>& curves, int width, int height) {
  auto view = makeView(curves, width, height);
  view->window->Render();
  return grabWindow(view->window);
}

void renderCurveFile(const std::vector<CurveData>& curves, int width, int height, const std::string& file) {
  if (isVectorFile(file)) {
    auto view = makeView(curves, width, height);
    view->window->Render();
    exportVector(view->window, file);
    return;
  }
  checkRasterName(file);
  writePng(renderCurveImage(curves, width, height), file);
}

}  // namespace cutpoint::scene
