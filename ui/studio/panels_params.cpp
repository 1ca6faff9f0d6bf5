// The Layers panel (what the view shows) and the Parameters panel (every
// DetectorConfig knob; a change re-runs detection on the worker thread).
#include <cstring>
#include <filesystem>
#include <variant>

#include "cutpoint/studio/panel_util.h"

namespace cutpoint::studio {
namespace fs = std::filesystem;
using scene::Stage;

void StudioApp::drawLayersPanel() {
  Rect r = layout_.left;
  r.y += layout_.left.h * 0.36f;
  r.h = layout_.left.h * 0.24f;
  placeNextWindow(r, layout_.relayout);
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
      if (ImGui::Selectable("all targets", build.target < 0)) {
        build.target = -1;
        rebuild = true;
      }
      for (int t = 0; t < static_cast<int>(trace_->targets.size()); ++t)
        if (ImGui::Selectable(("target " + std::to_string(t)).c_str(), build.target == t)) {
          build.target = t;
          rebuild = true;
        }
      ImGui::EndCombo();
    }
    // Directions are the same for every target of a trace.
    std::vector<std::string> names;
    if (!trace_->targets.empty())
      for (const auto& d : trace_->targets.front().directions) names.push_back(d.name);
    const std::string dir_label = build.direction < 0 || build.direction >= static_cast<int>(names.size())
                                      ? "chosen direction"
                                      : names[build.direction];
    ImGui::SetNextItemWidth(-1);
    if (ImGui::BeginCombo("##direction", dir_label.c_str())) {
      if (ImGui::Selectable("chosen direction", build.direction < 0)) {
        build.direction = -1;
        rebuild = true;
      }
      for (int d = 0; d < static_cast<int>(names.size()); ++d)
        if (ImGui::Selectable(names[d].c_str(), build.direction == d)) {
          build.direction = d;
          rebuild = true;
        }
      ImGui::EndCombo();
    }
    int coloring = build.dag_coloring == scene::DagColoring::Role ? 0 : 1;
    ImGui::SetNextItemWidth(-1);
    if (ImGui::Combo("##dag_colouring", &coloring, "DAG nodes by role\0DAG nodes by D\0")) {
      build.dag_coloring = coloring == 0 ? scene::DagColoring::Role : scene::DagColoring::Mahalanobis;
      rebuild = true;
    }
    rebuild |= ImGui::Checkbox("SVM labels as voxels", &build.svm_as_voxels);
  }
  if (rebuild) view_.setBuildOptions(build);
  ImGui::End();
}

