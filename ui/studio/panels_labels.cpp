// Labelling (issue 5, item 2): the Labels tab, the tools' mouse handling in
// the 3D view, and the labels drawn over it. Every change is one edit of the
// core's AnnotationDocument, so undo/redo, autosave and the recovery journal
// come from there.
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
constexpr float kHandleRadiusPx = 7.f;   // a press this near a labelled point grabs it
constexpr int kMaxSamplesDrawn = 20000;  // colour samples drawn over the view (evenly thinned)
const ImU32 kFruitTopColour = IM_COL32(255, 150, 40, 255);
const ImU32 kCenterlineColour = IM_COL32(255, 235, 60, 255);
const ImU32 kWidthColour = IM_COL32(60, 220, 255, 255);
const ImU32 kCutColour = IM_COL32(255, 60, 200, 255);
const ImU32 kTomatoSample = IM_COL32(255, 40, 40, 200);
const ImU32 kBackgroundSample = IM_COL32(60, 120, 255, 200);

std::string mmText(double metres) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f mm", metres * 1000.0);
  return buf;
}
}  // namespace

void StudioApp::setLabelTool(LabelTool tool) {
  if (tool != LabelTool::None && tool != tool_) select_labels_tab_ = true;
  tool_ = tool;
  width_first_.reset();
  brushing_ = rect_selecting_ = false;
  brushed_.clear();
}

void StudioApp::openLabelsForCapture() {
  closeLabels();
  if (capture_.empty() || !trace_ || !trace_->cloud) return;
  try {
    labels_doc_ = AnnotationDocument::openForCapture(capture_, static_cast<std::int64_t>(trace_->cloud->size()));
    labels_error_.clear();
    label_target_ = labels_doc_->labels().targets.empty() ? -1 : 0;
    if (labels_doc_->recovered()) status_ = "labels recovered from " + labels_doc_->recoveryFile() + " (unsaved)";
  } catch (const std::exception& e) {
    labels_doc_.reset();
    labels_error_ = e.what();
  }
}

void StudioApp::closeLabels() {
  if (labels_doc_ && labels_doc_->dirty()) {
    try {
      labels_doc_->save();
    } catch (const std::exception& e) {
      error_ = status_ = std::string("labels not saved: ") + e.what();  // the journal keeps them
    }
  }
  labels_doc_.reset();
  label_selected_.reset();
  handle_drag_.reset();
  width_first_.reset();
  refreshDatasetLabels();
}

bool StudioApp::applyLabelEdit(const Edit& edit) {
  if (!labels_doc_) return false;
  try {
    labels_doc_->apply(edit);
  } catch (const std::exception& e) {
    error_ = status_ = std::string("label edit refused: ") + e.what();
    return false;
  }
  if (!labels_doc_->persistError().empty()) error_ = status_ = labels_doc_->persistError();
  const int n = static_cast<int>(labels_doc_->labels().targets.size());
  if (label_target_ >= n) label_target_ = n - 1;
  return true;
}

void StudioApp::saveLabels() {
  if (!labels_doc_) return;
  try {
    labels_doc_->save();
    status_ = "saved " + labels_doc_->labelsFile();
    refreshDatasetLabels();
  } catch (const std::exception& e) {
    error_ = status_ = e.what();
  }
}

