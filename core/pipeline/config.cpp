#include "cutpoint/pipeline/config.h"

#include <cmath>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>

#include "cutpoint/io/atomic_file.h"
#include "cutpoint/io/errors.h"
#include "cutpoint/io/json_file.h"

namespace cutpoint {
using nlohmann::json;

namespace {

// One list of the fields serves reading, writing and the unknown-key check.
template <class Visitor>
void visitFields(DetectorConfig& c, Visitor&& v) {
  v("sparse_voxel_size", c.sparse_voxel_size);
  v("dense_voxel_size", c.dense_voxel_size);
  v("max_range", c.max_range);
  v("min_points_per_sparse_voxel", c.min_points_per_sparse_voxel);
  v("min_points_per_dense_voxel", c.min_points_per_dense_voxel);
  v("svm_file", c.svm_file);
  v("colour_lut_bits", c.color_lut_bits);
  v("min_cluster_voxels", c.min_cluster_voxels);
  v("up", c.up);
  v("max_growth_height", c.max_growth_height);
  v("max_growth_radius", c.max_growth_radius);
  v("growth_floor_below_top", c.growth_floor_below_top);
  v("occlusion_bridge_depth", c.occlusion_bridge_depth);
  v("growth_steps_never_down", c.growth_steps_never_down);
  v("slice_thickness", c.slice_thickness);
  v("end_effector_angle_deg", c.end_effector_angle_deg);
  v("search_vertical", c.search_vertical);
  v("search_horizontal", c.search_horizontal);
  v("stats_file", c.stats_file);
  v("max_paths", c.max_paths);
  v("hill_climb_window", c.hill_climb_window);
  v("hill_climb_restarts", c.hill_climb_restarts);
  v("seed", c.seed);
  v("peduncle_max_mahalanobis", c.peduncle_max_mahalanobis);
  v("stem_min_width_sigmas", c.stem_min_width_sigmas);
  v("calyx_height", c.calyx_height);
  v("min_stem_clearance", c.min_stem_clearance);
  v("min_fruit_clearance", c.min_fruit_clearance);
  v("stem_clearance_full_range", c.stem_clearance_full_range);
  v("cut_search", c.cut_search);
  v("max_target_range", c.max_target_range);
  v("far_from", c.far_from);
  v("far_smoothing_tolerance", c.far_smoothing_tolerance);
  v("far_width_pixels", c.far_width_pixels);
  v("far_front_clearance", c.far_front_clearance);
  v("far_front_min_stem_length", c.far_front_min_stem_length);
  v("far_cut_depth_from_free_part", c.far_cut_depth_from_free_part);
  v("near_cut_axis_clearance", c.near_cut_axis_clearance);
  v("surface_test_band", c.surface_test_band);
  v("surface_depth_gap", c.surface_depth_gap);
  v("surface_open_share", c.surface_open_share);
  v("surface_stem_margin", c.surface_stem_margin);
  v("stem_max_tilt_deg", c.stem_max_tilt_deg);
  v("stem_preferred_tilt_deg", c.stem_preferred_tilt_deg);
  v("stem_band_half_width", c.stem_band_half_width);
  v("stem_band_depth", c.stem_band_depth);
  v("stem_refit_band_depth", c.stem_refit_band_depth);
  v("stem_min_length", c.stem_min_length);
  v("stem_min_inliers_per_voxel", c.stem_min_inliers_per_voxel);
  v("stem_max_radius", c.stem_max_radius);
  v("stem_fit_iterations", c.stem_fit_iterations);
  v("trace_min_free_length", c.trace_min_free_length);
  v("trace_stem_contact", c.trace_stem_contact);
  v("trace_hidden_contact", c.trace_hidden_contact);
  v("trace_free_bridge_depth", c.trace_free_bridge_depth);
  v("trace_max_paths", c.trace_max_paths);
  v("trace_contact_passes", c.trace_contact_passes);
  v("trace_gap_voxels", c.trace_gap_voxels);
  v("trace_max_stem_chroma_gap", c.trace_max_stem_chroma_gap);
  v("trace_cut", c.trace_cut);
  v("second_top_min_distance", c.second_top_min_distance);
  v("second_top_max_drop", c.second_top_max_drop);
}

// Numbers must fit their field: a cast of 1e300 to float is undefined and
// one of 2^40 to int wraps silently.
template <class T>
void readValue(const json& j, T& out, const std::string& key, const std::string& origin) {
  const bool ok = std::is_same_v<T, bool>          ? j.is_boolean()
                  : std::is_same_v<T, std::string> ? j.is_string()
                  : std::is_floating_point_v<T>    ? j.is_number()
                                                   : j.is_number_integer();
  if (!ok) throw InputError(origin, "'" + key + "' has the wrong type");
  if constexpr (std::is_floating_point_v<T>) {
    const double v = j.get<double>();
    if (!std::isfinite(v) || std::abs(v) > std::numeric_limits<T>::max())
      throw InputError(origin, "'" + key + "' is out of range");
    out = static_cast<T>(v);
  } else if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
    using Limits = std::numeric_limits<T>;
    const bool fits = j.is_number_unsigned() ? j.get<std::uint64_t>() <= static_cast<std::uint64_t>(Limits::max())
                                             : j.get<std::int64_t>() >= static_cast<std::int64_t>(Limits::min()) &&
                                                   j.get<std::int64_t>() <= static_cast<std::int64_t>(Limits::max());
    if (!fits)
      throw InputError(origin, "'" + key + "' must be a whole number from " + std::to_string(Limits::min()) + " to " +
                                   std::to_string(Limits::max()));
    out = j.get<T>();
  } else {
    out = j.get<T>();
  }
}
void readValue(const json& j, Eigen::Vector3f& out, const std::string& key, const std::string& origin) {
  if (!j.is_array() || j.size() != 3) throw InputError(origin, "'" + key + "' must be an array of 3 numbers");
  for (int i = 0; i < 3; ++i) {
    if (!j[i].is_number()) throw InputError(origin, "'" + key + "' must be an array of 3 numbers");
    readValue(j[i], out[i], key, origin);
  }
}

json toJson(const Eigen::Vector3f& v) { return jsonArray(v); }
json toJson(float v) { return jsonNumber(v); }
template <class T>
json toJson(const T& v) {
  return v;
}

}  // namespace

