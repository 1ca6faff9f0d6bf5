// The Targets list (filtered to accepted / rejected / all and sorted by D,
// id or distance, accepted first; a click frames the target) and the
// Inspector of the selected point, voxel, node or cut.
#include <cstdio>

#include "cutpoint/scene/curve.h"
#include "cutpoint/studio/inspect.h"
#include "cutpoint/studio/panel_util.h"

namespace cutpoint::studio {
using scene::PickId;
using scene::PickKind;

std::vector<int> StudioApp::listedTargets() const {
  return trace_ ? orderTargets(*trace_, target_order_.filter, target_order_.sort) : std::vector<int>{};
}

void StudioApp::drawTargetsPanel() {
  Rect r = layout_.right;
  r.h = layout_.right.h * 0.32f;
  placeNextWindow(r, layout_.relayout);
  ImGui::Begin("Targets");
  if (!trace_) {
    ImGui::TextDisabled("no detection yet");
  } else if (trace_->targets.empty()) {
    ImGui::TextWrapped("No tomato cluster found (%d sparse voxels, %zu clusters).", trace_->sparse.size(),
                       trace_->clusters.size());
  } else {
    int accepted = 0;
    for (const TargetTrace& t : trace_->targets) accepted += t.accepted;
    const int counts[3] = {accepted, static_cast<int>(trace_->targets.size()) - accepted,
                           static_cast<int>(trace_->targets.size())};
    const TargetFilter filters[3] = {TargetFilter::Accepted, TargetFilter::Rejected, TargetFilter::All};
    for (int i = 0; i < 3; ++i) {
      if (i > 0) ImGui::SameLine();
      char label[48];
      std::snprintf(label, sizeof label, "%s %d", targetFilterName(filters[i]), counts[i]);
      if (ImGui::RadioButton(label, target_order_.filter == filters[i])) target_order_.filter = filters[i];
    }
    const TargetSort sorts[3] = {TargetSort::ByD, TargetSort::ById, TargetSort::ByDistance};
    ImGui::SameLine();
    ImGui::SetNextItemWidth(std::max(60.f, ImGui::GetContentRegionAvail().x));
    if (ImGui::BeginCombo("##sort", targetSortName(target_order_.sort))) {
      for (TargetSort sort : sorts)
        if (ImGui::Selectable(targetSortName(sort), sort == target_order_.sort)) target_order_.sort = sort;
      ImGui::EndCombo();
    }
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("by D: lowest Mahalanobis distance first; by distance: nearest the sensor first");
    ImGui::BeginChild("##target_rows");
    const std::vector<int> listed = listedTargets();
    if (listed.empty()) ImGui::TextDisabled("none %s", targetFilterName(target_order_.filter));
    for (int t : listed) {
      const TargetTrace& target = trace_->targets[t];
      const bool selected = selection_.target == t;
      ImGui::PushID(t);
      ImGui::PushStyleColor(ImGuiCol_Text,
                            target.accepted ? ImVec4(0.55f, 0.95f, 0.55f, 1) : ImVec4(1.f, 0.6f, 0.5f, 1));
      const std::string summary = targetSummary(*trace_, t);
      if (ImGui::Selectable(summary.c_str(), selected)) selectTarget(t);
      ImGui::PopStyleColor();
      if (ImGui::IsItemHovered()) {
        ImGui::SetTooltip("%s (%.2f m from the sensor)", summary.c_str(),
                          (target.accepted ? target.cutting_point : target.fruit_top).norm());
        PickId id;
        id.kind = PickKind::CuttingPoint;
        id.target = id.index = t;
        id.direction = target.chosen_direction;
        hovered_ = id;
      }
      ImGui::PopID();
    }
    ImGui::EndChild();
  }
  ImGui::End();
}

void StudioApp::drawInspectorPanel() {
  Rect r = layout_.right;
  r.y += layout_.right.h * 0.32f;
  r.h = layout_.right.h * 0.68f;
  placeNextWindow(r, layout_.relayout);
  ImGui::Begin("Inspector");
  labels_.panel().tab_open = false;
  if (!ImGui::BeginTabBar("##inspector_tabs")) {
    ImGui::End();
    return;
  }
  if (ImGui::BeginTabItem("Inspect")) {
    drawSelectionInfo();
    ImGui::EndTabItem();
  }
  if (ImGui::BeginTabItem("Labels", nullptr, labels_.panel().select_tab ? ImGuiTabItemFlags_SetSelected : 0)) {
    labels_.panel().tab_open = true;
    drawLabelsTab();
    ImGui::EndTabItem();
  }
  labels_.panel().select_tab = false;
  ImGui::EndTabBar();
  ImGui::End();
}

void StudioApp::drawSelectionInfo() {
  if (!trace_ || !selection_.valid()) {
    ImGui::TextWrapped(
        "Click a point, voxel, node or cutting point in the view, a target in the list, or a node on a curve.");
    return;
  }
  const SelectionInfo info = describeSelection(*trace_, selection_);
  ImGui::TextUnformatted(info.title.c_str());
  if (info.color) {
    ImGui::SameLine();
    const Rgb c = *info.color;
    ImGui::ColorButton("##colour", ImVec4(c[0] / 255.f, c[1] / 255.f, c[2] / 255.f, 1), ImGuiColorEditFlags_NoTooltip,
                       ImVec2(14, 14));
  }
  ImGui::SameLine();
  if (ImGui::SmallButton("frame")) cameraPreset("selection");
  if (ImGui::BeginTable("##rows", 2, ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersInnerV)) {
    ImGui::TableSetupColumn("what", ImGuiTableColumnFlags_WidthFixed, 130.f);
    ImGui::TableSetupColumn("value", ImGuiTableColumnFlags_WidthStretch);
    for (const InfoRow& row : info.rows) {
      ImGui::TableNextRow();
      ImGui::TableSetColumnIndex(0);
      ImGui::TextDisabled("%s", row.label.c_str());
      ImGui::TableSetColumnIndex(1);
      ImGui::TextWrapped("%s", row.value.c_str());
    }
    ImGui::EndTable();
  }
  if (!info.why.empty()) {
    ImGui::Separator();
    ImGui::TextDisabled("Why");
    for (const std::string& sentence : info.why) {
      ImGui::Bullet();
      ImGui::TextWrapped("%s", sentence.c_str());
    }
  }
}

}  // namespace cutpoint::studio
