// The Labels tab, the label tools' mouse and keys in the 3D view, and the
// labels drawn over it. The state and the edits are the LabelSession's
// (label_session.h); this file turns ImGui input into its calls and draws it.
#include <GLFW/glfw3.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "cutpoint/io/errors.h"
#include "cutpoint/studio/inspect.h"
#include "cutpoint/studio/panel_util.h"

namespace cutpoint::studio {
namespace fs = std::filesystem;

namespace {
constexpr int kMaxSamplesDrawn = 20000;  // colour samples drawn over the view (evenly thinned)
const ImU32 kFruitTopColor = IM_COL32(255, 150, 40, 255);
const ImU32 kCenterlineColor = IM_COL32(255, 235, 60, 255);
const ImU32 kWidthColor = IM_COL32(60, 220, 255, 255);
const ImU32 kCutColor = IM_COL32(255, 60, 200, 255);
const ImU32 kTomatoSample = IM_COL32(255, 40, 40, 200);
const ImU32 kBackgroundSample = IM_COL32(60, 120, 255, 200);

std::string mmText(double metres) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f mm", metres * 1000.0);
  return buf;
}
}  // namespace

void StudioApp::openLabelsForCapture() {
  closeLabels();
  if (capture_.empty() || !trace_ || !trace_->cloud) return;
  labels_.open(capture_, static_cast<std::int64_t>(trace_->cloud->size()));
}

void StudioApp::closeLabels() {
  labels_.close();
  refreshDatasetLabels();
}

void StudioApp::saveLabels() {
  if (labels_.save()) refreshDatasetLabels();
}

void StudioApp::refreshDatasetLabels() {
  for (DatasetEntry& e : dataset_.entries) {
    const std::string file = labelsPathForCapture(e.file);
    std::error_code ec;
    e.labelled_targets = -1;
    if (!fs::exists(file, ec)) continue;
    try {
      e.labelled_targets = static_cast<int>(loadLabels(file).targets.size());
    } catch (const std::exception&) {
      e.labelled_targets = 0;
    }
  }
}

bool StudioApp::handleLabelMouse() {
  if (!trace_) return false;
  const ImGuiIO& io = ImGui::GetIO();
  const bool hovered = ImGui::IsWindowHovered() && layout_.view.contains(io.MousePos.x, io.MousePos.y);
  return labels_.viewPointer(leftButtonAt(io.MousePos.x, io.MousePos.y, hovered), *trace_,
                             {view_.camera(), view_.width(), view_.height()},
                             Eigen::Vector2f(layout_.view.x, layout_.view.y),
                             [this](const Eigen::Vector3f& world) { return windowPixelOf(world); });
}

void StudioApp::handleLabelShortcuts() {
  if (!labels_.document()) return;
  const ImGuiIO& io = ImGui::GetIO();
  if (io.WantTextInput) return;
  const bool ctrl = io.KeyCtrl;
  if (ctrl && ImGui::IsKeyPressed(GLFW_KEY_Z, false)) {
    if (io.KeyShift ? labels_.redo() : labels_.undo()) status_.text = io.KeyShift ? "redo" : "undo";
    labels_.clearSelectedPoint();
  }
  if (ctrl && ImGui::IsKeyPressed(GLFW_KEY_Y, false) && labels_.redo()) status_.text = "redo";
  if (ctrl && ImGui::IsKeyPressed(GLFW_KEY_S, false)) saveLabels();
  if (labels_.selectedPoint() &&
      (ImGui::IsKeyPressed(GLFW_KEY_DELETE, false) || ImGui::IsKeyPressed(GLFW_KEY_BACKSPACE, false)))
    labels_.deleteSelectedPoint();
  if (labels_.widthStart() && ImGui::IsKeyPressed(GLFW_KEY_ESCAPE, false)) labels_.cancelWidth();
  labels_.clampActiveTarget();
}

