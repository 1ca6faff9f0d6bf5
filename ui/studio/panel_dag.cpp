// The DAG panel: the slice graph of one target and direction as the paper
// draws it (Figs. 9 and 10), from the GUI-free layout (scene/dag_layout.h):
// slices as rows with the fruit's end at the bottom, nodes as circles in
// their role colours, edges, the longest paths and the kept one in bold.
// Hovering a node shows w, d and D and highlights it in the 3D view;
// clicking selects it there; a node selected in the 3D view is ringed here.
#include <algorithm>
#include <cmath>

#include "cutpoint/scene/curve.h"
#include "cutpoint/scene/scene_builder.h"
#include "cutpoint/studio/panel_util.h"

namespace cutpoint::studio {
using scene::PickId;
using scene::PickKind;

namespace {
constexpr float kMinScale = 12.f, kMaxScale = 34.f;  // pixels per layout unit (row spacing)
constexpr float kMinRadius = 3.f;                    // pixels
constexpr double kMarginUnits = 0.7, kRowLabelUnits = 1.3;
constexpr float kEdgeWidth = 1.f, kPathWidth = 2.f, kKeptWidth = 4.5f, kRingWidth = 2.5f;
constexpr float kMinRowLabelSpacing = 14.f;  // pixels between slice numbers
constexpr float kRowLabelGapPx = 8.f;        // between a slice number and the row's first node
const ImU32 kOutline = IM_COL32(20, 20, 20, 255);
const ImU32 kHoverRing = IM_COL32(255, 255, 255, 255);

// Layout units to window pixels: y up in the layout, down on the screen.
struct DagPixels {
  Eigen::Vector2f origin;
  float scale;
  ImVec2 operator()(const Eigen::Vector2d& p) const {
    return ImVec2(origin.x() + static_cast<float>(p.x()) * scale, origin.y() - static_cast<float>(p.y()) * scale);
  }
};

// The colour key, in the colours it explains.
void drawDagKey() {
  static const char* const kRoles[] = {"other", "peduncle", "stem", "fruit", "calyx"};
  for (int r = 0; r < 5; ++r) {
    ImGui::SameLine();
    ImGui::TextColored(toVec4(scene::palette::role(r)), "%s", kRoles[r]);
  }
  ImGui::SameLine();
  ImGui::TextColored(toVec4(scene::palette::keptPath()), "kept path");
}

// Slice numbers, thinned so they do not run into each other.
void drawDagRowLabels(ImDrawList* draw, const scene::DagLayout& layout, const DagPixels& pixel, double lo_x) {
  const int every = std::max(1, static_cast<int>(std::ceil(kMinRowLabelSpacing / pixel.scale)));
  for (const scene::DagNodeLayout& n : layout.nodes)
    if (n.column == 0 && n.row % every == 0) {
      const ImVec2 p = pixel(Eigen::Vector2d(lo_x, n.position.y()));
      draw->AddText(ImVec2(p.x, p.y - ImGui::GetFontSize() * 0.5f), IM_COL32(170, 170, 170, 255),
                    ("s" + std::to_string(n.slice)).c_str());
    }
}

// Edges under the nodes, the kept path last (bold).
void drawDagEdges(ImDrawList* draw, const scene::DagLayout& layout, const DagPixels& pixel) {
  for (int pass = 0; pass < 3; ++pass)
    for (const scene::DagEdgeLayout& e : layout.edges) {
      const int kind = e.on_kept_path ? 2 : e.on_longest_path ? 1 : 0;
      if (kind != pass) continue;
      const ImU32 color = kind == 2   ? toU32(scene::palette::keptPath())
                          : kind == 1 ? toU32(scene::palette::path(), 0.9f)
                                      : IM_COL32(150, 150, 150, 160);
      draw->AddLine(pixel(layout.nodes[e.from].position), pixel(layout.nodes[e.to].position), color,
                    kind == 2   ? kKeptWidth
                    : kind == 1 ? kPathWidth
                                : kEdgeWidth);
    }
}

// The node under the mouse, -1 for none.
int dagNodeUnderMouse(const scene::DagLayout& layout, const DagPixels& pixel, float radius) {
  const ImVec2 m = ImGui::GetIO().MousePos;
  const Eigen::Vector2d at((m.x - pixel.origin.x()) / pixel.scale, (pixel.origin.y() - m.y) / pixel.scale);
  int under_mouse = layout.nodeAt(at);
  if (under_mouse < 0) {  // small circles: within the drawn radius counts too
    double best = radius / pixel.scale;
    for (const scene::DagNodeLayout& n : layout.nodes)
      if ((n.position - at).norm() <= best) best = (n.position - at).norm(), under_mouse = n.node;
  }
  return under_mouse;
}

void drawDagNodes(ImDrawList* draw, const scene::DagLayout& layout, const DagPixels& pixel, float radius, int selected,
                  int under_mouse) {
  for (const scene::DagNodeLayout& n : layout.nodes) {
    const ImVec2 c = pixel(n.position);
    draw->AddCircleFilled(c, radius, toU32(scene::palette::role(n.role)));
    draw->AddCircle(c, radius, kOutline, 0, 1.f);
    if (n.chosen) draw->AddCircle(c, radius + 3.f, toU32(scene::palette::cutMarker()), 0, kRingWidth);
    if (n.node == selected) draw->AddCircle(c, radius + 5.f, toU32(scene::palette::selection()), 0, kRingWidth + 1.f);
    if (n.node == under_mouse) draw->AddCircle(c, radius + 1.5f, kHoverRing, 0, 1.5f);
  }
}
}  // namespace

std::optional<Eigen::Vector2f> StudioApp::dagPixelOf(int node) const {
  if (!dag_.drawn || node < 0 || node >= static_cast<int>(dag_.layout.nodes.size())) return std::nullopt;
  const Eigen::Vector2d& p = dag_.layout.nodes[node].position;
  const Eigen::Vector2f px(dag_.origin.x() + static_cast<float>(p.x()) * dag_.scale,
                           dag_.origin.y() - static_cast<float>(p.y()) * dag_.scale);
  if (!dag_.canvas.contains(px.x(), px.y())) return std::nullopt;
  return px;
}

int StudioApp::dagSelectedNode() const {
  if (selection_.kind != PickKind::Node || selection_.target != dag_.layout.target ||
      selection_.direction != dag_.layout.direction)
    return -1;
  return selection_.index >= 0 && selection_.index < static_cast<int>(dag_.layout.nodes.size()) ? selection_.index : -1;
}

// The selected target and the direction of the selection (else the one the
// 3D view shows); without a selection, the curve panel's target. Lays out
// their graph when it changed; returns the target.
int StudioApp::updateDagLayout() {
  int target = selection_.target >= 0 ? selection_.target : curve_target_;
  if (target < 0 || target >= static_cast<int>(trace_->targets.size())) target = scene::defaultCurveTarget(*trace_);
  int direction = selection_.target == target && selection_.direction >= 0
                      ? selection_.direction
                      : scene::shownDirection(*trace_, target, view_.buildOptions());
  if (dag_.trace != trace_.get() || dag_.target != target || dag_.direction != direction) {
    dag_.trace = trace_.get();
    dag_.target = target;
    dag_.direction = direction;
    dag_.layout = target >= 0 ? scene::layoutDag(*trace_, target, direction) : scene::DagLayout{};
  }
  return target;
}

// The graph in a scrolling child window: fitted to it between kMinScale and
// kMaxScale, centred when it fits; hover and click on the nodes.
void StudioApp::drawDagCanvas() {
  const scene::DagLayout& layout = dag_.layout;
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  ImGui::BeginChild("##dag_canvas", ImVec2(avail.x, std::max(avail.y, 20.f)), false,
                    ImGuiWindowFlags_HorizontalScrollbar);
  const ImVec2 view = ImGui::GetContentRegionAvail();
  double lo_x = layout.min.x() - kMarginUnits - kRowLabelUnits;
  const double hi_x = layout.max.x() + kMarginUnits;
  const double lo_y = layout.min.y() - kMarginUnits, hi_y = layout.max.y() + kMarginUnits;
  const float fit = static_cast<float>(std::min(view.x / (hi_x - lo_x), view.y / (hi_y - lo_y)));
  const float scale = std::clamp(fit, kMinScale, kMaxScale);
  // The slice numbers need their width in pixels, whatever the scale.
  const double label_units = (ImGui::CalcTextSize("s000").x + kRowLabelGapPx) / scale;
  lo_x = std::min(lo_x, layout.min.x() - layout.node_radius - label_units);
  const ImVec2 content(static_cast<float>((hi_x - lo_x) * scale), static_cast<float>((hi_y - lo_y) * scale));
  const ImVec2 top_left = ImGui::GetCursorScreenPos();
  // Centred when it fits.
  const float pad_x = std::max(0.f, (view.x - content.x) * 0.5f), pad_y = std::max(0.f, (view.y - content.y) * 0.5f);
  dag_.scale = scale;
  dag_.origin = Eigen::Vector2f(top_left.x + pad_x - static_cast<float>(lo_x) * scale,
                                top_left.y + pad_y + static_cast<float>(hi_y) * scale);
  const DagPixels pixel{dag_.origin, scale};
  ImGui::InvisibleButton("##graph", ImVec2(std::max(content.x + pad_x, 1.f), std::max(content.y + pad_y, 1.f)));
  const bool hovered = ImGui::IsItemHovered();
  const bool clicked = ImGui::IsItemClicked(ImGuiMouseButton_Left);
  ImDrawList* draw = ImGui::GetWindowDrawList();

  // A node selected elsewhere is scrolled into view once.
  const int selected = dagSelectedNode();
  if (selected >= 0 && selected != dag_.scrolled_to) {
    const float y = static_cast<float>((hi_y - layout.nodes[selected].position.y()) * scale);
    ImGui::SetScrollY(std::max(0.f, y - view.y * 0.5f));
  }
  dag_.scrolled_to = selected;
  const ImVec2 clip_pos = ImGui::GetWindowPos(), clip_size = ImGui::GetWindowSize();
  dag_.canvas = {clip_pos.x, clip_pos.y, clip_size.x, clip_size.y};

  drawDagRowLabels(draw, layout, pixel, lo_x);
  drawDagEdges(draw, layout, pixel);
  const float radius = std::max(kMinRadius, static_cast<float>(layout.node_radius) * scale);
  const int under_mouse = hovered ? dagNodeUnderMouse(layout, pixel, radius) : -1;
  drawDagNodes(draw, layout, pixel, radius, selected, under_mouse);
  dag_.drawn = true;
  if (under_mouse >= 0) {
    const PickId id{PickKind::Node, under_mouse, layout.target, layout.direction};
    hovered_ = id;  // the 3D view highlights it
    ImGui::SetTooltip("%s", scene::dagNodeSummary(layout, under_mouse).c_str());
    if (clicked) select(id);
  }
  ImGui::EndChild();
}

void StudioApp::drawDagPanel() {
  placeNextWindow(layout_.dag, layout_.relayout);
  ImGui::Begin("DAG", nullptr, ImGuiWindowFlags_NoScrollbar);
  dag_.drawn = false;
  if (!trace_) {
    ImGui::TextDisabled("no detection yet");
    ImGui::End();
    return;
  }
  const int target = updateDagLayout();
  const scene::DagLayout& layout = dag_.layout;
  if (layout.empty()) {
    ImGui::TextDisabled(target < 0 ? "no target" : "T%d has no slice graph", target);
    ImGui::End();
    return;
  }
  ImGui::Text("T%d %s: %zu nodes, %d slices", layout.target, layout.direction_name.c_str(), layout.nodes.size(),
              layout.rows);
  drawDagKey();
  drawDagCanvas();
  ImGui::End();
}

}  // namespace cutpoint::studio
