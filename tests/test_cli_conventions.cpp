// The one command-line convention of every subcommand: `error: ...` naming
// the file or flag, exit 2 for bad usage or input, --version, placeholders
// that say what goes there, strict vectors, no foreign library noise; and
// JSON numbers in their shortest form.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "cli_run.h"
#include "cutpoint/io/cloud_io.h"
#include "cutpoint/io/json_file.h"
#include "cutpoint/pipeline/config.h"
#include "cutpoint/pipeline/detector.h"
#include "scratch_dir.h"

namespace cutpoint {
namespace {
namespace fs = std::filesystem;
using testing::freshDir;
using testing::quoted;
using testing::runCli;

const fs::path kData = fs::path(CUTPOINT_SOURCE_DIR) / "data";
const std::string kScene = quoted((kData / "scene_000.pcd").string());

TEST(CliConventions, Version) {
  const auto r = runCli("--version", freshDir("version"));
  EXPECT_EQ(r.status, 0);
  EXPECT_EQ(r.out.rfind("cutpoint ", 0), 0u) << r.out;
}

TEST(CliConventions, StrictUpVector) {
  const fs::path root = freshDir("up");
  for (const char* up :
       {"0,-1,0,5", "0,-1,0,abc", "0,-1", "abc", "0,-1,0x", "0,,0", "1e30,0,0", "0,0,0", "nan,0,0", "1e39,0,0"}) {
    const auto r = runCli("detect " + kScene + " --up=" + quoted(up), root);
    EXPECT_EQ(r.status, 2) << up << ": " << r.err;
    EXPECT_EQ(r.err.rfind("error: --up: ", 0), 0u) << up << ": " << r.err;
    EXPECT_EQ(r.err.find("config"), std::string::npos) << up << ": " << r.err;
    EXPECT_EQ(r.out, "") << up;
  }
  const auto ok = runCli("detect " + kScene + " --up=' 0, -1 ,0'", root);
  EXPECT_EQ(ok.status, 0) << ok.err;
}

TEST(CliConventions, UsageErrorsExitTwoWithErrorPrefix) {
  const fs::path root = freshDir("usage");
  for (const std::string& args :
       std::vector<std::string>{"", "detect " + kScene + " --no-such-flag", "detect " + kScene + " --jobs abc",
                                "detect " + kScene + " --jobs 0", "eval", "frobnicate", "fit-stats"}) {
    const auto r = runCli(args, root);
    EXPECT_EQ(r.status, 2) << args << ": " << r.err;
    EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << args << ": " << r.err;
  }
  // A missing input names the file.
  const auto missing = runCli("detect " + quoted((root / "nope.pcd").string()), root);
  EXPECT_EQ(missing.status, 2);
  EXPECT_EQ(missing.err.rfind("error: " + (root / "nope.pcd").string() + ": ", 0), 0u) << missing.err;
}

TEST(CliConventions, HelpSaysWhatGoesWhere) {
  const fs::path root = freshDir("help");
  for (const char* cmd : {"detect", "eval", "fit-stats", "train-svm", "generate"}) {
    const auto r = runCli(std::string(cmd) + " --help", root);
    EXPECT_EQ(r.status, 0) << cmd;
    EXPECT_EQ(r.out.find("TEXT"), std::string::npos) << cmd << ":\n" << r.out;
  }
  const auto detect = runCli("detect --help", root);
  for (const char* placeholder : {"X,Y,Z", "FILE", "PATH", "--jobs N"})
    EXPECT_NE(detect.out.find(placeholder), std::string::npos) << placeholder << "\n" << detect.out;
}

TEST(CliConventions, NoLibraryNoiseOnABrokenPng) {
  const fs::path root = freshDir("png"), dir = root / "cap";
  fs::create_directories(dir);
  for (const char* part : {".rgbd.json", ".depth.png", ".intrinsics.json"})
    fs::copy_file(kData / (std::string("scene_001") + part), dir / (std::string("scene_001") + part));
  const std::string png = testing::slurp(kData / "scene_001.color.png");
  std::ofstream(dir / "scene_001.color.png", std::ios::binary) << png.substr(0, png.size() / 2);
  const auto r = runCli("detect " + quoted((dir / "scene_001.rgbd.json").string()), root);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(r.err.rfind("error: " + (dir / "scene_001.rgbd.json").string(), 0), 0u) << r.err;
  EXPECT_EQ(r.err.find("libpng"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

// --- JSON numbers -----------------------------------------------------------

// Significant digits of a number as written: a float needs at most 9.
int significantDigits(const std::string& text) {
  int digits = 0, trailing_zeros = 0;
  bool leading = true;
  for (char c : text) {
    if (c == 'e' || c == 'E') break;
    if (c < '0' || c > '9') continue;
    if (leading && c == '0') continue;
    leading = false;
    ++digits;
    trailing_zeros = c == '0' ? trailing_zeros + 1 : 0;
  }
  return digits - trailing_zeros;
}

TEST(JsonNumbers, FloatsAreWrittenShortestAndReadBackTheSame) {
  auto text = [](const nlohmann::json& j) { return dumpJson(j, -1); };
  EXPECT_EQ(text(jsonNumber(0.829f)), "0.829\n");
  EXPECT_EQ(text(jsonNumber(0.012f)), "0.012\n");
  EXPECT_EQ(text(jsonNumber(0.02010026f)), "0.02010026\n");  // nlohmann's own dump gives 17 digits
  EXPECT_EQ(text(jsonNumber(2.0f)), "2.0\n");
  EXPECT_EQ(text(jsonNumber(std::numeric_limits<float>::infinity())), "null\n");
  EXPECT_EQ(text(jsonNumber(0.1)), "0.1\n");
  // The layout is nlohmann's: the same text for a document without floats.
  const nlohmann::json doc = {
      {"a", {1, 2, nlohmann::json::array()}}, {"b", {{"c", "x\"y"}}}, {"e", nlohmann::json::object()}};
  EXPECT_EQ(dumpJson(doc, 2), doc.dump(2) + "\n");
  EXPECT_EQ(dumpJson(doc, -1), doc.dump() + "\n");
  std::mt19937 rng(7);
  for (int i = 0; i < 200000; ++i) {
    const std::uint32_t bits = static_cast<std::uint32_t>(rng());  // mt19937: 32-bit values
    float f;
    std::memcpy(&f, &bits, sizeof f);
    if (!std::isfinite(f)) continue;
    const std::string written = dumpJson(jsonNumber(f), -1);
    ASSERT_EQ(nlohmann::json::parse(written).get<float>(), f) << written;
    // Never the 17 digits of the widened double: at most sign, 9 digits,
    // point and exponent ("-1.17549435e-38"), or an integer's digits and ".0".
    ASSERT_LE(written.size(), 17u) << written;
  }
}

// Every number in `j` (but the double-valued keys) is written as a float's shortest form.
void expectFloatShortest(const nlohmann::json& j, const std::string& where) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it)
      if (it.key() != "mahalanobis" && it.key() != "D" && it.key() != "timings_ms")
        expectFloatShortest(it.value(), where + "." + it.key());
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) expectFloatShortest(j[i], where + "[" + std::to_string(i) + "]");
  } else if (j.is_number_float()) {
    EXPECT_LE(significantDigits(dumpJson(j, -1)), 9) << where << " = " << dumpJson(j, -1);
  }
}

TEST(JsonNumbers, DetectionConfigAndTraceUseThem) {
  DetectorConfig config;
  const std::string config_text = configToJsonText(config);
  EXPECT_NE(config_text.find("\"sparse_voxel_size\": 0.012"), std::string::npos) << config_text;
  expectFloatShortest(nlohmann::json::parse(config_text), "config");
  EXPECT_EQ(configToJsonText(configFromJsonText(config_text, "round trip")), config_text);

  const Detector detector = Detector::fromConfig(config);
  Capture capture = loadCapture((kData / "scene_001.rgbd.json").string());  // has a cut
  const Eigen::Vector3f up = capture.up.value_or(Eigen::Vector3f(0, -1, 0));
  auto cloud = std::make_shared<const Cloud>(std::move(capture.cloud));
  const Trace trace = detector.run(cloud, up);
  ASSERT_FALSE(trace.targets.empty());
  nlohmann::json j = nlohmann::json::parse(detectionJson(trace, "scene_001.rgbd.json"));
  expectFloatShortest(j, "detection");
  expectFloatShortest(nlohmann::json::parse(traceJson(trace, "scene_001.rgbd.json")), "trace");
  // The values are the detector's floats exactly.
  int checked = 0;
  for (const TargetTrace& t : trace.targets) {
    if (!t.accepted) continue;
    const auto& out = j["targets"][checked++];
    for (int k = 0; k < 3; ++k) EXPECT_EQ(out["cutting_point"][k].get<float>(), t.cutting_point[k]);
    EXPECT_EQ(out["width_m"].get<float>(), t.width);
    EXPECT_EQ(out["mahalanobis"].get<double>(), t.mahalanobis);
  }
  EXPECT_GT(checked, 0);
}

}  // namespace
}  // namespace cutpoint
