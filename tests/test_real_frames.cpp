// End to end on the real greenhouse frames in ../shared/real (Azure Kinect,
// camera rolled ~90 degrees: up = -x). Skipped when the folder is absent.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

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
  const double valid = static_cast<double>(cap.cloud.countFinite()) / cap.cloud.size();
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
  for (const auto& t : j["targets"]) {
    const auto& p = t["cutting_point"];
    EXPECT_GT(p[2].get<double>(), 0.3);  // in front of the camera, at plant depth
    EXPECT_LT(p[2].get<double>(), 2.0);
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
    EXPECT_EQ(t.targets.size(), t.clusters.size());
    for (const auto& target : t.targets) EXPECT_TRUE(target.accepted || !target.reason.empty());
    ++frames;
  }
  EXPECT_EQ(frames, 5);
}

// A detector must say "not visible" rather than cut a leaf: every accepted
// cutting point, projected into the frame's organ labels, must not fall on
// a leaf (3) or fruit (2) pixel. The labels have no peduncle class:
// peduncles are stem (1) or unlabelled (0).
TEST(RealFrames, NoCuttingPointFallsOnALeafOrAFruit) {
  if (!fs::exists(kReal)) GTEST_SKIP() << kReal << " is absent: real-frame test skipped";
  const Detector detector = Detector::fromConfig(DetectorConfig{});
  const Intrinsics k = loadIntrinsics((kReal / "intrinsics.json").string());
  int frames = 0, cuts = 0;
  for (const auto& entry : fs::directory_iterator(kReal)) {
    const fs::path manifest = entry.path() / "capture.rgbd.json";
    if (!fs::exists(manifest)) continue;
    const cv::Mat labels = cv::imread((entry.path() / "label.png").string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(labels.empty()) << entry.path() / "label.png";
    ASSERT_EQ(labels.type(), CV_8UC1);
    const Capture cap = loadCapture(manifest.string());
    const Trace t = detector.run(std::make_shared<const Cloud>(cap.cloud), *cap.up);
    for (const auto& target : t.targets) {
      if (!target.accepted) continue;
      const Eigen::Vector3f& p = target.cutting_point;
      const int u = static_cast<int>(std::lround(k.fx * p.x() / p.z() + k.cx));
      const int v = static_cast<int>(std::lround(k.fy * p.y() / p.z() + k.cy));
      ASSERT_TRUE(u >= 0 && v >= 0 && u < labels.cols && v < labels.rows) << manifest << " cut off the image";
      const int label = labels.at<std::uint8_t>(v, u);
      EXPECT_NE(label, 2) << manifest << ": cut at pixel (" << u << ", " << v << ") is on a fruit";
      EXPECT_NE(label, 3) << manifest << ": cut at pixel (" << u << ", " << v << ") is on a leaf";
      ++cuts;
    }
    ++frames;
  }
  EXPECT_EQ(frames, 5);
  std::printf("real frames: %d accepted cutting points checked against the organ labels\n", cuts);
}
