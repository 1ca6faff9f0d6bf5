// The View panel (stage bar, camera tools, the 3D image and its mouse
// handling), the menu bar and the status bar.
#include <GLFW/glfw3.h>

#include <cmath>
#include <filesystem>

#include "cutpoint/studio/camera_controls.h"
#include "cutpoint/studio/panel_util.h"

namespace cutpoint::studio {
namespace fs = std::filesystem;
using scene::PickId;
using scene::Stage;

namespace {
constexpr float kClickSlopPx = 4.f;  // a press that moves less than this is a click
constexpr float kOrbitDegPerPx = 0.4f;
constexpr double kZoomPerNotch = 1.15;
}  // namespace

void StudioApp::drawMenuBar() {
  if (!ImGui::BeginMainMenuBar()) return;
  if (ImGui::BeginMenu("File")) {
    if (ImGui::BeginMenu("Recent", !prefs_.recent_files.empty())) {
      for (const auto& f : prefs_.recent_files)
        if (ImGui::MenuItem(f.c_str())) open(f);
      ImGui::EndMenu();
    }
    if (ImGui::MenuItem("Re-run detection", "F5", false, !capture_.empty())) rerun();
    if (ImGui::MenuItem("Save labels", "Ctrl+S", false, labels_.document() != nullptr)) saveLabels();
    if (ImGui::MenuItem("Save view screenshot", "F12", false, trace_ != nullptr)) {
      const std::string file =
          (fs::path(browser_.folder) / ("cutpoint_view_" + std::string(scene::stageName(stage_)) + ".png")).string();
      try {
        saveViewScreenshot(file);
        status_.text = "saved " + file;
      } catch (const std::exception& e) {
        status_.error = status_.text = e.what();
      }
    }
    if (ImGui::MenuItem("Quit")) requestQuit();
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("View")) {
    if (ImGui::MenuItem("Camera origin (front)")) cameraPreset("front");
    if (ImGui::MenuItem("Side")) cameraPreset("side");
    if (ImGui::MenuItem("Top")) cameraPreset("top");
    if (ImGui::MenuItem("Reset camera", "R")) cameraPreset("reset");
    if (ImGui::MenuItem("Frame selection", "F", false, selection_.valid())) cameraPreset("selection");
    ImGui::Separator();
    if (ImGui::MenuItem("Reset layout")) layout_.relayout = true;
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("Help")) {
    ImGui::TextUnformatted(
        "Left / Right, 1..9, Home / End: stage\n"
        "PageUp / PageDown (P / N): previous / next capture of the dataset\n"
        "Left drag: orbit   Right or Shift+left drag: pan   Wheel: zoom\n"
        "Click: select   F or double click: frame selection   R: reset camera\n"
        "Esc: clear selection   F5: re-run   F12: view screenshot\n"
        "Labels tab: tools on the left button, right drag orbits; Ctrl+Z / Ctrl+Shift+Z undo / redo,\n"
        "Ctrl+S save labels, Del deletes the selected labelled point\n"
        "Drop a capture or a folder onto the window to open it.");
    ImGui::EndMenu();
  }
  ImGui::EndMainMenuBar();
}

// Stage bar: a button per stage, the current one pressed.
void StudioApp::drawStageBar() {
  for (int i = 0; i < scene::kStageCount; ++i) {
    const Stage s = scene::kAllStages[i];
    const bool current = s == stage_;
    if (current) ImGui::PushStyleColor(ImGuiCol_Button, ImGui::GetStyleColorVec4(ImGuiCol_ButtonActive));
    if (i > 0) ImGui::SameLine(0, 3);
    if (ImGui::Button(scene::stageName(s))) setStage(s);
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s (key %d)", scene::stageTitle(s), i + 1);
    if (current) ImGui::PopStyleColor();
  }
}

// Camera tools: presets, point size, background, screenshot.
void StudioApp::drawCameraTools() {
  if (ImGui::Button("front")) cameraPreset("front");
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("From the camera origin, as the sensor saw it");
  ImGui::SameLine(0, 3);
  if (ImGui::Button("side")) cameraPreset("side");
  ImGui::SameLine(0, 3);
  if (ImGui::Button("top")) cameraPreset("top");
  ImGui::SameLine(0, 3);
  if (ImGui::Button("reset")) cameraPreset("reset");
  ImGui::SameLine(0, 3);
  ImGui::BeginDisabled(!selection_.valid());
  if (ImGui::Button("frame")) cameraPreset("selection");
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::SetNextItemWidth(90);
  if (ImGui::SliderFloat("pt", &layers_.point_size, 1.f, 10.f, "%.0f px")) layersChanged();
  ImGui::SameLine();
  float bg[3] = {layers_.background.r, layers_.background.g, layers_.background.b};
  if (ImGui::ColorEdit3("bg", bg, ImGuiColorEditFlags_NoInputs)) {
    layers_.background = {bg[0], bg[1], bg[2]};
    layersChanged();
  }
  ImGui::SameLine();
  if (ImGui::Button("screenshot")) {
    const std::string file =
        (fs::path(browser_.folder) / ("cutpoint_view_" + std::string(scene::stageName(stage_)) + ".png")).string();
    try {
      saveViewScreenshot(file);
      status_.text = "saved " + file;
    } catch (const std::exception& e) {
      status_.error = status_.text = e.what();
    }
  }
}

// Mouse: orbit, pan, zoom, click to select. With a label tool the left
// button is the tool's and the right button orbits.
void StudioApp::handleViewMouse(bool hovered) {
  const ImGuiIO& io = ImGui::GetIO();
  const bool labelling = labels_.panel().tab_open && labels_.tool() != LabelTool::None;
  const bool left_taken = !view_drag_.active() && handleLabelMouse();
  if (hovered && !view_drag_.active()) {
    for (int b = 0; b < 3; ++b)
      if (ImGui::IsMouseClicked(b) && !(b == 0 && left_taken)) {
        view_drag_.button = b;
        view_drag_.moved = false;
        view_drag_.press_x = io.MousePos.x;
        view_drag_.press_y = io.MousePos.y;
      }
  }
  if (view_drag_.active()) {
    if (ImGui::IsMouseDown(view_drag_.button)) {
      if (std::hypot(io.MousePos.x - view_drag_.press_x, io.MousePos.y - view_drag_.press_y) > kClickSlopPx)
        view_drag_.moved = true;
      if (view_drag_.moved && (io.MouseDelta.x != 0 || io.MouseDelta.y != 0)) {
        scene::Camera camera = view_.camera();
        const int orbit_button = labelling ? 1 : 0;
        if (view_drag_.button == orbit_button && !io.KeyShift)
          orbitCamera(camera, view_.up(), io.MouseDelta.x * kOrbitDegPerPx, -io.MouseDelta.y * kOrbitDegPerPx);
        else
          panCamera(camera, io.MouseDelta.x, io.MouseDelta.y, view_.height());
        view_.setCamera(camera, true);
      }
    } else {
      if (!view_drag_.moved && view_drag_.button == 0 && trace_) {
        const scene::PickResult r =
            view_.pick(view_drag_.press_x - layout_.view.x, view_drag_.press_y - layout_.view.y);
        select(r.hit() ? r.id : PickId{});
      }
      view_drag_.button = -1;
    }
  }
  if (hovered && io.MouseWheel != 0.f) {
    scene::Camera camera = view_.camera();
    dollyCamera(camera, std::pow(kZoomPerNotch, -io.MouseWheel));
    view_.setCamera(camera, true);
  }
  if (hovered && ImGui::IsMouseDoubleClicked(0) && selection_.valid()) cameraPreset("selection");
}

// The stage and capture over the view's top left, and a message in the
// middle while there is nothing to show.
void StudioApp::drawViewCaption(ImDrawList* draw) {
  const ImVec2 origin(layout_.view.x, layout_.view.y);
  const std::string caption =
      std::string(scene::stageTitle(stage_)) + (capture_.empty() ? "" : "  -  " + scene::captureTitle(capture_));
  // On a backing box: the view's background may be light or busy.
  const ImVec2 caption_size = ImGui::CalcTextSize(caption.c_str());
  draw->AddRectFilled(ImVec2(origin.x + 4, origin.y + 3),
                      ImVec2(origin.x + 12 + caption_size.x, origin.y + 9 + caption_size.y), IM_COL32(0, 0, 0, 150),
                      3.f);
  draw->AddText(ImVec2(origin.x + 8, origin.y + 6), IM_COL32(255, 255, 255, 240), caption.c_str());
  const char* center_text = nullptr;
  if (capture_.empty())
    center_text = "Open a capture: drop a file or folder here, or use the Files panel";
  else if (!trace_ && runner_.busy())
    center_text = "loading and detecting ...";
  else if (!trace_ && !status_.error.empty())
    center_text = status_.error.c_str();
  if (center_text) {
    const ImVec2 size = ImGui::CalcTextSize(center_text);
    draw->AddText(ImVec2(origin.x + (layout_.view.w - size.x) * 0.5f, origin.y + layout_.view.h * 0.5f),
                  IM_COL32(230, 230, 230, 255), center_text);
  }
}

void StudioApp::drawViewPanel() {
  placeNextWindow(layout_.view_area, layout_.relayout);
  // No background: the 3D image covers it, and every pixel not shaded twice
  // counts on a software rasteriser.
  ImGui::Begin("View", nullptr,
               ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoScrollWithMouse | ImGuiWindowFlags_NoCollapse |
                   ImGuiWindowFlags_NoBackground);
  drawStageBar();
  drawCameraTools();

  const ImVec2 origin = ImGui::GetCursorScreenPos();
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  layout_.view = {origin.x, origin.y, std::max(avail.x, 16.f), std::max(avail.y, 16.f)};
  const ImGuiIO& io = ImGui::GetIO();
  handleViewMouse(ImGui::IsWindowHovered() && layout_.view.contains(io.MousePos.x, io.MousePos.y));

  updateHighlight();
  const unsigned texture = view_.render(static_cast<int>(layout_.view.w), static_cast<int>(layout_.view.h));
  ImGui::Image(reinterpret_cast<void*>(static_cast<intptr_t>(texture)), ImVec2(layout_.view.w, layout_.view.h),
               ImVec2(0, 1), ImVec2(1, 0));

  ImDrawList* draw = ImGui::GetWindowDrawList();
  drawLabelOverlay(draw);
  drawViewCaption(draw);
  ImGui::End();
}

void StudioApp::drawStatusBar() {
  ImGui::SetNextWindowPos(ImVec2(layout_.status.x, layout_.status.y));
  ImGui::SetNextWindowSize(ImVec2(layout_.status.w, layout_.status.h));
  ImGui::Begin("##status", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings |
                   ImGuiWindowFlags_NoBringToFrontOnFocus);
  const FrameStats stats = timer_.stats();
  if (runner_.busy()) {
    ImGui::TextColored(ImVec4(1.f, 0.8f, 0.3f, 1.f), "running");
    ImGui::SameLine();
  }
  if (!status_.error.empty())
    ImGui::TextColored(ImVec4(1.f, 0.45f, 0.4f, 1.f), "%s", status_.text.c_str());
  else
    ImGui::TextUnformatted(status_.text.c_str());
  char right[160];
  std::snprintf(right, sizeof right, "frame %.1f ms (%.0f fps)  scene %.0f ms  render %.1f ms", stats.median_ms,
                stats.median_ms > 0 ? 1000.0 / stats.median_ms : 0.0, view_.lastBuildMs(), view_.lastRenderMs());
  ImGui::SameLine(std::max(ImGui::GetCursorPosX() + 20.f, layout_.status.w - ImGui::CalcTextSize(right).x - 16.f));
  ImGui::TextDisabled("%s", right);
  ImGui::End();
}

}  // namespace cutpoint::studio
