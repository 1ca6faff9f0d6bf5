// End to end on the real greenhouse frames in ../shared/real (Azure Kinect,
// camera rolled ~90 degrees: up = -x). Skipped when the folder is absent.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cutpoint/io/assets.h"
#include "cutpoint/io/cloud_io.h"
#include "cutpoint/pipeline/detector.h"

using namespace cutpoint;
namespace fs = std::filesystem;

namespace {
const fs::path kReal = fs::path(CUTPOINT_SHARED_DIR) / "real";

std::string run(const std::string& command, int& status) {
  std::string out;
  FILE* p = ::popen(command.c_str(), "r");
  if (!p) return out;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof(buf), p)) > 0;) out.append(buf, n);
  status = ::pclose(p);
  return out;
}
}  // namespace

TEST(RealFrames, LoadsAsRgbdPairAndDetectRunsWithoutError) {
  const fs::path manifest = kReal / "20230628_p5" / "capture.rgbd.json";
  if (!fs::exists(manifest)) GTEST_SKIP() << manifest << " is absent: real-frame test skipped";
  const Capture cap = loadCapture(manifest.string());
  EXPECT_EQ(cap.cloud.width, 1280);
  EXPECT_EQ(cap.cloud.height, 720);
  const double valid = static_cast<double>(cap.cloud.countFinite()) / static_cast<double>(cap.cloud.size());
  EXPECT_GT(valid, 0.15);  // README: about 20-27 % of pixels have depth
  EXPECT_LT(valid, 0.35);

  int status = -1;
  const std::string out = run(
      std::string(CUTPOINT_BIN_DIR) + "/cutpoint detect '" + manifest.string() + "' --up -1,0,0 2>/dev/null", status);
  ASSERT_EQ(status, 0) << out;
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j["input"], manifest.string());  // the path as given
  EXPECT_FLOAT_EQ(j["up"][0].get<float>(), -1.f);
  EXPECT_TRUE(j["targets"].is_array());
  EXPECT_TRUE(j["rejected"].is_array());
  // This frame shows many ripe red trusses: the SVM must find fruit clusters.
  EXPECT_GT(j["targets"].size() + j["rejected"].size(), 0u);
  // Every fruit found, cut or rejected, is in front of the camera at plant depth.
  for (const char* list : {"targets", "rejected"})
    for (const auto& t : j[list]) {
      const auto& p = t["fruit_top"];
      EXPECT_GT(p[2].get<double>(), 0.3) << list;
      EXPECT_LT(p[2].get<double>(), 2.0) << list;
    }
}

TEST(RealFrames, EveryFrameLoadsAndRuns) {
  if (!fs::exists(kReal)) GTEST_SKIP() << kReal << " is absent: real-frame test skipped";
  const Detector detector = Detector::fromConfig(DetectorConfig{});
  int frames = 0;
  for (const auto& entry : fs::directory_iterator(kReal)) {
    const fs::path manifest = entry.path() / "capture.rgbd.json";
    if (!fs::exists(manifest)) continue;
    const Capture cap = loadCapture(manifest.string());
    ASSERT_TRUE(cap.up.has_value()) << manifest;
    const Trace t = detector.run(std::make_shared<const Cloud>(cap.cloud), *cap.up);
    // A target per cluster, in order, then one per further fruit top.
    std::size_t further = 0;
    for (const auto& c : t.clusters) further += c.other_top_points.size();
    ASSERT_EQ(t.targets.size(), t.clusters.size() + further);
    for (std::size_t k = 0; k < t.clusters.size(); ++k) EXPECT_EQ(t.targets[k].cluster, static_cast<int>(k));
    for (const auto& target : t.targets) EXPECT_TRUE(target.accepted || !target.reason.empty());
    ++frames;
  }
  EXPECT_EQ(frames, 5);
}

