// The Mahalanobis curves of the selected target, one column per search
// direction: D(n) (log scale, coloured by node role), w(n) and d(n) along
// the kept path with their mu +/- sigma bands, the local minima the hill
// climbing reached and the node it chose. Hovering a point highlights that
// node in the 3D view; clicking selects it.
#include <algorithm>
#include <cmath>

#include "cutpoint/scene/scene_builder.h"
#include "cutpoint/studio/inspect.h"
#include "cutpoint/studio/panel_util.h"

namespace cutpoint::studio {
using scene::PickId;
using scene::PickKind;

namespace {
constexpr float kPad = 6.f;
constexpr float kLabelWidth = 58.f;

struct Axis {
  double lo = 0, hi = 1;
  double clampTo(double v) const { return std::clamp(v, lo, hi); }
};

float xOf(const Rect& a, int i, int n) {
  const float x0 = a.x + kLabelWidth, w = a.w - kLabelWidth - kPad;
  return n <= 1 ? x0 + w * 0.5f : x0 + w * static_cast<float>(i) / static_cast<float>(n - 1);
}
float yOf(const Rect& a, const Axis& axis, double v) {
  const double t = (axis.clampTo(v) - axis.lo) / std::max(1e-12, axis.hi - axis.lo);
  return a.y + a.h - kPad - static_cast<float>(t) * (a.h - 2 * kPad);
}

void frameAndLabel(ImDrawList* dl, const Rect& a, const char* label, double top_value, const char* unit) {
  dl->AddRectFilled(ImVec2(a.x + kLabelWidth - 2, a.y), ImVec2(a.x + a.w, a.y + a.h), IM_COL32(30, 30, 34, 255));
  dl->AddRect(ImVec2(a.x + kLabelWidth - 2, a.y), ImVec2(a.x + a.w, a.y + a.h), IM_COL32(80, 80, 90, 255));
  dl->AddText(ImVec2(a.x + 2, a.y + a.h * 0.5f - 7), IM_COL32(220, 220, 220, 255), label);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g%s", top_value, unit);
  dl->AddText(ImGui::GetFont(), ImGui::GetFontSize() * 0.8f, ImVec2(a.x + 2, a.y + 1), IM_COL32(150, 150, 150, 255),
              buf);
}

void band(ImDrawList* dl, const Rect& a, const Axis& axis, double mu, double sigma, ImU32 fill, ImU32 line) {
  const float y_hi = yOf(a, axis, mu + sigma), y_lo = yOf(a, axis, mu - sigma), y_mu = yOf(a, axis, mu);
  dl->AddRectFilled(ImVec2(a.x + kLabelWidth, y_hi), ImVec2(a.x + a.w - 1, y_lo), fill);
  dl->AddLine(ImVec2(a.x + kLabelWidth, y_mu), ImVec2(a.x + a.w - 1, y_mu), line);
}

void series(ImDrawList* dl, const Rect& a, const Axis& axis, const std::vector<double>& ys, ImU32 color) {
  const int n = static_cast<int>(ys.size());
  for (int i = 1; i < n; ++i)
    dl->AddLine(ImVec2(xOf(a, i - 1, n), yOf(a, axis, ys[i - 1])), ImVec2(xOf(a, i, n), yOf(a, axis, ys[i])), color,
                1.5f);
}
}  // namespace

void StudioApp::drawCurve(const scene::CurveData& c, Rect area) {
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const int n = static_cast<int>(c.nodes.size());
  const float title_h = ImGui::GetTextLineHeightWithSpacing();
  char title[160];
  std::snprintf(title, sizeof title, "%s  %s", c.direction_name.c_str(),
                c.empty()    ? "(no path)"
                : c.accepted ? "accepted"
                             : ("rejected: " + c.reason).c_str());
  dl->PushClipRect(ImVec2(area.x, area.y), ImVec2(area.x + area.w, area.y + title_h), true);
  dl->AddText(ImVec2(area.x + kLabelWidth, area.y),
              c.accepted ? IM_COL32(140, 240, 140, 255) : IM_COL32(255, 160, 130, 255), title);
  dl->PopClipRect();
  if (c.empty()) return;
  const float plot_h = (area.h - title_h) / 3.f;
  const Rect rd{area.x, area.y + title_h, area.w, plot_h - 2};
  const Rect rw{area.x, area.y + title_h + plot_h, area.w, plot_h - 2};
  const Rect rdist{area.x, area.y + title_h + 2 * plot_h, area.w, plot_h - 2};

  // D on log10(1 + D): far-off nodes have huge D, the minimum must stay readable.
  std::vector<double> logd(n);
  for (int i = 0; i < n; ++i) logd[i] = std::log10(1.0 + std::max(0.0, c.mahalanobis[i]));
  const double dmax = std::max(*std::max_element(c.mahalanobis.begin(), c.mahalanobis.end()), c.max_mahalanobis);
  const Axis ad{0, std::log10(1.0 + dmax) * 1.05};
  const double wmax = std::max(*std::max_element(c.width_mm.begin(), c.width_mm.end()), c.mu_w_mm + 2 * c.sigma_w_mm);
  const Axis aw{0, wmax * 1.1};
  const double distmax =
      std::max(*std::max_element(c.distance_mm.begin(), c.distance_mm.end()), c.mu_d_mm + 2 * c.sigma_d_mm);
  const Axis adist{0, distmax * 1.1};

  frameAndLabel(dl, rd, "D (log)", dmax, "");
  frameAndLabel(dl, rw, "w mm", aw.hi, "");
  frameAndLabel(dl, rdist, "d mm", adist.hi, "");
  const float y_thr = yOf(rd, ad, std::log10(1.0 + c.max_mahalanobis));
  dl->AddLine(ImVec2(rd.x + kLabelWidth, y_thr), ImVec2(rd.x + rd.w - 1, y_thr), IM_COL32(255, 200, 60, 160));
  band(dl, rw, aw, c.mu_w_mm, c.sigma_w_mm, IM_COL32(90, 160, 255, 45), IM_COL32(90, 160, 255, 140));
  band(dl, rdist, adist, c.mu_d_mm, c.sigma_d_mm, IM_COL32(90, 220, 160, 45), IM_COL32(90, 220, 160, 140));
  series(dl, rd, ad, logd, IM_COL32(235, 235, 235, 255));
  series(dl, rw, aw, c.width_mm, IM_COL32(120, 180, 255, 255));
  series(dl, rdist, adist, c.distance_mm, IM_COL32(120, 230, 170, 255));

  // D points coloured by node role (the same palette as the DAG glyphs).
  const DirectionTrace* dir = nullptr;
  if (trace_ && c.target >= 0 && c.target < static_cast<int>(trace_->targets.size()) && c.direction >= 0 &&
      c.direction < static_cast<int>(trace_->targets[c.target].directions.size()))
    dir = &trace_->targets[c.target].directions[c.direction];
  for (int i = 0; i < n; ++i) {
    int role = 0;
    if (dir && c.nodes[i] >= 0 && c.nodes[i] < static_cast<int>(dir->node_roles.size()))
      role = static_cast<int>(dir->node_roles[c.nodes[i]]);
    dl->AddCircleFilled(ImVec2(xOf(rd, i, n), yOf(rd, ad, logd[i])), 2.5f, toU32(scene::palette::role(role)));
  }
  for (int m : c.local_minima)
    if (m >= 0 && m < n)
      dl->AddCircle(ImVec2(xOf(rd, m, n), yOf(rd, ad, logd[m])), 5.f, IM_COL32(255, 220, 80, 255), 12, 1.5f);
  auto vline = [&](int i, ImU32 color, float thickness) {
    const float x = xOf(rd, i, n);
    dl->AddLine(ImVec2(x, rd.y), ImVec2(x, rdist.y + rdist.h), color, thickness);
  };
  if (c.chosen >= 0 && c.chosen < n) {
    vline(c.chosen, toU32(scene::palette::cutMarker(), 0.8f), 2.f);
    dl->AddCircleFilled(ImVec2(xOf(rd, c.chosen, n), yOf(rd, ad, logd[c.chosen])), 5.f,
                        toU32(scene::palette::cutMarker()));
  }
  if (selection_.kind == PickKind::Node && selection_.target == c.target && selection_.direction == c.direction)
    for (int i = 0; i < n; ++i)
      if (c.nodes[i] == selection_.index) vline(i, toU32(scene::palette::selection()), 1.5f);

  // Hover and click.
  ImGui::SetCursorScreenPos(ImVec2(area.x + kLabelWidth, area.y + title_h));
  ImGui::PushID(c.direction);
  ImGui::InvisibleButton("##curve",
                         ImVec2(std::max(1.f, area.w - kLabelWidth - kPad), std::max(1.f, area.h - title_h)));
  if (ImGui::IsItemHovered()) {
    const float mx = ImGui::GetIO().MousePos.x;
    const float x0 = xOf(rd, 0, n), x1 = xOf(rd, n - 1, n);
    const int i =
        n <= 1 ? 0
               : std::clamp(
                     static_cast<int>(std::lround((mx - x0) / std::max(1e-3f, x1 - x0) * static_cast<float>(n - 1))), 0,
                     n - 1);
    PickId id;
    id.kind = PickKind::Node;
    id.index = c.nodes[i];
    id.target = c.target;
    id.direction = c.direction;
    hovered_ = id;
    vline(i, IM_COL32(0, 230, 255, 200), 1.f);
    ImGui::SetTooltip(
        "node %d (slice %d)\nD %.3f\nw %.2f mm\nd %.2f mm%s%s", c.nodes[i], c.slices[i], c.mahalanobis[i],
        c.width_mm[i], c.distance_mm[i], i == c.chosen ? "\nchosen" : "",
        std::find(c.local_minima.begin(), c.local_minima.end(), i) != c.local_minima.end() ? "\nlocal minimum" : "");
    if (ImGui::IsItemClicked(0)) select(id);
  }
  ImGui::PopID();
}

void StudioApp::drawCurvesPanel() {
  placeNextWindow(layout_.curves, layout_.relayout);
  ImGui::Begin("Mahalanobis curves", nullptr, ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoScrollWithMouse);
  if (!trace_ || trace_->targets.empty()) {
    ImGui::TextDisabled("no target");
    ImGui::End();
    return;
  }
  const int count = static_cast<int>(trace_->targets.size());
  if (curve_target_ < 0 || curve_target_ >= count) curve_target_ = std::max(0, scene::defaultCurveTarget(*trace_));
  ImGui::SetNextItemWidth(160);
  if (ImGui::BeginCombo("target", ("T" + std::to_string(curve_target_)).c_str())) {
    for (int t = 0; t < count; ++t)
      if (ImGui::Selectable(targetSummary(*trace_, t).c_str(), t == curve_target_)) curve_target_ = t;
    ImGui::EndCombo();
  }
  ImGui::SameLine();
  ImGui::TextDisabled(
      "white D(n), blue w(n), green d(n); bands mu +/- sigma; yellow: D threshold, local minima; magenta: chosen");
  const std::vector<scene::CurveData> curves = scene::curvesFor(*trace_, curve_target_);
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  if (curves.empty()) {
    ImGui::TextDisabled("this target has no search direction");
  } else {
    const float col_w = avail.x / static_cast<float>(curves.size());
    for (std::size_t k = 0; k < curves.size(); ++k)
      drawCurve(curves[k], Rect{origin.x + col_w * static_cast<float>(k), origin.y, col_w - 8.f, avail.y});
  }
  ImGui::End();
}

}  // namespace cutpoint::studio