namespace {
constexpr float kKnobWidth = 0.42f;  // of the panel; the rest is the knob's name
constexpr float kMm = 1000.f;        // lengths are edited in millimetres (the GUI shows mm; files hold metres)

// One row of the Parameters panel per DetectorConfig field (parameterKeys()
// lists them, and a test checks the list against the config's JSON keys).
struct FloatKnob {
  float DetectorConfig::*field;
  float lo, hi;
  const char* format;
  float scale;  // shown value = field * scale
};
struct IntKnob {
  int DetectorConfig::*field;
  int lo, hi;
};
struct UnsignedKnob {
  unsigned DetectorConfig::*field;
  int lo, hi;
};
struct BoolKnob {
  bool DetectorConfig::*field;
};
struct FileKnob {
  std::string DetectorConfig::*field;
};
struct VectorKnob {
  Eigen::Vector3f DetectorConfig::*field;
};
struct Knob {
  const char* key;
  const char* label;
  const char* section;
  std::variant<FloatKnob, IntKnob, UnsignedKnob, BoolKnob, FileKnob, VectorKnob> widget;
  const char* help = nullptr;
};

const std::vector<Knob>& knobs() {
  using C = DetectorConfig;
  static const std::vector<Knob> table = {
      {"sparse_voxel_size", "sparse voxel", "1 Voxels",
       FloatKnob{&C::sparse_voxel_size, 0.002f, 0.05f, "%.1f mm", kMm}},
      {"dense_voxel_size", "dense voxel", "1 Voxels", FloatKnob{&C::dense_voxel_size, 0.0005f, 0.02f, "%.2f mm", kMm}},
      {"max_range", "max range", "1 Voxels", FloatKnob{&C::max_range, 0.2f, 10.f, "%.2f m", 1.f},
       "Points farther from the camera are ignored."},
      {"min_points_per_sparse_voxel", "min pts / sparse", "1 Voxels", IntKnob{&C::min_points_per_sparse_voxel, 1, 50}},
      {"min_points_per_dense_voxel", "min pts / dense", "1 Voxels", IntKnob{&C::min_points_per_dense_voxel, 1, 50}},
      {"svm_file", "SVM file", "2 Colour, clusters", FileKnob{&C::svm_file}, "Enter applies; relative to assets/."},
      {"colour_lut_bits", "colour LUT bits", "2 Colour, clusters", IntKnob{&C::color_lut_bits, 0, 8}},
      {"min_cluster_voxels", "min cluster voxels", "2 Colour, clusters", IntKnob{&C::min_cluster_voxels, 1, 200}},
      {"second_top_min_distance", "second top distance", "2 Colour, clusters",
       FloatKnob{&C::second_top_min_distance, 0.f, 0.2f, "%.0f mm", kMm},
       "A cluster's local top this far across up from every other is one more target (0 = one per cluster)."},
      {"second_top_max_drop", "second top max drop", "2 Colour, clusters",
       FloatKnob{&C::second_top_max_drop, 0.f, 0.2f, "%.0f mm", kMm},
       "A further top lies at most this far below the cluster's highest point."},
      {"up", "up (config)", "3 Expansion", VectorKnob{&C::up},
       "Used when neither --up nor the capture's manifest gives one."},
      {"max_growth_height", "growth height", "3 Expansion",
       FloatKnob{&C::max_growth_height, 0.005f, 0.3f, "%.0f mm", kMm}},
      {"max_growth_radius", "growth radius", "3 Expansion",
       FloatKnob{&C::max_growth_radius, 0.005f, 0.3f, "%.0f mm", kMm}},
      {"growth_floor_below_top", "floor below top", "3 Expansion",
       FloatKnob{&C::growth_floor_below_top, 0.f, 0.05f, "%.1f mm", kMm}},
      {"growth_steps_never_down", "steps never down", "3 Expansion", BoolKnob{&C::growth_steps_never_down},
       "On: every growth step goes up or sideways. Off: anywhere above the floor."},
      {"occlusion_bridge_depth", "occlusion bridge", "4 Slices, DAG",
       FloatKnob{&C::occlusion_bridge_depth, 0.f, 0.1f, "%.1f mm", kMm}, "0 = plain 26-adjacency (the paper's)."},
      {"slice_thickness", "slice thickness", "4 Slices, DAG",
       FloatKnob{&C::slice_thickness, 0.f, 0.02f, "%.2f mm", kMm}, "0 = the dense voxel size."},
      {"end_effector_angle_deg", "end-effector angle", "4 Slices, DAG",
       FloatKnob{&C::end_effector_angle_deg, -90.f, 90.f, "%.0f deg", 1.f}},
      {"search_vertical", "vertical search", "4 Slices, DAG", BoolKnob{&C::search_vertical}},
      {"search_horizontal", "horizontal search", "4 Slices, DAG", BoolKnob{&C::search_horizontal}, "Both signs."},
      {"stats_file", "stats file", "5 Paths, cut", FileKnob{&C::stats_file}, "Enter applies; relative to assets/."},
      {"max_paths", "max paths", "5 Paths, cut", IntKnob{&C::max_paths, 1, 100000}},
      {"hill_climb_window", "hill-climb window", "5 Paths, cut", IntKnob{&C::hill_climb_window, 1, 20}},
      {"hill_climb_restarts", "hill-climb restarts", "5 Paths, cut", IntKnob{&C::hill_climb_restarts, 1, 256}},
      {"seed", "seed", "5 Paths, cut", UnsignedKnob{&C::seed, 0, 1 << 30}},
      {"peduncle_max_mahalanobis", "peduncle max D", "5 Paths, cut",
       FloatKnob{&C::peduncle_max_mahalanobis, 0.1f, 100.f, "%.2f", 1.f}},
      {"stem_min_width_sigmas", "stem width sigmas", "5 Paths, cut",
       FloatKnob{&C::stem_min_width_sigmas, 0.5f, 20.f, "%.1f", 1.f}},
      {"calyx_height", "calyx height", "5 Paths, cut", FloatKnob{&C::calyx_height, 0.f, 0.05f, "%.1f mm", kMm}},
      {"min_stem_clearance", "min stem clearance", "5 Paths, cut",
       FloatKnob{&C::min_stem_clearance, 0.f, 0.03f, "%.1f mm", kMm}},
      {"cut_search", "cut search", "6 Stem, trace", FileKnob{&C::cut_search},
       "trace (default: stem model and traced peduncle) or dag (the paper's); Enter applies."},
      {"max_target_range", "max target range", "6 Stem, trace",
       FloatKnob{&C::max_target_range, 0.f, 3.f, "%.2f m", 1.f},
       "Farther fruit: not visible at this range. 0 = no limit."},
      {"stem_preferred_tilt_deg", "stem preferred tilt", "6 Stem, trace",
       FloatKnob{&C::stem_preferred_tilt_deg, 0.f, 90.f, "%.0f deg", 1.f},
       "Lines this upright are searched first; wider, to the max tilt, only where none is a stem."},
      {"stem_max_tilt_deg", "stem max tilt", "6 Stem, trace",
       FloatKnob{&C::stem_max_tilt_deg, 0.f, 90.f, "%.0f deg", 1.f}},
      {"stem_band_half_width", "stem band half-width", "6 Stem, trace",
       FloatKnob{&C::stem_band_half_width, 0.001f, 0.03f, "%.1f mm", kMm}},
      {"stem_band_depth", "stem band depth", "6 Stem, trace",
       FloatKnob{&C::stem_band_depth, 0.001f, 0.05f, "%.1f mm", kMm}},
      {"stem_refit_band_depth", "stem refit band depth", "6 Stem, trace",
       FloatKnob{&C::stem_refit_band_depth, 0.001f, 0.05f, "%.1f mm", kMm}},
      {"stem_min_length", "stem min length", "6 Stem, trace",
       FloatKnob{&C::stem_min_length, 0.005f, 0.2f, "%.0f mm", kMm}},
      {"stem_min_inliers_per_voxel", "stem min inliers / voxel", "6 Stem, trace",
       FloatKnob{&C::stem_min_inliers_per_voxel, 0.f, 20.f, "%.1f", 1.f},
       "Inliers per dense voxel length along the axis: fewer is a scatter, not a stem's surface."},
      {"stem_max_radius", "stem max radius", "6 Stem, trace",
       FloatKnob{&C::stem_max_radius, 0.002f, 0.05f, "%.1f mm", kMm}},
      {"stem_fit_iterations", "stem fit iterations", "6 Stem, trace", IntKnob{&C::stem_fit_iterations, 1, 100000}},
      {"trace_min_free_length", "trace min free length", "6 Stem, trace",
       FloatKnob{&C::trace_min_free_length, 0.f, 0.05f, "%.1f mm", kMm}},
      {"trace_stem_contact", "trace stem contact", "6 Stem, trace",
       FloatKnob{&C::trace_stem_contact, 0.f, 0.02f, "%.1f mm", kMm},
       "A path ends this close to the stem's surface; 0 = beside a stem voxel."},
      {"trace_hidden_contact", "trace hidden contact", "6 Stem, trace",
       FloatKnob{&C::trace_hidden_contact, 0.f, 0.03f, "%.1f mm", kMm},
       "Where no path reaches the stem, one may end behind the stem's silhouette within this of its surface (0 = "
       "never)."},
      {"trace_free_bridge_depth", "trace free bridge depth", "6 Stem, trace",
       FloatKnob{&C::trace_free_bridge_depth, 0.f, 0.05f, "%.1f mm", kMm},
       "Depth a trace step between free voxels may bridge; steps off the fruit bridge the occlusion depth."},
      {"min_fruit_clearance", "min fruit clearance", "6 Stem, trace",
       FloatKnob{&C::min_fruit_clearance, 0.f, 0.02f, "%.1f mm", kMm},
       "No cut this close to the fruit along the trace (the calyx)."},
      {"stem_clearance_full_range", "stem clearance full range", "6 Stem, trace",
       FloatKnob{&C::stem_clearance_full_range, 0.f, 3.f, "%.2f m", 1.f},
       "Beyond this depth the stem clearance grows with depth (the fit's error does). 0 = never."},
      {"far_from", "far from", "6 Stem, trace", FloatKnob{&C::far_from, 0.f, 3.f, "%.2f m", 1.f},
       "Beyond this depth: smoothed depth, single-point dense voxels, clearance across the view, the surface test. "
       "0 = never."},
      {"far_smoothing_tolerance", "far smoothing tolerance", "6 Stem, trace",
       FloatKnob{&C::far_smoothing_tolerance, 0.001f, 0.1f, "%.3f m/m2", 1.f},
       "Far depth smoothing: neighbours within this times z^2 of a pixel's depth."},
      {"far_width_pixels", "far width pixels", "6 Stem, trace", FloatKnob{&C::far_width_pixels, 0.f, 3.f, "%.2f", 1.f},
       "A far node's width is its points' extent plus this many pixels (the extent is a pixel short). 0 = off."},
      {"far_front_clearance", "far front clearance", "6 Stem, trace",
       FloatKnob{&C::far_front_clearance, 0.f, 0.02f, "%.1f mm", kMm},
       "A far node in front of the stem's silhouette is clear by depth when this much beyond the clearance (in 3D), "
       "judged where the silhouette leaves a chain too short. 0 = off."},
      {"far_front_min_stem_length", "far front min stem length", "6 Stem, trace",
       FloatKnob{&C::far_front_min_stem_length, 0.f, 0.2f, "%.0f mm", kMm},
       "The clearance by depth only on a stem fitted over at least this length (a short fit's depth is uncertain)."},
      {"far_cut_depth_from_free_part", "far cut depth from free part", "6 Stem, trace",
       BoolKnob{&C::far_cut_depth_from_free_part},
       "A far cut's depth is its free part's mean, moved back to the peduncle's axis."},
      {"near_cut_axis_clearance", "near cut axis clearance", "6 Stem, trace",
       FloatKnob{&C::near_cut_axis_clearance, 0.f, 0.02f, "%.1f mm", kMm},
       "A nearer cut moves back to its free part's axis where that lies behind it and at least this far from the "
       "fitted stem's surface. 0 = off."},
      {"surface_test_band", "surface test band", "6 Stem, trace",
       FloatKnob{&C::surface_test_band, 0.001f, 0.02f, "%.1f mm", kMm},
       "Far cuts: pixels this wide beside the widest peduncle are sampled on both sides."},
      {"surface_depth_gap", "surface depth gap", "6 Stem, trace",
       FloatKnob{&C::surface_depth_gap, 0.f, 0.05f, "%.1f mm", kMm},
       "A sample this far behind the cut (or with no return) is open: scene behind, not a surface."},
      {"surface_open_share", "surface open share", "6 Stem, trace",
       FloatKnob{&C::surface_open_share, 0.f, 1.f, "%.2f", 1.f},
       "A side with less of its samples open is a surface: the cut lies on a leaf's face."},
      {"surface_stem_margin", "surface stem margin", "6 Stem, trace",
       FloatKnob{&C::surface_stem_margin, 0.f, 0.02f, "%.1f mm", kMm},
       "Samples this close to the fitted stem's surface are the stem, left out of the surface test."},
      {"trace_max_paths", "trace junctions tried", "6 Stem, trace", IntKnob{&C::trace_max_paths, 1, 10000}},
      {"trace_gap_voxels", "trace gap voxels", "6 Stem, trace", IntKnob{&C::trace_gap_voxels, 0, 3},
       "Where no path exists, steps may jump this many missing voxels (0 = none)."},
      {"trace_contact_passes", "trace contact passes", "6 Stem, trace", IntKnob{&C::trace_contact_passes, 0, 100},
       "Searches again with a fruit-stem contact barred when every path crosses it (0 = none)."},
      {"trace_max_stem_chroma_gap", "trace max stem colour gap", "6 Stem, trace",
       FloatKnob{&C::trace_max_stem_chroma_gap, 0.f, 0.3f, "%.3f", 1.f},
       "A cut whose chromaticity lies farther than this from the stem's is on a sepal or a leaf (0 = no test)."},
      {"trace_cut", "trace cut", "6 Stem, trace", FileKnob{&C::trace_cut},
       "middle (default) or first_minimum (the paper's hill climbing); Enter applies."},
  };
  return table;
}

// Draws one knob; true when the user changed it.
bool drawKnob(const Knob& k, DetectorConfig& c) {
  ImGui::PushID(k.key);
  bool changed = false;
  const float width = ImGui::GetContentRegionAvail().x * kKnobWidth;
  std::visit(
      [&](const auto& w) {
        using W = std::decay_t<decltype(w)>;
        if constexpr (std::is_same_v<W, FloatKnob>) {
          float shown = c.*w.field * w.scale;
          ImGui::SetNextItemWidth(width);
          if (ImGui::DragFloat(k.label, &shown, (w.hi - w.lo) * w.scale / 400.f, w.lo * w.scale, w.hi * w.scale,
                               w.format, ImGuiSliderFlags_AlwaysClamp)) {
            c.*w.field = shown / w.scale;
            changed = true;
          }
        } else if constexpr (std::is_same_v<W, IntKnob>) {
          ImGui::SetNextItemWidth(width);
          changed = ImGui::DragInt(k.label, &(c.*w.field), 0.25f, w.lo, w.hi, "%d", ImGuiSliderFlags_AlwaysClamp);
        } else if constexpr (std::is_same_v<W, UnsignedKnob>) {
          int v = static_cast<int>(c.*w.field);
          ImGui::SetNextItemWidth(width);
          if (ImGui::DragInt(k.label, &v, 0.25f, w.lo, w.hi, "%d", ImGuiSliderFlags_AlwaysClamp)) {
            c.*w.field = static_cast<unsigned>(v);
            changed = true;
          }
        } else if constexpr (std::is_same_v<W, BoolKnob>) {
          changed = ImGui::Checkbox(k.label, &(c.*w.field));
        } else if constexpr (std::is_same_v<W, FileKnob>) {
          char buf[512];
          std::snprintf(buf, sizeof buf, "%s", (c.*w.field).c_str());
          ImGui::SetNextItemWidth(width);
          if (ImGui::InputText(k.label, buf, sizeof buf, ImGuiInputTextFlags_EnterReturnsTrue)) {
            c.*w.field = buf;
            changed = true;
          }
        } else if constexpr (std::is_same_v<W, VectorKnob>) {
          Eigen::Vector3f& v = c.*w.field;
          float xyz[3] = {v.x(), v.y(), v.z()};
          ImGui::SetNextItemWidth(width);
          if (ImGui::DragFloat3(k.label, xyz, 0.01f, -1.f, 1.f, "%.2f") &&
              Eigen::Vector3f(xyz[0], xyz[1], xyz[2]).norm() > 1e-3f) {
            v = Eigen::Vector3f(xyz[0], xyz[1], xyz[2]);
            changed = true;
          }
        }
      },
      k.widget);
  if (k.help) helpMarker(k.help);
  ImGui::PopID();
  return changed;
}
}  // namespace

