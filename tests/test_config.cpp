// Config and statistics files: round trip, defaults, and clear errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "cutpoint/io/errors.h"
#include "cutpoint/pipeline/config.h"
#include "cutpoint/pipeline/peduncle_stats.h"

using namespace cutpoint;
namespace fs = std::filesystem;

namespace {
std::string tempFile(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("cutpoint_cfg_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(p) << text;
  return p.string();
}
void expectError(const std::string& text, const std::string& fragment) {
  try {
    configFromJsonText(text, "cfg.json");
    ADD_FAILURE() << "accepted: " << text;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "cfg.json");
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}
}  // namespace

TEST(Config, RoundTripsEveryKnob) {
  DetectorConfig c;
  c.sparse_voxel_size = 0.02f;
  c.dense_voxel_size = 0.004f;
  c.up = Eigen::Vector3f(-1, 0, 0);
  c.slice_thickness = 0.005f;
  c.end_effector_angle_deg = 15.f;
  c.search_horizontal = false;
  c.seed = 99;
  c.svm_file = "other.yml";
  c.max_paths = 17;
  c.trace_contact_passes = 5;
  c.trace_gap_voxels = 2;
  c.trace_hidden_contact = 0.01f;
  c.second_top_min_distance = 0.04f;
  c.second_top_max_drop = 0.01f;
  c.trace_max_stem_chroma_gap = 0.05f;
  c.stem_clearance_full_range = 0.6f;
  c.far_from = 0.8f;
  c.far_smoothing_tolerance = 0.02f;
  c.far_width_pixels = 0.5f;
  c.far_front_clearance = 0.004f;
  c.far_front_min_stem_length = 0.05f;
  c.far_cut_depth_from_free_part = false;
  c.near_cut_axis_clearance = 0.007f;
  c.surface_test_band = 0.005f;
  c.surface_depth_gap = 0.012f;
  c.surface_open_share = 0.4f;
  c.surface_stem_margin = 0.002f;
  const std::string f = tempFile("rt.json", "");
  saveConfig(c, f);
  const DetectorConfig back = loadConfig(f);
  EXPECT_EQ(configToJsonText(back), configToJsonText(c));
  EXPECT_FLOAT_EQ(back.effectiveSliceThickness(), 0.005f);
  EXPECT_FLOAT_EQ(DetectorConfig{}.effectiveSliceThickness(), DetectorConfig{}.dense_voxel_size);
  fs::remove(f);
}

TEST(Config, AbsentKeysKeepDefaultsAndUpIsNormalized) {
  const DetectorConfig c = configFromJsonText(R"({"up": [0, -2, 0], "seed": 5})", "cfg.json");
  EXPECT_FLOAT_EQ(c.up.y(), -1.f);
  EXPECT_EQ(c.seed, 5u);
  EXPECT_FLOAT_EQ(c.sparse_voxel_size, DetectorConfig{}.sparse_voxel_size);
}

TEST(Config, RejectsBadFiles) {
  expectError("{nope", "not valid JSON");
  expectError("[1, 2]", "JSON object");
  expectError(R"({"sparse_voxel_siz": 0.01})", "unknown config key 'sparse_voxel_siz'");
  expectError(R"({"dense_voxel_size": 0})", "positive");
  expectError(R"({"dense_voxel_size": -0.003})", "positive");
  expectError(R"({"sparse_voxel_size": "big"})", "wrong type");
  expectError(R"({"dense_voxel_size": 0.05})", "must not exceed");
  expectError(R"({"up": [0, 0]})", "3 numbers");
  expectError(R"({"up": [0, 0, 0]})", "non-zero");
  expectError(R"({"max_paths": 0})", "at least 1");
  expectError(R"({"trace_contact_passes": -1})", "'trace_contact_passes' must be from 0 to 100");
  expectError(R"({"trace_gap_voxels": 4})", "'trace_gap_voxels' must be from 0 to 3");
  expectError(R"({"second_top_min_distance": -0.01})", "'second_top_min_distance' must be >= 0");
  expectError(R"({"second_top_max_drop": -0.01})", "'second_top_max_drop' must be >= 0");
  expectError(R"({"trace_max_stem_chroma_gap": -0.1})", "'trace_max_stem_chroma_gap' must be >= 0");
  expectError(R"({"trace_hidden_contact": -0.001})", "'trace_hidden_contact' must be >= 0");
  expectError(R"({"stem_clearance_full_range": -0.5})", "'stem_clearance_full_range' must be >= 0");
  expectError(R"({"far_from": -1})", "'far_from' must be >= 0");
  expectError(R"({"far_smoothing_tolerance": 0})", "positive");
  expectError(R"({"far_width_pixels": -1})", "'far_width_pixels' must be >= 0");
  expectError(R"({"far_front_clearance": -0.001})", "'far_front_clearance' must be >= 0");
  expectError(R"({"far_front_min_stem_length": -0.01})", "'far_front_min_stem_length' must be >= 0");
  expectError(R"({"near_cut_axis_clearance": -0.001})", "'near_cut_axis_clearance' must be >= 0");
  expectError(R"({"surface_open_share": 1.5})", "'surface_open_share' must be from 0 to 1");
  expectError(R"({"surface_depth_gap": -0.01})", "'surface_depth_gap' must be >= 0");
  expectError(R"({"seed": -3})", "whole number from 0 to 4294967295");
  expectError(R"({"search_vertical": false, "search_horizontal": false})", "direction");
  EXPECT_THROW(loadConfig("/nonexistent/cfg.json"), InputError);
}

TEST(Stats, LoadsSpecFileAndRejectsNonsense) {
  const std::string ok =
      tempFile("s.json", R"({"mu_w": 0.0045, "sigma_w": 0.001, "mu_d": 0.012, "sigma_d": 0.005, "samples": 3})");
  const PeduncleStats s = loadStats(ok);
  EXPECT_DOUBLE_EQ(s.mu_d, 0.012);
  EXPECT_EQ(s.samples, 3);
  for (const char* bad : {R"({"mu_w": 0.0045, "sigma_w": 0, "mu_d": 0.012, "sigma_d": 0.005})",
                          R"({"mu_w": 4.5, "sigma_w": 1, "mu_d": 12, "sigma_d": 5})",
                          R"({"mu_w": 0.0045, "sigma_w": 0.001, "mu_d": 0.012})", "[]"}) {
    const std::string f = tempFile("bad.json", bad);
    EXPECT_THROW(loadStats(f), InputError) << bad;
    fs::remove(f);
  }
  // The shipped defaults load.
  EXPECT_NO_THROW(loadStats(std::string(CUTPOINT_SOURCE_DIR) + "/assets/stats.json"));
  fs::remove(ok);
}

// Numbers that do not fit their field are errors, not undefined casts or
// silent wrap-arounds (a float field of 1e300, an int of 2^40).
TEST(Config, NumbersOutsideTheirFieldsRangeAreClearErrors) {
  for (const char* text :
       {R"({"sparse_voxel_size": 1e300})", R"({"up": [0, -1e300, 0]})", R"({"max_paths": 1099511627776})",
        R"({"seed": -1})", R"({"seed": 18446744073709551615})", R"({"hill_climb_window": -9223372036854775808})"}) {
    try {
      configFromJsonText(text, "cfg.json");
      ADD_FAILURE() << text << " was accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "cfg.json");
      EXPECT_TRUE(e.problem().find("out of range") != std::string::npos ||
                  e.problem().find("whole number from") != std::string::npos)
          << text << ": " << e.problem();
    }
  }
  EXPECT_EQ(configFromJsonText(R"({"seed": 4294967295})", "cfg.json").seed, 4294967295u);
}
