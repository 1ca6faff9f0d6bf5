#include "cutpoint/studio/studio_app.h"

#include <GLFW/glfw3.h>
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cutpoint/io/assets.h"
#include "cutpoint/io/cloud_io.h"
#include "cutpoint/io/errors.h"
#include "cutpoint/scene/camera.h"
#include "cutpoint/scene/curve.h"
#include "cutpoint/studio/camera_controls.h"
#include "cutpoint/studio/inspect.h"

namespace cutpoint::studio {
namespace fs = std::filesystem;
using scene::PickId;
using scene::PickKind;
using scene::Stage;

namespace {
constexpr float kFontSize = 15.f;
constexpr double kIdleWaitSeconds = 0.5;  // an idle window still redraws this often (status, timers)
constexpr int kFramesAfterActivity = 3;
double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

StudioApp::StudioApp(StudioOptions options) : options_(std::move(options)) {
  labels_.setReporter([this](const std::string& text, bool is_error) {
    status_.text = text;
    if (is_error) status_.error = text;
  });
}

StudioApp::~StudioApp() {
  closeLabels();
  if (initialised_ && options_.persist) {
    try {
      savePreferencesNow();
    } catch (const std::exception& e) {
      std::cerr << "warning: " << e.what() << "\n";
    }
  }
}

void StudioApp::savePreferencesNow() {
  prefs_.point_size = layers_.point_size;
  prefs_.background = {layers_.background.r, layers_.background.g, layers_.background.b};
  prefs_.show_raw_under_layers = layers_.raw_under;
  prefs_.stage = scene::stageName(stage_);
  prefs_.browse_folder = browser_.folder;
  if (window_.handle()) {
    int w = 0, h = 0;
    glfwGetWindowSize(window_.handle(), &w, &h);
    if (w > 0 && h > 0) {
      prefs_.window_width = w;
      prefs_.window_height = h;
    }
  }
  savePreferences(prefs_, preferencesFile());
  if (options_.persist) ImGui::SaveIniSettingsToDisk(imguiIniFile().c_str());
}

void StudioApp::init() {
  if (options_.persist) {
    std::string warning;
    prefs_ = loadPreferences(preferencesFile(), &warning);
    if (!warning.empty()) std::cerr << "warning: " << warning << "\n";
  }
  WindowOptions wo;
  wo.width = options_.width > 0 ? options_.width : prefs_.window_width;
  wo.height = options_.height > 0 ? options_.height : prefs_.window_height;
  wo.ini_file = options_.persist ? imguiIniFile() : std::string();
  wo.font_file = resolveAsset("fonts/DejaVuSans.ttf");
  wo.font_size = kFontSize;
  wo.visible = options_.visible;
  wo.vsync = options_.vsync;
  window_.create(wo);
  view_.init();
  initialised_ = true;

  layers_.point_size = prefs_.point_size;
  layers_.background = {prefs_.background[0], prefs_.background[1], prefs_.background[2]};
  layers_.raw_under = prefs_.show_raw_under_layers;
  view_.setLayers(layers_);
  const std::string stage_name = options_.stage.empty() ? prefs_.stage : options_.stage;
  if (auto s = scene::stageFromName(stage_name)) setStage(*s);
  timings_.stage_request.reset();

  browser_.folder = prefs_.browse_folder;
  std::error_code ec;
  if (browser_.folder.empty() || !fs::is_directory(browser_.folder, ec))
    browser_.folder = fs::current_path(ec).string();
  // An ImGui layout saved by an earlier run wins over the default one, so
  // the first frame places panels only where the ini has none.
  layout_.width = window_.width();
  layout_.height = window_.height();
  layout_.relayout = false;

  if (!options_.camera.empty()) scene::parseCameraSpec(options_.camera);  // a typo fails now, not later
  if (!options_.config_file.empty()) loadConfigFile(options_.config_file);
  if (!options_.input.empty()) open(options_.input);
}

// ---------------------------------------------------------------- documents

void StudioApp::open(const std::string& path) {
  std::error_code ec;
  status_.error.clear();
  if (fs::is_directory(path, ec)) {
    openDataset(path);
  } else if (fs::exists(path, ec)) {
    openCapture(path);
  } else {
    status_.error = path + ": no such file or folder";
    status_.text = status_.error;
  }
}

void StudioApp::openDataset(const std::string& folder) {
  std::vector<std::string> files;
  try {
    files = listCaptures(folder);
  } catch (const std::exception& e) {
    status_.error = status_.text = e.what();
    return;
  }
  dataset_.folder = folder;
  dataset_.entries.clear();
  for (auto& f : files) {
    DatasetEntry entry;
    entry.file = f;
    dataset_.entries.push_back(entry);
  }
  dataset_.index = -1;
  refreshDatasetLabels();
  if (options_.persist) rememberRecent(prefs_, folder);
  if (dataset_.entries.empty()) {
    status_.error = status_.text = folder + ": no captures (.pcd, .ply, .rgbd.json) in this folder";
    return;
  }
  dataset_.index = 0;
  openCapture(dataset_.entries[0].file);
}

void StudioApp::openCapture(const std::string& file) {
  if (file != capture_) {
    closeLabels();  // saves the previous capture's labels
    trace_.reset();
    view_.setTrace(nullptr);
    image_.view.setTrace(nullptr, "");
    selection_ = {};
    hovered_.reset();
    curve_target_ = -1;
  }
  capture_ = file;
  shown_trace_only_ = false;
  for (int i = 0; i < static_cast<int>(dataset_.entries.size()); ++i)
    if (dataset_.entries[i].file == file) dataset_.index = i;
  if (options_.persist) rememberRecent(prefs_, file);
  submitDetection();
}

void StudioApp::nextCapture(int delta) {
  if (dataset_.entries.empty()) return;
  const int n = static_cast<int>(dataset_.entries.size());
  const int next = std::clamp(dataset_.index + delta, 0, n - 1);
  if (next == dataset_.index && !capture_.empty()) return;
  dataset_.index = next;
  openCapture(dataset_.entries[next].file);
}

void StudioApp::submitDetection() {
  if (capture_.empty()) return;
  if (shown_trace_only_) {
    status_.text = capture_ + ": shown from a trace, not loaded from a file: nothing to re-run";
    return;
  }
  DetectionRequest request{capture_, config_, options_.up};
  runner_.submit(std::move(request));
  status_.text = "detecting " + fs::path(capture_).filename().string() + " ...";
  for (auto& entry : dataset_.entries)
    if (entry.file == capture_) entry.status = CaptureStatus::Running;
}

void StudioApp::rerun() {
  timings_.rerun_request = Clock::now();
  submitDetection();
}

void StudioApp::showTrace(std::shared_ptr<const Trace> trace, const std::string& name) {
  DetectionResult result;
  result.generation = runner_.latestGeneration();
  result.capture = name;
  result.trace = std::move(trace);
  capture_ = name;
  shown_trace_only_ = true;
  applyResult(std::move(result));
}

void StudioApp::applyResult(DetectionResult result) {
  for (auto& entry : dataset_.entries) {
    if (entry.file != result.capture) continue;
    if (result.trace) {
      entry.status = CaptureStatus::Done;
      entry.targets = static_cast<int>(result.trace->targets.size());
      entry.accepted = static_cast<int>(std::count_if(result.trace->targets.begin(), result.trace->targets.end(),
                                                      [](const TargetTrace& t) { return t.accepted; }));
      entry.error.clear();
    } else {
      entry.status = CaptureStatus::Error;
      entry.error = result.error;
    }
  }
  // A newer request is on its way: this result only updates the dataset list.
  if (result.generation != runner_.latestGeneration() || result.capture != capture_) return;
  timings_.load_ms = result.load_ms;
  timings_.detect_ms = result.detect_ms;
  if (!result.trace) {
    status_.error = result.error;
    status_.text = "error: " + result.error;
    return;
  }
  status_.error.clear();
  const bool same_capture = trace_ && trace_->cloud == result.trace->cloud;
  trace_ = std::move(result.trace);
  view_.setTrace(trace_);
  image_.view.setTrace(trace_, capture_);
  if ((!same_capture || !labels_.document()) && !shown_trace_only_) openLabelsForCapture();
  // Point indices survive a re-run; everything else is renumbered.
  if (!(same_capture && selection_.kind == PickKind::Point)) selection_ = {};
  hovered_.reset();
  if (curve_target_ < 0 || curve_target_ >= static_cast<int>(trace_->targets.size()))
    curve_target_ = scene::defaultCurveTarget(*trace_);
  int accepted = 0;
  for (const auto& t : trace_->targets) accepted += t.accepted ? 1 : 0;
  char buf[256];
  std::snprintf(buf, sizeof buf, "%s: %d of %zu targets accepted (load %.0f ms, detect %.0f ms)",
                fs::path(capture_).filename().c_str(), accepted, trace_->targets.size(), timings_.load_ms,
                timings_.detect_ms);
  status_.text = buf;
  if (timings_.rerun_request) timings_.rerun_shown = true;
}

bool StudioApp::waitForDetection() {
  if (!runner_.busy()) return trace_ != nullptr && status_.error.empty();
  while (runner_.busy() && !window_.shouldClose()) frame();
  frame();  // one more so the result is on screen
  return trace_ != nullptr && status_.error.empty();
}

// ---------------------------------------------------------------- stage, selection

void StudioApp::setStage(Stage stage) {
  if (stage == stage_) return;
  stage_ = stage;
  view_.setStage(stage);
  timings_.stage_request = Clock::now();
}

void StudioApp::stepStage(int delta) {
  const int next = std::clamp(scene::stageIndex(stage_) + delta, 0, scene::kStageCount - 1);
  setStage(scene::kAllStages[next]);
}

void StudioApp::select(const PickId& id) {
  selection_ = id;
  if (id.target >= 0 && trace_ && id.target < static_cast<int>(trace_->targets.size())) curve_target_ = id.target;
}

void StudioApp::selectTarget(int target) {
  if (!trace_ || target < 0 || target >= static_cast<int>(trace_->targets.size())) return;
  PickId id;
  id.kind = PickKind::CuttingPoint;
  id.target = target;
  id.index = target;
  id.direction = trace_->targets[target].chosen_direction;
  select(id);
  view_.frameSelection(id);
}

void StudioApp::updateHighlight() {
  view_.setHighlight(selection_.valid() ? std::optional<PickId>(selection_) : std::nullopt, hovered_);
}

// ---------------------------------------------------------------- parameters

void StudioApp::setConfig(const DetectorConfig& config) {
  config_ = config;
  rerun();
}

void StudioApp::setParameter(const std::string& key, const std::string& value) {
  nlohmann::json parsed;
  try {
    parsed = nlohmann::json::parse(value);
  } catch (const std::exception&) {
    parsed = value;  // a bare file name
  }
  const nlohmann::json patch = {{key, parsed}};
  DetectorConfig next = configFromJsonText(patch.dump(), "parameter '" + key + "'", config_);
  validateConfig(next, "parameter '" + key + "'");
  setConfig(next);
}

void StudioApp::loadConfigFile(const std::string& file) {
  DetectorConfig loaded = loadConfig(file);
  validateConfig(loaded, file);
  std::snprintf(browser_.config_path, sizeof browser_.config_path, "%s", file.c_str());
  setConfig(loaded);
}

void StudioApp::saveConfigFile(const std::string& file) const { saveConfig(config_, file); }

// ---------------------------------------------------------------- view

void StudioApp::cameraPreset(const std::string& name) {
  if (name == "selection") {
    view_.frameSelection(selection_);
    return;
  }
  try {
    view_.applyPreset(name);
  } catch (const std::exception& e) {
    status_.error = status_.text = e.what();
  }
}

void StudioApp::orbit(double yaw_deg, double pitch_deg) {
  scene::Camera camera = view_.camera();
  orbitCamera(camera, view_.up(), yaw_deg, pitch_deg);
  view_.setCamera(camera, true);
}

void StudioApp::layersChanged() { view_.setLayers(layers_); }

std::optional<Eigen::Vector2f> StudioApp::windowPixelOf(const Eigen::Vector3f& world) const {
  const auto p = view_.project(world);
  if (!p) return std::nullopt;
  return Eigen::Vector2f(layout_.view.x + static_cast<float>(p->x()), layout_.view.y + static_cast<float>(p->y()));
}

// ---------------------------------------------------------------- frames

void StudioApp::handleDrops() { dropFiles(window_.takeDroppedFiles()); }

void StudioApp::dropFiles(const std::vector<std::string>& files) {
  if (files.empty()) return;
  if (files.size() == 1) {
    open(files.front());
    return;
  }
  // Several captures dropped at once become a dataset of just those.
  std::vector<std::string> captures;
  for (const auto& f : files)
    if (isCaptureFile(f)) captures.push_back(f);
  std::sort(captures.begin(), captures.end());
  if (captures.empty()) {
    status_.error = status_.text = files.front() + ": none of the dropped files is a capture (.pcd, .ply, .rgbd.json)";
    return;
  }
  dataset_.folder = fs::path(captures.front()).parent_path().string();
  dataset_.entries.clear();
  for (const auto& f : captures) {
    DatasetEntry entry;
    entry.file = f;
    dataset_.entries.push_back(entry);
  }
  dataset_.index = 0;
  openCapture(captures.front());
}

void StudioApp::handleShortcuts() {
  const ImGuiIO& io = ImGui::GetIO();
  if (io.WantTextInput) return;
  if (ImGui::IsKeyPressed(GLFW_KEY_RIGHT)) stepStage(+1);
  if (ImGui::IsKeyPressed(GLFW_KEY_LEFT)) stepStage(-1);
  if (ImGui::IsKeyPressed(GLFW_KEY_PAGE_DOWN) || ImGui::IsKeyPressed(GLFW_KEY_N)) nextCapture(+1);
  if (ImGui::IsKeyPressed(GLFW_KEY_PAGE_UP) || ImGui::IsKeyPressed(GLFW_KEY_P)) nextCapture(-1);
  if (ImGui::IsKeyPressed(GLFW_KEY_HOME)) setStage(Stage::Raw);
  if (ImGui::IsKeyPressed(GLFW_KEY_END)) setStage(Stage::Cut);
  for (int i = 0; i < scene::kStageCount; ++i)
    if (ImGui::IsKeyPressed(GLFW_KEY_1 + i, false)) setStage(scene::kAllStages[i]);
  if (ImGui::IsKeyPressed(GLFW_KEY_F, false) && !io.KeyCtrl) cameraPreset("selection");
  if (ImGui::IsKeyPressed(GLFW_KEY_R, false) && !io.KeyCtrl) cameraPreset("reset");
  if (ImGui::IsKeyPressed(GLFW_KEY_ESCAPE, false) && !labels_.widthStart()) select({});
  if (ImGui::IsKeyPressed(GLFW_KEY_F5, false)) rerun();
  if (ImGui::IsKeyPressed(GLFW_KEY_I, false) && !io.KeyCtrl && !prefs_.image_side_by_side)
    showImageTab(!prefs_.image_tab);
  if (ImGui::IsKeyPressed(GLFW_KEY_F12, false)) {
    const std::string file =
        (fs::path(browser_.screenshot_folder.empty() ? browser_.folder : browser_.screenshot_folder) /
         ("cutpoint_view_" + std::string(scene::stageName(stage_)) + ".png"))
            .string();
    try {
      saveViewScreenshot(file);
      status_.text = "saved " + file;
    } catch (const std::exception& e) {
      status_.error = status_.text = e.what();
    }
  }
}

void StudioApp::computeLayout() {
  const float W = static_cast<float>(window_.width()), H = static_cast<float>(window_.height());
  if (W != static_cast<float>(layout_.width) || H != static_cast<float>(layout_.height)) {
    layout_.relayout = true;
    layout_.width = static_cast<int>(W);
    layout_.height = static_cast<int>(H);
  }
  const float menu_h = ImGui::GetFrameHeight();
  const float status_h = ImGui::GetFrameHeight() + 6.f;
  const float left_w = std::clamp(W * 0.21f, 250.f, 420.f);
  const float right_w = std::clamp(W * 0.23f, 270.f, 460.f);
  const float center_w = std::max(200.f, W - left_w - right_w);
  const float content_h = std::max(200.f, H - menu_h - status_h);
  const float curves_h = std::clamp(content_h * 0.30f, 140.f, 330.f);
  const float dag_w = std::round(center_w * 0.36f);  // the DAG panel beside the curves
  layout_.menu = {0, 0, W, menu_h};
  layout_.left = {0, menu_h, left_w, content_h};
  layout_.right = {left_w + center_w, menu_h, right_w, content_h};
  // A strip above the centre picks the 3D view, the image, or both side by side.
  const float mode_h = ImGui::GetFrameHeight() + 8.f;
  layout_.mode = {left_w, menu_h, center_w, mode_h};
  layout_.view_area = {left_w, menu_h + mode_h, center_w, content_h - curves_h - mode_h};
  layout_.image_area = layout_.view_area;
  if (prefs_.image_side_by_side) {
    layout_.view_area.w = std::floor(center_w * 0.5f);
    layout_.image_area.x = layout_.view_area.x + layout_.view_area.w;
    layout_.image_area.w = center_w - layout_.view_area.w;
  }
  layout_.curves = {left_w, menu_h + content_h - curves_h, center_w - dag_w, curves_h};
  layout_.dag = {left_w + center_w - dag_w, menu_h + content_h - curves_h, dag_w, curves_h};
  layout_.status = {0, H - status_h, W, status_h};
}

void StudioApp::frame(const SyntheticInput* input, RgbImage* capture) {
  timer_.frameStart();
  window_.beginFrame(input);
  handleDrops();
  while (auto result = runner_.poll()) applyResult(std::move(*result));
  computeLayout();
  handleShortcuts();
  handleLabelShortcuts();
  hovered_.reset();  // the panels set it again while the cursor is on a row or a curve

  drawMenuBar();
  drawFilesPanel();
  drawLayersPanel();
  drawParametersPanel();
  drawTargetsPanel();
  drawInspectorPanel();
  drawCurvesPanel();
  drawDagPanel();
  drawViewModeBar();
  layout_.image_shown = prefs_.image_side_by_side || prefs_.image_tab;
  if (layout_.image_shown) drawImagePanel();
  if (prefs_.image_side_by_side || !prefs_.image_tab)
    drawViewPanel();  // last: hover and selection changes of this frame show at once
  drawRefitWindow();  // floats over the view
  if (!options_.camera.empty() && trace_ && view_.width() > 1) {
    cameraPreset(options_.camera);
    options_.camera.clear();
  }
  drawStatusBar();
  layout_.relayout = false;
  // Idle frame: build one more stage layer ahead, so later steps are instant.
  if (!view_drag_.active() && !view_.lastRenderThinned() && !runner_.busy()) view_.prefetch();

  window_.endFrame({0.08f, 0.08f, 0.09f}, capture);
  if (timings_.stage_request) {
    timings_.stage_latency_ms = msSince(*timings_.stage_request);
    timings_.stage_request.reset();
  }
  if (timings_.rerun_shown && timings_.rerun_request) {
    timings_.rerun_latency_ms = msSince(*timings_.rerun_request);
    timings_.rerun_request.reset();
  }
  timings_.rerun_shown = false;
  if (quit_) window_.requestClose();
}

int StudioApp::run() {
  // An idle studio sleeps until input arrives; ImGui wants a few frames
  // after each event to settle hover states, so a short streak is drawn.
  int busy_frames = 0;
  while (!window_.shouldClose()) {
    const bool idle = !runner_.busy() && !view_drag_.active() && view_.settled() && options_.camera.empty();
    busy_frames = idle ? busy_frames - 1 : kFramesAfterActivity;
    if (busy_frames <= 0) window_.waitEvents(kIdleWaitSeconds);
    frame();
  }
  return 0;
}

RgbImage StudioApp::captureWindow() {
  RgbImage image;
  frame(nullptr, &image);
  return image;
}

RgbImage StudioApp::captureView() { return view_.readPixels(); }

void StudioApp::saveScreenshot(const std::string& file) { savePng(captureWindow(), file); }
void StudioApp::saveViewScreenshot(const std::string& file) { savePng(captureView(), file); }

void StudioApp::resize(int width, int height) { window_.setSize(width, height); }

}  // namespace cutpoint::studio