void StudioApp::refreshDatasetLabels() {
  for (DatasetEntry& e : dataset_) {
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

ViewGeometry StudioApp::viewGeometry() const { return {view_.camera(), view_.width(), view_.height()}; }

std::optional<LabelPoint> StudioApp::snapUnderCursor() const {
  if (!trace_ || !trace_->cloud) return std::nullopt;
  const ImVec2 m = ImGui::GetIO().MousePos;
  return snapToCloud(*trace_->cloud, viewGeometry(), m.x - view_rect_.x, m.y - view_rect_.y);
}

std::optional<PointRef> StudioApp::handleUnderCursor() const {
  if (!labels_doc_) return std::nullopt;
  const ImVec2 m = ImGui::GetIO().MousePos;
  std::optional<PointRef> best;
  float best_d = kHandleRadiusPx;
  auto consider = [&](const LabelPoint& p, const PointRef& ref) {
    const auto px = windowPixelOf(p.position.cast<float>());
    if (!px) return;
    const float d = std::hypot(px->x() - m.x, px->y() - m.y);
    if (d <= best_d) {
      best_d = d;
      best = ref;
    }
  };
  const auto& targets = labels_doc_->labels().targets;
  for (int t = 0; t < static_cast<int>(targets.size()); ++t) {
    const LabelledTarget& l = targets[t];
    if (l.fruit_top) consider(*l.fruit_top, {t, PointRole::FruitTop, 0, 0});
    for (int i = 0; i < static_cast<int>(l.centerline.size()); ++i)
      consider(l.centerline[i], {t, PointRole::Centerline, i, 0});
    for (int i = 0; i < static_cast<int>(l.widths.size()); ++i) {
      consider(l.widths[i].a, {t, PointRole::WidthEnd, i, 0});
      consider(l.widths[i].b, {t, PointRole::WidthEnd, i, 1});
    }
    if (l.cutting_point) consider(*l.cutting_point, {t, PointRole::CuttingPoint, 0, 0});
  }
  return best;
}

// A target to put a point on: the active one, or a new one.
int StudioApp::ensureLabelTarget() {
  if (!labels_doc_) return -1;
  if (label_target_ >= 0 && label_target_ < static_cast<int>(labels_doc_->labels().targets.size()))
    return label_target_;
  if (!applyLabelEdit(edits::AddTarget{LabelledTarget{}, -1})) return -1;
  label_target_ = static_cast<int>(labels_doc_->labels().targets.size()) - 1;
  return label_target_;
}

bool StudioApp::handleLabelMouse() {
  if (!labels_doc_ || !trace_ || !labels_tab_open_) return false;
  ImGuiIO& io = ImGui::GetIO();
  const bool hovered = ImGui::IsWindowHovered() && view_rect_.contains(io.MousePos.x, io.MousePos.y);
  const float vx = io.MousePos.x - view_rect_.x, vy = io.MousePos.y - view_rect_.y;

  // Dragging a handle (any tool): snap it to the cloud under the cursor.
  if (handle_drag_) {
    if (ImGui::IsMouseDown(0)) {
      if (auto p = snapUnderCursor()) handle_preview_ = p;
      return true;
    }
    const LabelPoint* current = findPoint(labels_doc_->labels(), *handle_drag_);
    if (handle_preview_ && current && *handle_preview_ != *current)
      applyLabelEdit(edits::SetPoint{*handle_drag_, *handle_preview_});
    label_selected_ = handle_drag_;
    label_target_ = handle_drag_->target;
    handle_drag_.reset();
    handle_preview_.reset();
    return true;
  }
  if (brushing_) {
    const auto add = pointsInCircle(*trace_->cloud, viewGeometry(), vx, vy, brush_radius_px_);
    brushed_.insert(brushed_.end(), add.begin(), add.end());
    if (!ImGui::IsMouseDown(0)) {
      std::sort(brushed_.begin(), brushed_.end());
      brushed_.erase(std::unique(brushed_.begin(), brushed_.end()), brushed_.end());
      if (!brushed_.empty()) applyLabelEdit(setSamplesEdit(brushed_, brush_class_));
      brushed_.clear();
      brushing_ = false;
    }
    return true;
  }
  if (rect_selecting_) {
    if (!ImGui::IsMouseDown(0)) {
      const auto inside =
          pointsInRectangle(*trace_->cloud, viewGeometry(), rect_x0_ - view_rect_.x, rect_y0_ - view_rect_.y, vx, vy);
      if (!inside.empty()) applyLabelEdit(setSamplesEdit(inside, brush_class_));
      rect_selecting_ = false;
    }
    return true;
  }
  if (!hovered || !ImGui::IsMouseClicked(0)) return tool_ != LabelTool::None && hovered && ImGui::IsMouseDown(0);

  // A press: grab a handle, else use the tool.
  if (auto handle = handleUnderCursor(); handle && tool_ != LabelTool::Brush && tool_ != LabelTool::Rectangle) {
    handle_drag_ = handle;
    return true;
  }
  if (tool_ == LabelTool::None) {
    label_selected_.reset();
    return false;  // the click selects in the trace as usual
  }
  if (tool_ == LabelTool::Brush) {
    brushing_ = true;
    brushed_.clear();
    return true;
  }
  if (tool_ == LabelTool::Rectangle) {
    rect_selecting_ = true;
    rect_x0_ = io.MousePos.x;
    rect_y0_ = io.MousePos.y;
    return true;
  }
  const std::optional<LabelPoint> p = snapUnderCursor();
  if (!p) {
    status_ = "no cloud point under the cursor";
    return true;
  }
  const int t = ensureLabelTarget();
  if (t < 0) return true;
  switch (tool_) {
    case LabelTool::FruitTop:
      applyLabelEdit(edits::SetPoint{{t, PointRole::FruitTop, 0, 0}, *p});
      break;
    case LabelTool::CuttingPoint:
      applyLabelEdit(edits::SetPoint{{t, PointRole::CuttingPoint, 0, 0}, *p});
      break;
    case LabelTool::Centerline:
      applyLabelEdit(edits::InsertCenterlinePoint{t, -1, *p});
      break;
    case LabelTool::Width:
      if (!width_first_) {
        width_first_ = p;
      } else {
        WidthMeasurement w;
        w.a = *width_first_;
        w.b = *p;
        width_first_.reset();
        if (applyLabelEdit(edits::AddWidth{t, -1, w})) status_ = "width " + mmText(w.width());
      }
      break;
    default:
      break;
  }
  return true;
}

void StudioApp::handleLabelShortcuts() {
  if (!labels_doc_) return;
  const ImGuiIO& io = ImGui::GetIO();
  if (io.WantTextInput) return;
  const bool ctrl = io.KeyCtrl;
  if (ctrl && ImGui::IsKeyPressed(GLFW_KEY_Z, false)) {
    if (io.KeyShift ? labels_doc_->redo() : labels_doc_->undo()) status_ = io.KeyShift ? "redo" : "undo";
    label_selected_.reset();
  }
  if (ctrl && ImGui::IsKeyPressed(GLFW_KEY_Y, false) && labels_doc_->redo()) status_ = "redo";
  if (ctrl && ImGui::IsKeyPressed(GLFW_KEY_S, false)) saveLabels();
  if (label_selected_ &&
      (ImGui::IsKeyPressed(GLFW_KEY_DELETE, false) || ImGui::IsKeyPressed(GLFW_KEY_BACKSPACE, false))) {
    if (findPoint(labels_doc_->labels(), *label_selected_)) applyLabelEdit(deletePointEdit(*label_selected_));
    label_selected_.reset();
  }
  if (width_first_ && ImGui::IsKeyPressed(GLFW_KEY_ESCAPE, false)) width_first_.reset();
  const int n = static_cast<int>(labels_doc_->labels().targets.size());
  if (label_target_ >= n) label_target_ = n - 1;
}

void StudioApp::drawLabelOverlay(ImDrawList* draw) {
  if (!labels_doc_ || !show_labels_) return;
  const CaptureLabels& labels = labels_doc_->labels();
  draw->PushClipRect(ImVec2(view_rect_.x, view_rect_.y),
                     ImVec2(view_rect_.x + view_rect_.w, view_rect_.y + view_rect_.h), true);
  auto at = [&](const LabelPoint& p) -> std::optional<ImVec2> {
    // While a handle is dragged its preview stands in for it.
    const auto px = windowPixelOf(p.position.cast<float>());
    if (!px) return std::nullopt;
    return ImVec2(px->x(), px->y());
  };
  auto pointOf = [&](const LabelPoint& p, const PointRef& ref) -> std::optional<ImVec2> {
    if (handle_drag_ && handle_preview_ && handle_drag_->target == ref.target && handle_drag_->role == ref.role &&
        handle_drag_->item == ref.item && handle_drag_->end == ref.end)
      return at(*handle_preview_);
    return at(p);
  };
  // Colour samples first (under the handles).
  if (trace_ && trace_->cloud && !labels.colour_samples.empty()) {
    const int stride = std::max<int>(1, static_cast<int>(labels.colour_samples.size()) / kMaxSamplesDrawn);
    int k = 0;
    for (const auto& [index, cls] : labels.colour_samples) {
      if (k++ % stride != 0 || index >= trace_->cloud->size()) continue;
      if (auto p = windowPixelOf(trace_->cloud->points[index]))
        draw->AddRectFilled(ImVec2(p->x() - 1, p->y() - 1), ImVec2(p->x() + 1, p->y() + 1),
                            cls == SampleClass::Tomato ? kTomatoSample : kBackgroundSample);
    }
  }
  for (int t = 0; t < static_cast<int>(labels.targets.size()); ++t) {
    const LabelledTarget& l = labels.targets[t];
    const bool active = t == label_target_;
    const float thick = active ? 2.5f : 1.5f;
    std::optional<ImVec2> last;
    for (int i = 0; i < static_cast<int>(l.centerline.size()); ++i) {
      const auto p = pointOf(l.centerline[i], {t, PointRole::Centerline, i, 0});
      if (!p) continue;
      if (last) draw->AddLine(*last, *p, kCenterlineColour, thick);
      draw->AddCircleFilled(*p, 3.f, kCenterlineColour);
      last = p;
    }
    if (last && l.centerline.size() >= 2)
      draw->AddText(ImVec2(last->x + 6, last->y - 16), kCenterlineColour,
                    ("L" + std::to_string(t) + " " + mmText(l.length())).c_str());
    for (int i = 0; i < static_cast<int>(l.widths.size()); ++i) {
      const auto a = pointOf(l.widths[i].a, {t, PointRole::WidthEnd, i, 0});
      const auto b = pointOf(l.widths[i].b, {t, PointRole::WidthEnd, i, 1});
      if (!a || !b) continue;
      draw->AddLine(*a, *b, kWidthColour, thick);
      draw->AddCircle(*a, 4.f, kWidthColour, 12, 2.f);
      draw->AddCircle(*b, 4.f, kWidthColour, 12, 2.f);
      draw->AddText(ImVec2(b->x + 6, b->y), kWidthColour, mmText(l.widths[i].width()).c_str());
    }
    if (l.fruit_top)
      if (const auto p = pointOf(*l.fruit_top, {t, PointRole::FruitTop, 0, 0})) {
        draw->AddCircle(*p, 6.f, kFruitTopColour, 16, thick);
        draw->AddText(ImVec2(p->x + 8, p->y + 2), kFruitTopColour, "top");
      }
    if (l.cutting_point)
      if (const auto p = pointOf(*l.cutting_point, {t, PointRole::CuttingPoint, 0, 0})) {
        draw->AddLine(ImVec2(p->x - 6, p->y - 6), ImVec2(p->x + 6, p->y + 6), kCutColour, 2.5f);
        draw->AddLine(ImVec2(p->x - 6, p->y + 6), ImVec2(p->x + 6, p->y - 6), kCutColour, 2.5f);
      }
  }
  if (label_selected_)
    if (const LabelPoint* p = findPoint(labels, *label_selected_))
      if (const auto q = at(*p)) draw->AddCircle(*q, 9.f, IM_COL32(255, 255, 255, 255), 16, 2.f);
  if (width_first_)
    if (const auto p = at(*width_first_)) {
      draw->AddCircle(*p, 4.f, kWidthColour, 12, 2.f);
      const ImVec2 m = ImGui::GetIO().MousePos;
      if (view_rect_.contains(m.x, m.y)) draw->AddLine(*p, m, kWidthColour, 1.f);
    }
  const ImVec2 m = ImGui::GetIO().MousePos;
  if (labels_tab_open_ && tool_ == LabelTool::Brush && view_rect_.contains(m.x, m.y))
    draw->AddCircle(m, brush_radius_px_, brush_class_ == SampleClass::Tomato ? kTomatoSample : kBackgroundSample, 32,
                    1.5f);
  if (rect_selecting_)
    draw->AddRect(ImVec2(std::min(rect_x0_, m.x), std::min(rect_y0_, m.y)),
                  ImVec2(std::max(rect_x0_, m.x), std::max(rect_y0_, m.y)),
                  brush_class_ == SampleClass::Tomato ? kTomatoSample : kBackgroundSample, 0.f, 0, 1.5f);
  draw->PopClipRect();
}

void StudioApp::drawLabelsTab() {
  if (!labels_doc_) {
    ImGui::TextWrapped("%s", labels_error_.empty() ? "Open a capture to label it." : labels_error_.c_str());
    return;
  }
  AnnotationDocument& doc = *labels_doc_;
  const CaptureLabels& labels = doc.labels();
  ImGui::TextDisabled("%s%s", fs::path(doc.labelsFile()).filename().c_str(), doc.dirty() ? " (unsaved)" : "");
  if (doc.recovered()) ImGui::TextColored(ImVec4(1, 0.8f, 0.3f, 1), "recovered from the journal");
  if (!doc.recoveryNote().empty()) ImGui::TextWrapped("%s", doc.recoveryNote().c_str());
  if (ImGui::Button("Save (Ctrl+S)")) saveLabels();
  ImGui::SameLine();
  ImGui::BeginDisabled(!doc.canUndo());
  if (ImGui::Button("Undo")) doc.undo();
  ImGui::EndDisabled();
  if (doc.canUndo() && ImGui::IsItemHovered()) ImGui::SetTooltip("Ctrl+Z: %s", doc.undoDescription().c_str());
  ImGui::SameLine();
  ImGui::BeginDisabled(!doc.canRedo());
  if (ImGui::Button("Redo")) doc.redo();
  ImGui::EndDisabled();
  if (doc.canRedo() && ImGui::IsItemHovered()) ImGui::SetTooltip("Ctrl+Shift+Z: %s", doc.redoDescription().c_str());
  ImGui::SameLine();
  ImGui::Checkbox("show", &show_labels_);

  ImGui::Separator();
  ImGui::TextDisabled("Tool (left button in the view; right drag orbits)");
  const LabelTool tools[] = {LabelTool::None,         LabelTool::FruitTop, LabelTool::Centerline, LabelTool::Width,
                             LabelTool::CuttingPoint, LabelTool::Brush,    LabelTool::Rectangle};
  for (int i = 0; i < 7; ++i) {
    if (i % 4 != 0) ImGui::SameLine();
    if (ImGui::RadioButton(labelToolName(tools[i]), tool_ == tools[i])) setLabelTool(tools[i]);
  }
  if (tool_ == LabelTool::Brush || tool_ == LabelTool::Rectangle) {
    int c = brush_class_ == SampleClass::Tomato ? 0 : brush_class_ == SampleClass::Background ? 1 : 2;
    ImGui::RadioButton("tomato", &c, 0);
    ImGui::SameLine();
    ImGui::RadioButton("background", &c, 1);
    ImGui::SameLine();
    ImGui::RadioButton("erase", &c, 2);
    brush_class_ = c == 0 ? SampleClass::Tomato : c == 1 ? SampleClass::Background : SampleClass::None;
    if (tool_ == LabelTool::Brush) ImGui::SliderFloat("radius", &brush_radius_px_, 2.f, 60.f, "%.0f px");
  }
  if (width_first_) ImGui::TextColored(ImVec4(0.3f, 0.9f, 1, 1), "width: click the other side (Esc cancels)");
  ImGui::Text("colour samples: %zu tomato, %zu background", labels.countSamples(SampleClass::Tomato),
              labels.countSamples(SampleClass::Background));

  ImGui::Separator();
  if (ImGui::Button("New target")) {
    if (applyLabelEdit(edits::AddTarget{LabelledTarget{}, -1}))
      label_target_ = static_cast<int>(doc.labels().targets.size()) - 1;
  }
  ImGui::SameLine();
  ImGui::BeginDisabled(label_target_ < 0);
  if (ImGui::Button("Delete target") && applyLabelEdit(edits::DeleteTarget{label_target_}))
    label_target_ = std::min(label_target_, static_cast<int>(doc.labels().targets.size()) - 1);
  ImGui::EndDisabled();
  if (trace_ && !trace_->targets.empty()) {
    ImGui::SameLine();
    if (ImGui::BeginCombo("##from_detection", "from detection", ImGuiComboFlags_NoArrowButton)) {
      for (int t = 0; t < static_cast<int>(trace_->targets.size()); ++t)
        if (ImGui::Selectable(targetSummary(*trace_, t).c_str()))
          if (applyLabelEdit(edits::AddTarget{labelFromDetection(*trace_, t), -1}))
            label_target_ = static_cast<int>(doc.labels().targets.size()) - 1;
      ImGui::EndCombo();
    }
  }
  const auto& targets = doc.labels().targets;
  for (int t = 0; t < static_cast<int>(targets.size()); ++t) {
    const LabelledTarget& l = targets[t];
    const auto w = l.meanWidth();
    char line[200];
    std::snprintf(line, sizeof line, "L%d  length %s  width %s (%zu)  %s%s%s", t, mmText(l.length()).c_str(),
                  w ? mmText(*w).c_str() : "-", l.widths.size(), l.fruit_top ? "top " : "",
                  l.cutting_point ? "cut" : "", l.peduncle_visible ? "" : "  peduncle not visible");
    ImGui::PushID(t);
    if (ImGui::Selectable(line, t == label_target_)) label_target_ = t;
    const std::string missing = missingForGroundTruth(l);
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("%s", !l.peduncle_visible ? "peduncle not visible: left out of the ground truth"
                              : missing.empty()   ? "complete: usable as ground truth"
                                                  : ("missing: " + missing).c_str());
    ImGui::PopID();
  }
  if (label_target_ >= 0 && label_target_ < static_cast<int>(targets.size())) {
    const LabelledTarget& l = targets[label_target_];
    if (ImGui::IsWindowAppearing() || std::string(note_buffer_) != l.note)
      if (!ImGui::IsAnyItemActive()) std::snprintf(note_buffer_, sizeof note_buffer_, "%s", l.note.c_str());
    ImGui::SetNextItemWidth(-1);
    if (ImGui::InputTextWithHint("##note", "note (Enter)", note_buffer_, sizeof note_buffer_,
                                 ImGuiInputTextFlags_EnterReturnsTrue))
      applyLabelEdit(edits::SetNote{label_target_, note_buffer_});
    // A ripe truss whose peduncle cannot be seen: labelled, but no ground truth for a cut.
    bool not_visible = !l.peduncle_visible;
    if (ImGui::Checkbox("peduncle not visible", &not_visible)) setPeduncleVisible(label_target_, !not_visible);
    for (std::size_t i = 0; i < l.widths.size(); ++i)
      ImGui::BulletText("width %zu: %s%s", i, mmText(l.widths[i].width()).c_str(),
                        l.widths[i].a.estimated || l.widths[i].b.estimated ? " (depth estimated)" : "");
  }
  if (label_selected_) {
    if (const LabelPoint* p = findPoint(doc.labels(), *label_selected_)) {
      ImGui::Separator();
      static const char* roles[] = {"fruit top", "centreline point", "width end", "cutting point"};
      ImGui::Text("selected: L%d %s (point %lld)", label_selected_->target,
                  roles[static_cast<int>(label_selected_->role)], static_cast<long long>(p->index));
      if (ImGui::SmallButton("delete (Del)")) {
        applyLabelEdit(deletePointEdit(*label_selected_));
        label_selected_.reset();
      } else {
        // Relabel: the same picked point becomes the target's fruit top or cutting point.
        const LabelPoint copy = *p;
        const int t = label_selected_->target;
        ImGui::SameLine();
        if (ImGui::SmallButton("as cutting point"))
          applyLabelEdit(edits::SetPoint{{t, PointRole::CuttingPoint, 0, 0}, copy});
        ImGui::SameLine();
        if (ImGui::SmallButton("as fruit top")) applyLabelEdit(edits::SetPoint{{t, PointRole::FruitTop, 0, 0}, copy});
      }
    }
  }
}

}  // namespace cutpoint::studio