void StudioApp::drawLabelOverlay(ImDrawList* draw) {
  const CaptureLabels* shown = labels_.shownLabels();
  if (!shown) return;
  const CaptureLabels& labels = *shown;
  draw->PushClipRect(ImVec2(layout_.view.x, layout_.view.y),
                     ImVec2(layout_.view.x + layout_.view.w, layout_.view.y + layout_.view.h), true);
  auto at = [&](const LabelPoint& p) -> std::optional<ImVec2> {
    // While a handle is dragged its preview stands in for it.
    const auto px = windowPixelOf(p.position.cast<float>());
    if (!px) return std::nullopt;
    return ImVec2(px->x(), px->y());
  };
  auto pointOf = [&](const LabelPoint& p, const PointRef& ref) -> std::optional<ImVec2> {
    const auto& drag = labels_.draggedHandle();
    const auto& preview = labels_.handlePreview();
    if (drag && preview && drag->target == ref.target && drag->role == ref.role && drag->item == ref.item &&
        drag->end == ref.end)
      return at(*preview);
    return at(p);
  };
  // Colour samples first (under the handles).
  if (trace_ && trace_->cloud && !labels.color_samples.empty()) {
    const int stride = std::max<int>(1, static_cast<int>(labels.color_samples.size()) / kMaxSamplesDrawn);
    int k = 0;
    for (const auto& [index, cls] : labels.color_samples) {
      if (k++ % stride != 0 || index >= trace_->cloud->size()) continue;
      if (auto p = windowPixelOf(trace_->cloud->points[index]))
        draw->AddRectFilled(ImVec2(p->x() - 1, p->y() - 1), ImVec2(p->x() + 1, p->y() + 1),
                            cls == SampleClass::Tomato ? kTomatoSample : kBackgroundSample);
    }
  }
  for (int t = 0; t < static_cast<int>(labels.targets.size()); ++t) {
    const LabelledTarget& l = labels.targets[t];
    const bool active = t == labels_.activeTarget();
    const float thick = active ? 2.5f : 1.5f;
    std::optional<ImVec2> last;
    for (int i = 0; i < static_cast<int>(l.centerline.size()); ++i) {
      const auto p = pointOf(l.centerline[i], {t, PointRole::Centerline, i, 0});
      if (!p) continue;
      if (last) draw->AddLine(*last, *p, kCenterlineColor, thick);
      draw->AddCircleFilled(*p, 3.f, kCenterlineColor);
      last = p;
    }
    if (last && l.centerline.size() >= 2)
      draw->AddText(ImVec2(last->x + 6, last->y - 16), kCenterlineColor,
                    ("L" + std::to_string(t) + " " + mmText(l.length())).c_str());
    for (int i = 0; i < static_cast<int>(l.widths.size()); ++i) {
      const auto a = pointOf(l.widths[i].a, {t, PointRole::WidthEnd, i, 0});
      const auto b = pointOf(l.widths[i].b, {t, PointRole::WidthEnd, i, 1});
      if (!a || !b) continue;
      draw->AddLine(*a, *b, kWidthColor, thick);
      draw->AddCircle(*a, 4.f, kWidthColor, 12, 2.f);
      draw->AddCircle(*b, 4.f, kWidthColor, 12, 2.f);
      draw->AddText(ImVec2(b->x + 6, b->y), kWidthColor, mmText(l.widths[i].width()).c_str());
    }
    if (l.fruit_top)
      if (const auto p = pointOf(*l.fruit_top, {t, PointRole::FruitTop, 0, 0})) {
        draw->AddCircle(*p, 6.f, kFruitTopColor, 16, thick);
        draw->AddText(ImVec2(p->x + 8, p->y + 2), kFruitTopColor, "top");
      }
    if (l.cutting_point)
      if (const auto p = pointOf(*l.cutting_point, {t, PointRole::CuttingPoint, 0, 0})) {
        draw->AddLine(ImVec2(p->x - 6, p->y - 6), ImVec2(p->x + 6, p->y + 6), kCutColor, 2.5f);
        draw->AddLine(ImVec2(p->x - 6, p->y + 6), ImVec2(p->x + 6, p->y - 6), kCutColor, 2.5f);
      }
  }
  if (labels_.selectedPoint())
    if (const LabelPoint* p = findPoint(labels, *labels_.selectedPoint()))
      if (const auto q = at(*p)) draw->AddCircle(*q, 9.f, IM_COL32(255, 255, 255, 255), 16, 2.f);
  if (labels_.widthStart())
    if (const auto p = at(*labels_.widthStart())) {
      draw->AddCircle(*p, 4.f, kWidthColor, 12, 2.f);
      const ImVec2 m = ImGui::GetIO().MousePos;
      if (layout_.view.contains(m.x, m.y)) draw->AddLine(*p, m, kWidthColor, 1.f);
    }
  const ImVec2 m = ImGui::GetIO().MousePos;
  const ImU32 brush_color = labels_.brushClass() == SampleClass::Tomato ? kTomatoSample : kBackgroundSample;
  if (labels_.panel().tab_open && labels_.tool() == LabelTool::Brush && layout_.view.contains(m.x, m.y))
    draw->AddCircle(m, labels_.brushRadiusPx(), brush_color, 32, 1.5f);
  if (const auto r0 = labels_.rectangleStart())
    draw->AddRect(ImVec2(std::min(r0->x(), m.x), std::min(r0->y(), m.y)),
                  ImVec2(std::max(r0->x(), m.x), std::max(r0->y(), m.y)), brush_color, 0.f, 0, 1.5f);
  draw->PopClipRect();
}

