// Inputs built to break the detector: each must end, in bounded time and
// memory, with a result or a clear error. (Speed is not asserted; the
// bounds are structural: path caps, skipped points, validated configs.)
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "cutpoint/io/errors.h"
#include "cutpoint/pipeline/config.h"
#include "cutpoint/pipeline/detector.h"
#include "synthetic_shapes.h"

using namespace cutpoint;
using namespace cutpoint::testing;

namespace {

Trace detect(const Cloud& c, DetectorConfig config = {}) {
  const Detector d(config, shippedStats(), trainedRedModel());
  return d.run(std::make_shared<const Cloud>(c), {0, -1, 0});
}

}  // namespace

TEST(Adversarial, LatticeWithAstronomicallyManyPathsHitsTheCap) {
  // Above a fruit, 25 slices of 20 short rods each; rods of one slice sit
  // diagonally between those of the next, so every node touches two nodes
  // above: about 20 * 2^24 paths.
  Cloud c;
  const float s = 0.003f;
  addSphere(c, {0.f, 0.f, 0.5f}, 0.02f, kRed);
  for (int k = 0; k < 25; ++k)
    for (int i = -10; i < 10; ++i)
      for (int q = 0; q < 4; ++q) {
        const float x = (static_cast<float>(2 * i + (k % 2)) + 0.5f) * s,
                    y = -0.0205f - (static_cast<float>(k) + 0.5f) * s;
        c.points.emplace_back(x, y, 0.5f + 0.0005f * static_cast<float>(q));
        c.colors.push_back(kGreen);
      }
  finish(c);
  DetectorConfig config = paperMethodConfig();  // the paper's DAG and its path cap
  config.max_paths = 300;
  const Trace t = detect(c, config);
  ASSERT_EQ(t.targets.size(), 1u);
  const DirectionTrace& vertical = t.targets[0].directions[0];
  ASSERT_EQ(vertical.name, "vertical");
  EXPECT_GT(vertical.paths.longest_paths, 1e6);  // counted, not listed
  EXPECT_TRUE(vertical.paths.truncated);
  EXPECT_EQ(vertical.paths.paths.size(), 300u);
}

TEST(Adversarial, TenMillionPoints) {
  Cloud c;
  const std::size_t n = 10'000'000;
  c.points.reserve(n);
  c.colors.reserve(n);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-0.5f, 0.5f);
  for (std::size_t i = 0; i < n; ++i) {
    c.points.emplace_back(u(rng), u(rng), 1.0f + u(rng));
    c.colors.push_back(i % 7 == 0 ? kRed : kGreen);
  }
  finish(c);
  const Trace t = detect(c);
  EXPECT_GT(t.sparse.size(), 100000);
  for (const auto& target : t.targets) EXPECT_TRUE(target.accepted || !target.reason.empty());
}

TEST(Adversarial, EveryPointIdentical) {
  Cloud c;
  c.points.assign(1'000'000, Eigen::Vector3f(0.01f, -0.02f, 0.4f));
  c.colors.assign(c.points.size(), kRed);
  finish(c);
  const Trace t = detect(c);
  EXPECT_EQ(t.sparse.size(), 1);
  EXPECT_TRUE(t.clusters.empty());  // one voxel is below min_cluster_voxels
}

TEST(Adversarial, OnlyTomatoColoredPoints) {
  // A 640x480 red wall: one cluster the size of the frame.
  Cloud c;
  c.width = 640;
  c.height = 480;
  for (int v = 0; v < 480; ++v)
    for (int x = 0; x < 640; ++x) {
      c.points.emplace_back(static_cast<float>(x - 320) * 0.001f, static_cast<float>(v - 240) * 0.001f, 0.5f);
      c.colors.push_back(kRed);
    }
  const Trace t = detect(c);
  ASSERT_EQ(t.clusters.size(), 1u);
  ASSERT_EQ(t.targets.size(), 1u);
  EXPECT_FALSE(t.targets[0].accepted);  // no peduncle, no stem: rejected with a reason
  EXPECT_FALSE(t.targets[0].reason.empty());
}

TEST(Adversarial, CoordinatesOf1e30AreSkippedAndTheRestStillWorks) {
  Cloud c;
  addSphere(c, {0.f, 0.f, 0.45f}, 0.02f, kRed);
  addTube(c, {0.f, -0.02f, 0.45f}, {0.f, -0.045f, 0.45f}, 0.0022f, kGreen);
  addTube(c, {0.008f, -0.045f, 0.45f}, {0.008f, -0.12f, 0.45f}, 0.006f, kGreen);
  addTube(c, {0.f, -0.045f, 0.45f}, {0.004f, -0.045f, 0.45f}, 0.0022f, kGreen);
  for (int i = 0; i < 1000; ++i) {
    c.points.emplace_back(1e30f, -1e30f, 1e30f * (i % 2 ? 1 : -1));
    c.colors.push_back(kRed);
  }
  finish(c);
  DetectorConfig config = paperMethodConfig();
  config.max_range = std::numeric_limits<float>::infinity();  // let them reach the grid
  const Trace t = detect(c, config);
  EXPECT_EQ(t.sparse.skippedPoints(), 1000u);
  ASSERT_EQ(t.targets.size(), 1u);
  EXPECT_TRUE(t.targets[0].accepted) << t.targets[0].reason;
}

TEST(Adversarial, ZeroOrNegativeVoxelSizeIsAClearError) {
  for (const char* text : {R"({"dense_voxel_size": 0})", R"({"sparse_voxel_size": -0.01})",
                           R"({"slice_thickness": -1})", R"({"max_range": 0})"}) {
    EXPECT_THROW(configFromJsonText(text, "cfg.json"), InputError) << text;
  }
  DetectorConfig bad;
  bad.dense_voxel_size = 0.f;
  EXPECT_THROW(Detector::fromConfig(bad), InputError);
  // Through the command line: exit status 2 and one line naming the file.
  const auto dir = std::filesystem::temp_directory_path() / ("cutpoint_adv_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string cfg = (dir / "zero.json").string();
  std::ofstream(cfg) << R"({"dense_voxel_size": 0})";
  const std::string cmd = std::string(CUTPOINT_BIN_DIR) + "/cutpoint detect " + CUTPOINT_SOURCE_DIR +
                          "/data/scene_000.pcd --config " + cfg + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[512];
  for (std::size_t k; (k = std::fread(buf, 1, sizeof(buf), p)) > 0;) out.append(buf, k);
  const int status = ::pclose(p);
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_NE(out.find(cfg), std::string::npos) << out;
  EXPECT_NE(out.find("dense_voxel_size"), std::string::npos) << out;
  std::filesystem::remove_all(dir);
}