namespace {

struct CutsOnLabels {
  int frames = 0, fruit = 0, cuts = 0, on_leaf_or_fruit = 0, rejected_without_reason = 0;
};

// Runs `config` on every real frame and projects each accepted cutting point
// into the frame's organ labels. The labels have no peduncle class:
// peduncles are stem (1) or unlabelled (0); 2 is fruit, 3 leaf.
CutsOnLabels cutsOnLabels(const DetectorConfig& config) {
  const Detector detector = Detector::fromConfig(config);
  const Intrinsics k = loadIntrinsics((kReal / "intrinsics.json").string());
  CutsOnLabels r;
  for (const auto& entry : fs::directory_iterator(kReal)) {
    const fs::path manifest = entry.path() / "capture.rgbd.json";
    if (!fs::exists(manifest)) continue;
    const cv::Mat labels = cv::imread((entry.path() / "label.png").string(), cv::IMREAD_UNCHANGED);
    EXPECT_FALSE(labels.empty()) << entry.path() / "label.png";
    EXPECT_EQ(labels.type(), CV_8UC1);
    if (labels.empty() || labels.type() != CV_8UC1) continue;
    const Capture cap = loadCapture(manifest.string());
    const Trace t = detector.run(std::make_shared<const Cloud>(cap.cloud), *cap.up);
    for (const auto& target : t.targets) {
      ++r.fruit;
      if (!target.accepted) {
        r.rejected_without_reason += target.reason.empty() ? 1 : 0;
        continue;
      }
      const Eigen::Vector3f& p = target.cutting_point;
      const int u = static_cast<int>(std::lround(k.fx * p.x() / p.z() + k.cx));
      const int v = static_cast<int>(std::lround(k.fy * p.y() / p.z() + k.cy));
      EXPECT_TRUE(u >= 0 && v >= 0 && u < labels.cols && v < labels.rows) << manifest << " cut off the image";
      if (u < 0 || v < 0 || u >= labels.cols || v >= labels.rows) continue;
      const int label = labels.at<std::uint8_t>(v, u);
      if (label == 2 || label == 3) {
        ++r.on_leaf_or_fruit;
        std::printf("%s: cut at pixel (%d, %d) is on a %s\n", manifest.c_str(), u, v, label == 2 ? "fruit" : "leaf");
      }
      ++r.cuts;
    }
    ++r.frames;
  }
  return r;
}

}  // namespace

// A detector must say "not visible" rather than cut a leaf: no accepted
// cutting point may fall on a leaf or fruit pixel, and every fruit it does
// not cut is rejected with a reason.
TEST(RealFrames, NoCuttingPointFallsOnALeafOrAFruit) {
  if (!fs::exists(kReal)) GTEST_SKIP() << kReal << " is absent: real-frame test skipped";
  const CutsOnLabels r = cutsOnLabels(DetectorConfig{});
  EXPECT_EQ(r.frames, 5);
  EXPECT_GT(r.fruit, 0) << "the frames show ripe trusses: the detector must find fruit to judge";
  EXPECT_EQ(r.on_leaf_or_fruit, 0);
  EXPECT_EQ(r.rejected_without_reason, 0);
  std::printf("real frames: %d fruit, %d accepted cutting points checked against the organ labels\n", r.fruit, r.cuts);
}

// The check above is live: the paper's method, which cuts at every range,
// puts cuts on leaves and fruit of these frames, and the projection sees it.
TEST(RealFrames, TheLeafCheckCatchesThePaperMethodsCuts) {
  if (!fs::exists(kReal)) GTEST_SKIP() << kReal << " is absent: real-frame test skipped";
  const CutsOnLabels r = cutsOnLabels(paperMethodConfig());
  EXPECT_GT(r.cuts, 0);
  EXPECT_GT(r.on_leaf_or_fruit, 0);
}

// The far steps (assets/far_fruit.json) trace fruit up to 1 m, 22 more of
// these frames' fruit: still no cut on a leaf or a fruit. What keeps them
// off the leaves is the surface test: without it (no side ever "inside a
// surface") they cut leaves between 0.85 and 0.93 m here.
TEST(RealFrames, TheFarStepsCutNoLeafAndTheSurfaceTestIsWhy) {
  if (!fs::exists(kReal)) GTEST_SKIP() << kReal << " is absent: real-frame test skipped";
  DetectorConfig far = loadConfig(resolveAsset("far_fruit.json"));
  ASSERT_GT(far.far_from, 0.f);
  const CutsOnLabels r = cutsOnLabels(far);
  EXPECT_EQ(r.on_leaf_or_fruit, 0);
  EXPECT_EQ(r.rejected_without_reason, 0);
  far.surface_open_share = 0.f;
  EXPECT_GT(cutsOnLabels(far).on_leaf_or_fruit, 0);
}

// A far node in front of the stem counts as clear of it by depth
// (far_front_clearance) only where the fitted stem spans
// far_front_min_stem_length: on 20230525_p7 a stem fitted over 43 mm has a
// leaf's edge 6 to 14 mm in front of it, at 0.88 m, which the depth reading
// alone would cut.
TEST(RealFrames, AFarCutInFrontOfAShortStemFitIsNone) {
  if (!fs::exists(kReal)) GTEST_SKIP() << kReal << " is absent: real-frame test skipped";
  DetectorConfig far = loadConfig(resolveAsset("far_fruit.json"));
  ASSERT_GT(far.far_front_clearance, 0.f);
  EXPECT_EQ(cutsOnLabels(far).on_leaf_or_fruit, 0);
  far.far_front_min_stem_length = 0.f;
  EXPECT_GT(cutsOnLabels(far).on_leaf_or_fruit, 0);
}