// The labels file, save, undo / redo and the show toggle.
void StudioApp::drawLabelsFileRow(const AnnotationDocument& doc) {
  ImGui::TextDisabled("%s%s", fs::path(doc.labelsFile()).filename().c_str(), doc.dirty() ? " (unsaved)" : "");
  if (doc.recovered()) ImGui::TextColored(ImVec4(1, 0.8f, 0.3f, 1), "recovered from the journal");
  if (!doc.recoveryNote().empty()) ImGui::TextWrapped("%s", doc.recoveryNote().c_str());
  if (ImGui::Button("Save (Ctrl+S)")) saveLabels();
  ImGui::SameLine();
  ImGui::BeginDisabled(!doc.canUndo());
  if (ImGui::Button("Undo")) labels_.undo();
  ImGui::EndDisabled();
  if (doc.canUndo() && ImGui::IsItemHovered()) ImGui::SetTooltip("Ctrl+Z: %s", doc.undoDescription().c_str());
  ImGui::SameLine();
  ImGui::BeginDisabled(!doc.canRedo());
  if (ImGui::Button("Redo")) labels_.redo();
  ImGui::EndDisabled();
  if (doc.canRedo() && ImGui::IsItemHovered()) ImGui::SetTooltip("Ctrl+Shift+Z: %s", doc.redoDescription().c_str());
  ImGui::SameLine();
  bool show = labels_.showLabels();
  if (ImGui::Checkbox("show", &show)) labels_.setShowLabels(show);
}

// The tool on the left button, the brush's class and radius, the sample counts.
void StudioApp::drawLabelToolPicker(const CaptureLabels& labels) {
  ImGui::TextDisabled("Tool (left button in the view; right drag orbits)");
  const LabelTool tools[] = {LabelTool::None,         LabelTool::FruitTop, LabelTool::Centerline, LabelTool::Width,
                             LabelTool::CuttingPoint, LabelTool::Brush,    LabelTool::Rectangle};
  for (int i = 0; i < 7; ++i) {
    if (i % 4 != 0) ImGui::SameLine();
    if (ImGui::RadioButton(labelToolName(tools[i]), labels_.tool() == tools[i])) labels_.setTool(tools[i]);
  }
  const LabelTool tool = labels_.tool();
  if (tool == LabelTool::Brush || tool == LabelTool::Rectangle) {
    const SampleClass brush = labels_.brushClass();
    int c = brush == SampleClass::Tomato ? 0 : brush == SampleClass::Background ? 1 : 2;
    ImGui::RadioButton("tomato", &c, 0);
    ImGui::SameLine();
    ImGui::RadioButton("background", &c, 1);
    ImGui::SameLine();
    ImGui::RadioButton("erase", &c, 2);
    labels_.setBrushClass(c == 0 ? SampleClass::Tomato : c == 1 ? SampleClass::Background : SampleClass::None);
    float radius = labels_.brushRadiusPx();
    if (tool == LabelTool::Brush && ImGui::SliderFloat("radius", &radius, 2.f, 60.f, "%.0f px"))
      labels_.setBrushRadiusPx(radius);
  }
  if (labels_.widthStart()) ImGui::TextColored(ImVec4(0.3f, 0.9f, 1, 1), "width: click the other side (Esc cancels)");
  ImGui::Text("colour samples: %zu tomato, %zu background", labels.countSamples(SampleClass::Tomato),
              labels.countSamples(SampleClass::Background));
}

