// The Files panel: open by path, recent files, a small file browser, and the
// dataset list of an opened folder with each capture's status.
#include <algorithm>
#include <filesystem>

#include "cutpoint/io/cloud_io.h"
#include "cutpoint/studio/panel_util.h"

namespace cutpoint::studio {
namespace fs = std::filesystem;

namespace {
const char* statusText(const DatasetEntry& e, char* buf, std::size_t n) {
  switch (e.status) {
    case CaptureStatus::NotRun:
      return "not run";
    case CaptureStatus::Running:
      return "running";
    case CaptureStatus::Error:
      return "error";
    case CaptureStatus::Done:
      std::snprintf(buf, n, "%d/%d cut", e.accepted, e.targets);
      return buf;
  }
  return "";
}
ImVec4 statusColor(const DatasetEntry& e) {
  switch (e.status) {
    case CaptureStatus::Done:
      return e.accepted > 0 ? ImVec4(0.5f, 0.9f, 0.5f, 1) : ImVec4(0.9f, 0.8f, 0.4f, 1);
    case CaptureStatus::Error:
      return ImVec4(1.f, 0.45f, 0.4f, 1);
    case CaptureStatus::Running:
      return ImVec4(0.6f, 0.8f, 1.f, 1);
    default:
      return ImVec4(0.6f, 0.6f, 0.6f, 1);
  }
}
}  // namespace

void StudioApp::drawFilesPanel() {
  Rect r = layout_.left;
  r.h = layout_.left.h * 0.36f;
  placeNextWindow(r, layout_.relayout);
  ImGui::Begin("Files");

  ImGui::SetNextItemWidth(-60);
  const bool enter = ImGui::InputTextWithHint("##path", "capture file or folder", browser_.path_input,
                                              sizeof browser_.path_input, ImGuiInputTextFlags_EnterReturnsTrue);
  ImGui::SameLine();
  if ((ImGui::Button("Open") || enter) && browser_.path_input[0]) open(browser_.path_input);

  if (!dataset_.entries.empty() && ImGui::CollapsingHeader("Dataset", ImGuiTreeNodeFlags_DefaultOpen)) {
    ImGui::TextDisabled("%s (%zu)", fs::path(dataset_.folder).filename().c_str(), dataset_.entries.size());
    ImGui::SameLine();
    if (ImGui::ArrowButton("##prev", ImGuiDir_Up)) nextCapture(-1);
    ImGui::SameLine();
    if (ImGui::ArrowButton("##next", ImGuiDir_Down)) nextCapture(+1);
    helpMarker(
        "PageUp / PageDown (or P / N): previous / next capture. Right column: detection (cut/targets) "
        "and labelled targets (L n; '-' = no labels file).");
    ImGui::SameLine();
    if (ImGui::SmallButton("next unlabelled")) {
      const int n = static_cast<int>(dataset_.entries.size());
      for (int k = 1; k <= n; ++k) {
        const int i = (dataset_.index + k) % n;
        if (dataset_.entries[i].labelled_targets <= 0) {
          dataset_.index = i;
          openCapture(dataset_.entries[i].file);
          break;
        }
      }
    }
    ImGui::BeginChild("##dataset", ImVec2(0, std::min(160.f, 22.f * static_cast<float>(dataset_.entries.size()) + 8.f)),
                      true);
    for (int i = 0; i < static_cast<int>(dataset_.entries.size()); ++i) {
      const DatasetEntry& e = dataset_.entries[i];
      char buf[32];
      ImGui::PushID(i);
      if (ImGui::Selectable(fs::path(e.file).filename().c_str(), i == dataset_.index, 0,
                            ImVec2(ImGui::GetContentRegionAvail().x - 112, 0)))
        if (i != dataset_.index) {
          dataset_.index = i;
          openCapture(e.file);
        }
      if (i == dataset_.index && layout_.relayout) ImGui::SetScrollHereY();
      if (!e.error.empty() && ImGui::IsItemHovered()) ImGui::SetTooltip("%s", e.error.c_str());
      ImGui::SameLine(ImGui::GetWindowContentRegionMax().x - 108);
      ImGui::TextColored(statusColor(e), "%s", statusText(e, buf, sizeof buf));
      ImGui::SameLine(ImGui::GetWindowContentRegionMax().x - 36);
      if (e.labelled_targets < 0)
        ImGui::TextDisabled("-");
      else
        ImGui::TextColored(ImVec4(0.9f, 0.85f, 0.4f, 1), "L%d", e.labelled_targets);
      ImGui::PopID();
    }
    ImGui::EndChild();
  }

  if (ImGui::CollapsingHeader("Recent", prefs_.recent_files.empty() ? 0 : ImGuiTreeNodeFlags_DefaultOpen)) {
    for (const auto& f : prefs_.recent_files) {
      if (ImGui::Selectable(fs::path(f).filename().c_str(), f == capture_ || f == dataset_.folder)) {
        open(f);
        break;  // open() may reorder the list
      }
      if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", f.c_str());
    }
  }

  if (ImGui::CollapsingHeader("Browse")) {
    if (ImGui::Button("Up")) {
      const fs::path parent = fs::path(browser_.folder).parent_path();
      if (!parent.empty()) browser_.folder = parent.string();
    }
    ImGui::SameLine();
    if (ImGui::Button("Open folder as dataset")) open(browser_.folder);
    ImGui::TextWrapped("%s", browser_.folder.c_str());
    ImGui::BeginChild("##browse", ImVec2(0, 0), true);
    std::vector<fs::directory_entry> entries;
    std::error_code ec;
    for (fs::directory_iterator it(browser_.folder, fs::directory_options::skip_permission_denied, ec), end;
         !ec && it != end; it.increment(ec)) {
      const auto name = it->path().filename().string();
      if (name.empty() || name[0] == '.') continue;
      std::error_code e2;
      if (it->is_directory(e2) || isCaptureFile(it->path().string())) entries.push_back(*it);
    }
    std::sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) {
      std::error_code e;
      const bool da = a.is_directory(e), db = b.is_directory(e);
      return da != db ? da : a.path().filename() < b.path().filename();
    });
    for (const auto& entry : entries) {
      std::error_code e2;
      const bool dir = entry.is_directory(e2);
      const std::string label = (dir ? "[dir] " : "") + entry.path().filename().string();
      if (ImGui::Selectable(label.c_str(), entry.path().string() == capture_, ImGuiSelectableFlags_AllowDoubleClick)) {
        if (dir) {
          browser_.folder = entry.path().string();
          break;
        }
        open(entry.path().string());
      }
    }
    ImGui::EndChild();
  }
  ImGui::End();
}

}  // namespace cutpoint::studio
