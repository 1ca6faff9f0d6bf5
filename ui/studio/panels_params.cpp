// The Layers panel (what the view shows) and the Parameters panel (every
// DetectorConfig knob; a change re-runs detection on the worker thread).
#include <filesystem>

#include "panel_util.h"

namespace cutpoint::studio {
namespace fs = std::filesystem;
using scene::Stage;

void StudioApp::drawLayersPanel() {
  Rect r = left_rect_;
  r.y += left_rect_.h * 0.36f;
  r.h = left_rect_.h * 0.24f;
  placeNextWindow(r, relayout_);
  ImGui::Begin("Layers");
  const int s = scene::stageIndex(stage_);
  bool changed = false;
  ImGui::Text("Stage: %s", scene::stageTitle(stage_));
  scene::LayerStyle& style = layers_.layers[s];
  changed |= ImGui::Checkbox("show layer", &style.visible);
  ImGui::SameLine();
  ImGui::SetNextItemWidth(-1);
  changed |= ImGui::SliderFloat("##layer_opacity", &style.opacity, 0.05f, 1.f, "layer opacity %.2f");
  if (stage_ != Stage::Raw) {
    changed |= ImGui::Checkbox("raw cloud under", &layers_.raw_under);
    ImGui::SameLine();
    ImGui::SetNextItemWidth(-1);
    changed |= ImGui::SliderFloat("##raw_opacity", &layers_.raw_under_opacity[s], 0.f, 1.f, "raw opacity %.2f");
  }
  if (changed) layersChanged();

  // Options that change geometry (rebuild the scene).
  scene::SceneOptions build = view_.buildOptions();
  bool rebuild = false;
  if (trace_) {
    std::string current = build.target < 0 ? "all targets" : "target " + std::to_string(build.target);
    ImGui::SetNextItemWidth(-1);
    if (ImGui::BeginCombo("##target_filter", current.c_str())) {
      if (ImGui::Selectable("all targets", build.target < 0)) { build.target = -1; rebuild = true; }
      for (int t = 0; t < static_cast<int>(trace_->targets.size()); ++t)
        if (ImGui::Selectable(("target " + std::to_string(t)).c_str(), build.target == t)) { build.target = t; rebuild = true; }
      ImGui::EndCombo();
    }
    // Directions are the same for every target of a trace.
    std::vector<std::string> names;
    if (!trace_->targets.empty())
      for (const auto& d : trace_->targets.front().directions) names.push_back(d.name);
    const std::string dir_label = build.direction < 0 || build.direction >= static_cast<int>(names.size())
                                      ? "chosen direction" : names[build.direction];
    ImGui::SetNextItemWidth(-1);
    if (ImGui::BeginCombo("##direction", dir_label.c_str())) {
      if (ImGui::Selectable("chosen direction", build.direction < 0)) { build.direction = -1; rebuild = true; }
      for (int d = 0; d < static_cast<int>(names.size()); ++d)
        if (ImGui::Selectable(names[d].c_str(), build.direction == d)) { build.direction = d; rebuild = true; }
      ImGui::EndCombo();
    }
    int colouring = build.dag_coloring == scene::DagColoring::Role ? 0 : 1;
    ImGui::SetNextItemWidth(-1);
    if (ImGui::Combo("##dag_colouring", &colouring, "DAG nodes by role\0DAG nodes by D\0")) {
      build.dag_coloring = colouring == 0 ? scene::DagColoring::Role : scene::DagColoring::Mahalanobis;
      rebuild = true;
    }
    rebuild |= ImGui::Checkbox("SVM labels as voxels", &build.svm_as_voxels);
  }
  if (rebuild) view_.setBuildOptions(build);
  ImGui::End();
}

namespace {
constexpr float kKnobWidth = 0.42f;  // of the panel; the rest is the knob's name
// ImGui widgets per knob type; each returns true when the value changed.
bool knob(const char* label, float& v, float lo, float hi, const char* format, float display_scale = 1.f) {
  float shown = v * display_scale;
  ImGui::SetNextItemWidth(ImGui::GetContentRegionAvail().x * kKnobWidth);
  if (!ImGui::DragFloat(label, &shown, (hi - lo) * display_scale / 400.f, lo * display_scale, hi * display_scale, format,
                        ImGuiSliderFlags_AlwaysClamp))
    return false;
  v = shown / display_scale;
  return true;
}
bool knob(const char* label, int& v, int lo, int hi) {
  ImGui::SetNextItemWidth(ImGui::GetContentRegionAvail().x * kKnobWidth);
  return ImGui::DragInt(label, &v, 0.25f, lo, hi, "%d", ImGuiSliderFlags_AlwaysClamp);
}
bool fileKnob(const char* label, std::string& v) {
  char buf[512];
  std::snprintf(buf, sizeof buf, "%s", v.c_str());
  ImGui::SetNextItemWidth(ImGui::GetContentRegionAvail().x * kKnobWidth);
  if (!ImGui::InputText(label, buf, sizeof buf, ImGuiInputTextFlags_EnterReturnsTrue)) return false;
  v = buf;
  return true;
}
}  // namespace

void StudioApp::drawParametersPanel() {
  Rect r = left_rect_;
  r.y += left_rect_.h * 0.60f;
  r.h = left_rect_.h * 0.40f;
  placeNextWindow(r, relayout_);
  ImGui::Begin("Parameters");
  DetectorConfig c = config_;
  bool changed = false;
  constexpr float kMm = 1000.f;  // lengths are edited in millimetres (SPEC: the GUI shows mm)

  if (ImGui::TreeNodeEx("1 Voxels", ImGuiTreeNodeFlags_DefaultOpen)) {
    changed |= knob("sparse voxel", c.sparse_voxel_size, 0.002f, 0.05f, "%.1f mm", kMm);
    changed |= knob("dense voxel", c.dense_voxel_size, 0.0005f, 0.02f, "%.2f mm", kMm);
    changed |= knob("min pts / sparse", c.min_points_per_sparse_voxel, 1, 50);
    changed |= knob("min pts / dense", c.min_points_per_dense_voxel, 1, 50);
    ImGui::TreePop();
  }
  if (ImGui::TreeNodeEx("2 Colour, clusters", ImGuiTreeNodeFlags_DefaultOpen)) {
    changed |= fileKnob("SVM file", c.svm_file);
    changed |= knob("colour LUT bits", c.colour_lut_bits, 0, 8);
    changed |= knob("min cluster voxels", c.min_cluster_voxels, 1, 200);
    ImGui::TreePop();
  }
  if (ImGui::TreeNodeEx("3 Expansion", ImGuiTreeNodeFlags_DefaultOpen)) {
    changed |= knob("growth height", c.max_growth_height, 0.005f, 0.3f, "%.0f mm", kMm);
    changed |= knob("growth radius", c.max_growth_radius, 0.005f, 0.3f, "%.0f mm", kMm);
    changed |= knob("floor below top", c.growth_floor_below_top, 0.f, 0.05f, "%.1f mm", kMm);
    float up[3] = {c.up.x(), c.up.y(), c.up.z()};
    ImGui::SetNextItemWidth(ImGui::GetContentRegionAvail().x * kKnobWidth);
    if (ImGui::DragFloat3("up (config)", up, 0.01f, -1.f, 1.f, "%.2f")) {
      c.up = Eigen::Vector3f(up[0], up[1], up[2]);
      changed |= c.up.norm() > 1e-3f;
    }
    helpMarker("Used when neither --up nor the capture's manifest gives one.");
    ImGui::TreePop();
  }
  if (ImGui::TreeNodeEx("4 Slices, DAG", ImGuiTreeNodeFlags_DefaultOpen)) {
    changed |= knob("slice thickness", c.slice_thickness, 0.f, 0.02f, "%.2f mm", kMm);
    helpMarker("0 = the dense voxel size");
    changed |= knob("end-effector angle", c.end_effector_angle_deg, -90.f, 90.f, "%.0f deg");
    changed |= ImGui::Checkbox("vertical", &c.search_vertical);
    ImGui::SameLine();
    changed |= ImGui::Checkbox("horizontal (both signs)", &c.search_horizontal);
    ImGui::TreePop();
  }
  if (ImGui::TreeNodeEx("5 Paths, cut", ImGuiTreeNodeFlags_DefaultOpen)) {
    changed |= fileKnob("stats file", c.stats_file);
    changed |= knob("max paths", c.max_paths, 1, 100000);
    changed |= knob("hill-climb window", c.hill_climb_window, 1, 20);
    changed |= knob("hill-climb restarts", c.hill_climb_restarts, 1, 256);
    int seed = static_cast<int>(c.seed);
    if (knob("seed", seed, 0, 1 << 30)) {
      c.seed = static_cast<unsigned>(seed);
      changed = true;
    }
    changed |= knob("peduncle max D", c.peduncle_max_mahalanobis, 0.1f, 100.f, "%.2f");
    changed |= knob("stem width sigmas", c.stem_min_width_sigmas, 0.5f, 20.f, "%.1f");
    ImGui::TreePop();
  }

  if (changed) {
    try {
      validateConfig(c, "parameters");
      config_ = c;
      config_dirty_ = true;
      if (auto_rerun_) rerun();
    } catch (const std::exception& e) {
      error_ = status_ = e.what();
    }
  }
  ImGui::Separator();
  ImGui::Checkbox("re-run on change", &auto_rerun_);
  ImGui::SameLine();
  ImGui::BeginDisabled(capture_.empty());
  if (ImGui::Button("Re-run (F5)")) rerun();
  ImGui::EndDisabled();
  ImGui::SameLine();
  if (ImGui::Button("Defaults")) setConfig(DetectorConfig{});

  ImGui::SetNextItemWidth(-110);
  ImGui::InputTextWithHint("##config_path", "config.json", config_path_, sizeof config_path_);
  ImGui::SameLine();
  if (ImGui::Button("Load")) {
    try {
      loadConfigFile(config_path_);
      status_ = std::string("loaded ") + config_path_;
    } catch (const std::exception& e) {
      error_ = status_ = e.what();
    }
  }
  ImGui::SameLine();
  if (ImGui::Button("Save")) {
    try {
      saveConfigFile(config_path_);
      config_dirty_ = false;
      status_ = std::string("saved ") + config_path_;
    } catch (const std::exception& e) {
      error_ = status_ = e.what();
    }
  }
  ImGui::End();
}

}  // namespace cutpoint::studio