// New / delete / from detection, and a row per labelled target.
void StudioApp::drawLabelTargetList(const CaptureLabels& labels) {
  if (ImGui::Button("New target")) labels_.addTarget(LabelledTarget{});
  ImGui::SameLine();
  ImGui::BeginDisabled(labels_.activeTarget() < 0);
  if (ImGui::Button("Delete target")) labels_.deleteActiveTarget();
  ImGui::EndDisabled();
  if (trace_ && !trace_->targets.empty()) {
    ImGui::SameLine();
    if (ImGui::BeginCombo("##from_detection", "from detection", ImGuiComboFlags_NoArrowButton)) {
      for (int t = 0; t < static_cast<int>(trace_->targets.size()); ++t)
        if (ImGui::Selectable(targetSummary(*trace_, t).c_str())) labels_.addTarget(labelFromDetection(*trace_, t));
      ImGui::EndCombo();
    }
  }
  const auto& targets = labels.targets;
  for (int t = 0; t < static_cast<int>(targets.size()); ++t) {
    const LabelledTarget& l = targets[t];
    const auto w = l.meanWidth();
    char line[200];
    std::snprintf(line, sizeof line, "L%d  length %s  width %s (%zu)  %s%s%s", t, mmText(l.length()).c_str(),
                  w ? mmText(*w).c_str() : "-", l.widths.size(), l.fruit_top ? "top " : "",
                  l.cutting_point ? "cut" : "", l.peduncle_visible ? "" : "  peduncle not visible");
    ImGui::PushID(t);
    if (ImGui::Selectable(line, t == labels_.activeTarget())) labels_.setActiveTarget(t);
    const std::string missing = missingForGroundTruth(l);
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("%s", !l.peduncle_visible ? "peduncle not visible: left out of the ground truth"
                              : missing.empty()   ? "complete: usable as ground truth"
                                                  : ("missing: " + missing).c_str());
    ImGui::PopID();
  }
}

// The active target's note, visibility and widths.
void StudioApp::drawActiveLabelTarget(const CaptureLabels& labels) {
  const auto& targets = labels.targets;
  const int active = labels_.activeTarget();
  if (active < 0 || active >= static_cast<int>(targets.size())) return;
  const LabelledTarget& l = targets[active];
  char* note = labels_.panel().note;
  constexpr std::size_t kNoteSize = sizeof labels_.panel().note;
  if (ImGui::IsWindowAppearing() || std::string(note) != l.note)
    if (!ImGui::IsAnyItemActive()) std::snprintf(note, kNoteSize, "%s", l.note.c_str());
  ImGui::SetNextItemWidth(-1);
  if (ImGui::InputTextWithHint("##note", "note (Enter)", note, kNoteSize, ImGuiInputTextFlags_EnterReturnsTrue))
    labels_.apply(edits::SetNote{active, note});
  // A ripe truss whose peduncle cannot be seen: labelled, but no ground truth for a cut.
  bool not_visible = !l.peduncle_visible;
  if (ImGui::Checkbox("peduncle not visible", &not_visible)) labels_.setPeduncleVisible(active, !not_visible);
  for (std::size_t i = 0; i < l.widths.size(); ++i)
    ImGui::BulletText("width %zu: %s%s", i, mmText(l.widths[i].width()).c_str(),
                      l.widths[i].a.estimated || l.widths[i].b.estimated ? " (depth estimated)" : "");
}

// The selected labelled point: delete it or relabel it.
void StudioApp::drawSelectedLabelPoint(const CaptureLabels& labels) {
  const auto& selected = labels_.selectedPoint();
  if (!selected) return;
  const LabelPoint* p = findPoint(labels, *selected);
  if (!p) return;
  ImGui::Separator();
  static const char* roles[] = {"fruit top", "centreline point", "width end", "cutting point"};
  ImGui::Text("selected: L%d %s (point %lld)", selected->target, roles[static_cast<int>(selected->role)],
              static_cast<long long>(p->index));
  if (ImGui::SmallButton("delete (Del)")) {
    labels_.deleteSelectedPoint();
  } else {
    // Relabel: the same picked point becomes the target's fruit top or cutting point.
    const LabelPoint copy = *p;
    const int t = selected->target;
    ImGui::SameLine();
    if (ImGui::SmallButton("as cutting point"))
      labels_.apply(edits::SetPoint{{t, PointRole::CuttingPoint, 0, 0}, copy});
    ImGui::SameLine();
    if (ImGui::SmallButton("as fruit top")) labels_.apply(edits::SetPoint{{t, PointRole::FruitTop, 0, 0}, copy});
  }
}

void StudioApp::drawLabelsTab() {
  if (!labels_.document()) {
    const std::string& error = labels_.openError();
    ImGui::TextWrapped("%s", error.empty() ? "Open a capture to label it." : error.c_str());
    return;
  }
  const AnnotationDocument& doc = *labels_.document();
  drawLabelsFileRow(doc);
  ImGui::Separator();
  drawLabelToolPicker(doc.labels());
  ImGui::Separator();
  drawLabelTargetList(doc.labels());
  drawActiveLabelTarget(doc.labels());
  drawSelectedLabelPoint(doc.labels());
}

}  // namespace cutpoint::studio