std::vector<std::string> parameterKeys() {
  std::vector<std::string> keys;
  for (const Knob& k : knobs()) keys.push_back(k.key);
  return keys;
}

void StudioApp::drawParametersPanel() {
  Rect r = layout_.left;
  r.y += layout_.left.h * 0.60f;
  r.h = layout_.left.h * 0.40f;
  placeNextWindow(r, layout_.relayout);
  ImGui::Begin("Parameters");
  ImGui::Checkbox("re-run on change", &browser_.auto_rerun);
  ImGui::SameLine();
  ImGui::BeginDisabled(capture_.empty());
  if (ImGui::Button("Re-run (F5)")) rerun();
  ImGui::EndDisabled();
  ImGui::SameLine();
  if (ImGui::Button("Defaults")) setConfig(DetectorConfig{});

  ImGui::SetNextItemWidth(-110);
  ImGui::InputTextWithHint("##config_path", "config.json", browser_.config_path, sizeof browser_.config_path);
  ImGui::SameLine();
  if (ImGui::Button("Load")) {
    try {
      loadConfigFile(browser_.config_path);
      status_.text = std::string("loaded ") + browser_.config_path;
    } catch (const std::exception& e) {
      status_.error = status_.text = e.what();
    }
  }
  ImGui::SameLine();
  if (ImGui::Button("Save")) {
    try {
      saveConfigFile(browser_.config_path);
      browser_.config_dirty = false;
      status_.text = std::string("saved ") + browser_.config_path;
    } catch (const std::exception& e) {
      status_.error = status_.text = e.what();
    }
  }
  ImGui::Separator();
  DetectorConfig c = config_;
  bool changed = false;
  const char* open_section = nullptr;
  bool section_open = false;
  for (const Knob& k : knobs()) {
    if (!open_section || std::strcmp(open_section, k.section) != 0) {
      if (section_open) ImGui::TreePop();
      open_section = k.section;
      section_open = ImGui::TreeNodeEx(k.section, ImGuiTreeNodeFlags_DefaultOpen);
    }
    if (section_open) changed |= drawKnob(k, c);
  }
  if (section_open) ImGui::TreePop();

  if (changed) {
    try {
      validateConfig(c, "parameters");
      config_ = c;
      browser_.config_dirty = true;
      if (browser_.auto_rerun) rerun();
    } catch (const std::exception& e) {
      status_.error = status_.text = e.what();
    }
  }
  ImGui::End();
}

}  // namespace cutpoint::studio