void validateConfig(const DetectorConfig& c, const std::string& origin) {
  auto positive = [&](float v, const char* name) {
    if (!(std::isfinite(v) && v > 0.f))
      throw InputError(origin, std::string("'") + name + "' must be a positive number of metres");
  };
  // `note` follows the message as it is ("(0 = never)").
  auto nonNegative = [&](float v, const char* name, const char* note = "") {
    if (!(std::isfinite(v) && v >= 0.f)) throw InputError(origin, std::string("'") + name + "' must be >= 0" + note);
  };
  positive(c.sparse_voxel_size, "sparse_voxel_size");
  positive(c.dense_voxel_size, "dense_voxel_size");
  positive(c.max_growth_height, "max_growth_height");
  positive(c.max_range, "max_range");
  positive(c.max_growth_radius, "max_growth_radius");
  if (c.dense_voxel_size > c.sparse_voxel_size)
    throw InputError(origin, "'dense_voxel_size' must not exceed 'sparse_voxel_size'");
  if (c.sparse_voxel_size / c.dense_voxel_size > 64.f)
    throw InputError(origin, "'sparse_voxel_size' / 'dense_voxel_size' must be at most 64");
  nonNegative(c.slice_thickness, "slice_thickness", " (0 = dense voxel size)");
  if (!(std::isfinite(c.occlusion_bridge_depth) && c.occlusion_bridge_depth >= 0.f && c.occlusion_bridge_depth <= 0.1f))
    throw InputError(origin, "'occlusion_bridge_depth' must be from 0 to 0.1 m");
  nonNegative(c.growth_floor_below_top, "growth_floor_below_top");
  if (!std::isfinite(c.end_effector_angle_deg)) throw InputError(origin, "'end_effector_angle_deg' must be finite");
  if (!c.up.allFinite() || c.up.norm() < 1e-6f) throw InputError(origin, "'up' must be a non-zero finite vector");
  if (c.min_points_per_sparse_voxel < 1 || c.min_points_per_dense_voxel < 1)
    throw InputError(origin, "'min_points_per_*_voxel' must be at least 1");
  if (c.color_lut_bits < 0 || c.color_lut_bits > 7) throw InputError(origin, "'colour_lut_bits' must be 0..7");
  if (c.min_cluster_voxels < 1) throw InputError(origin, "'min_cluster_voxels' must be at least 1");
  if (c.max_paths < 1) throw InputError(origin, "'max_paths' must be at least 1");
  if (c.hill_climb_window < 1) throw InputError(origin, "'hill_climb_window' must be at least 1");
  if (c.hill_climb_restarts < 1) throw InputError(origin, "'hill_climb_restarts' must be at least 1");
  if (!(c.peduncle_max_mahalanobis > 0.f)) throw InputError(origin, "'peduncle_max_mahalanobis' must be positive");
  nonNegative(c.calyx_height, "calyx_height");
  nonNegative(c.min_stem_clearance, "min_stem_clearance");
  nonNegative(c.min_fruit_clearance, "min_fruit_clearance");
  nonNegative(c.stem_clearance_full_range, "stem_clearance_full_range", " (0 = never)");
  if (!(c.stem_min_width_sigmas > 0.f)) throw InputError(origin, "'stem_min_width_sigmas' must be positive");
  if (!c.search_vertical && !c.search_horizontal) throw InputError(origin, "at least one search direction must be on");
  nonNegative(c.far_from, "far_from", " (0 = never)");
  positive(c.far_smoothing_tolerance, "far_smoothing_tolerance");
  nonNegative(c.far_width_pixels, "far_width_pixels", " (0 = off)");
  nonNegative(c.far_front_clearance, "far_front_clearance", " (0 = off)");
  nonNegative(c.near_cut_axis_clearance, "near_cut_axis_clearance", " (0 = off)");
  nonNegative(c.far_front_min_stem_length, "far_front_min_stem_length");
  positive(c.surface_test_band, "surface_test_band");
  nonNegative(c.surface_depth_gap, "surface_depth_gap");
  if (!(std::isfinite(c.surface_open_share) && c.surface_open_share >= 0.f && c.surface_open_share <= 1.f))
    throw InputError(origin, "'surface_open_share' must be from 0 to 1");
  nonNegative(c.surface_stem_margin, "surface_stem_margin");
  nonNegative(c.max_target_range, "max_target_range", " (0 = no limit)");
  if (c.cut_search != "trace" && c.cut_search != "dag")
    throw InputError(origin, "'cut_search' must be \"trace\" or \"dag\"");
  if (!(std::isfinite(c.stem_max_tilt_deg) && c.stem_max_tilt_deg >= 0.f && c.stem_max_tilt_deg <= 90.f))
    throw InputError(origin, "'stem_max_tilt_deg' must be from 0 to 90");
  if (!(std::isfinite(c.stem_preferred_tilt_deg) && c.stem_preferred_tilt_deg >= 0.f &&
        c.stem_preferred_tilt_deg <= 90.f))
    throw InputError(origin, "'stem_preferred_tilt_deg' must be from 0 to 90");
  positive(c.stem_band_half_width, "stem_band_half_width");
  positive(c.stem_band_depth, "stem_band_depth");
  positive(c.stem_refit_band_depth, "stem_refit_band_depth");
  positive(c.stem_min_length, "stem_min_length");
  nonNegative(c.stem_min_inliers_per_voxel, "stem_min_inliers_per_voxel", " (0 = any)");
  positive(c.stem_max_radius, "stem_max_radius");
  if (c.stem_fit_iterations < 1 || c.stem_fit_iterations > 100000)
    throw InputError(origin, "'stem_fit_iterations' must be from 1 to 100000");
  if (c.trace_cut != "middle" && c.trace_cut != "first_minimum")
    throw InputError(origin, "'trace_cut' must be \"middle\" or \"first_minimum\"");
  if (c.trace_max_paths < 1 || c.trace_max_paths > 10000)
    throw InputError(origin, "'trace_max_paths' must be from 1 to 10000");
  if (c.trace_contact_passes < 0 || c.trace_contact_passes > 100)
    throw InputError(origin, "'trace_contact_passes' must be from 0 to 100");
  nonNegative(c.second_top_min_distance, "second_top_min_distance", " (0 = one target per cluster)");
  nonNegative(c.second_top_max_drop, "second_top_max_drop");
  if (c.trace_gap_voxels < 0 || c.trace_gap_voxels > 3)
    throw InputError(origin, "'trace_gap_voxels' must be from 0 to 3");
  nonNegative(c.trace_max_stem_chroma_gap, "trace_max_stem_chroma_gap");
  nonNegative(c.trace_min_free_length, "trace_min_free_length");
  nonNegative(c.trace_free_bridge_depth, "trace_free_bridge_depth");
  nonNegative(c.trace_stem_contact, "trace_stem_contact", " (0 = adjacent to a stem voxel)");
  nonNegative(c.trace_hidden_contact, "trace_hidden_contact", " (0 = never)");
  if (c.svm_file.empty() || c.stats_file.empty()) throw InputError(origin, "'svm_file' and 'stats_file' must be named");
}

DetectorConfig configFromJsonText(const std::string& text, const std::string& origin, const DetectorConfig& base) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw InputError(origin, std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object()) throw InputError(origin, "a config must be a JSON object");
  DetectorConfig c = base;
  std::set<std::string> known;
  visitFields(c, [&](const char* key, auto& field) {
    known.insert(key);
    if (auto it = j.find(key); it != j.end()) readValue(*it, field, key, origin);
  });
  for (auto it = j.begin(); it != j.end(); ++it)
    if (!known.count(it.key())) throw InputError(origin, "unknown config key '" + it.key() + "'");
  // A vector already unit to float precision is kept as written, so saving
  // and loading a config never drifts it (normalize() moves the last bit).
  if (std::abs(c.up.cast<double>().norm() - 1.0) > 4 * std::numeric_limits<float>::epsilon()) c.up.normalize();
  validateConfig(c, origin);
  return c;
}

DetectorConfig paperMethodConfig() {
  DetectorConfig c;
  c.cut_search = "dag";
  c.dense_voxel_size = 0.003f;
  c.max_target_range = 0.f;
  c.far_from = 0.f;
  c.growth_floor_below_top = 0.003f;
  c.occlusion_bridge_depth = 0.0f;
  return c;
}

DetectorConfig loadConfig(const std::string& file) { return configFromJsonText(readFileText(file), file); }

std::string configToJsonText(const DetectorConfig& config) {
  DetectorConfig c = config;
  json j = json::object();
  visitFields(c, [&](const char* key, auto& field) { j[key] = toJson(field); });
  return dumpJson(j, 2);
}

void saveConfig(const DetectorConfig& config, const std::string& file) {
  writeFileAtomic(file, configToJsonText(config));
}

}  // namespace cutpoint
