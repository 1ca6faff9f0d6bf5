// The whole pipeline on small built scenes: fruit, peduncle, stem. The
// paper's method (slices and the DAG along each search direction) here; the
// default traced peduncle in test_stem_trace.cpp.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cutpoint/pipeline/detector.h"
#include "synthetic_shapes.h"

using namespace cutpoint;
using namespace cutpoint::testing;

namespace {

// Distance from p to the polyline through `pts`.
float distanceToPolyline(const Eigen::Vector3f& p, const std::vector<Eigen::Vector3f>& pts) {
  float best = std::numeric_limits<float>::infinity();
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const Eigen::Vector3f ab = pts[i + 1] - pts[i];
    const float t = std::clamp((p - pts[i]).dot(ab) / ab.squaredNorm(), 0.f, 1.f);
    best = std::min(best, (pts[i] + t * ab - p).norm());
  }
  return best;
}

struct Scene {
  Cloud cloud;
  std::vector<Eigen::Vector3f> peduncle;  // fruit-top end first
  Eigen::Vector3f stem_x;                 // a point on the stem axis
};

// Fruit of radius 20 mm at z = 0.45 m, up = -y. The peduncle leaves the fruit
// top; the vertical stem stands to the right (+x).
Scene scene(bool horizontal) {
  Scene s;
  const Eigen::Vector3f top(0.f, -0.02f, 0.45f);
  addSphere(s.cloud, {0.f, 0.f, 0.45f}, 0.02f, kRed);
  if (horizontal) {
    // Up 4 mm, then 30 mm sideways to the stem at x = 0.036.
    const Eigen::Vector3f bend = top + Eigen::Vector3f(0.f, -0.004f, 0.f);
    const Eigen::Vector3f end(0.030f, -0.024f, 0.45f);
    s.peduncle = {top, bend, end};
    s.stem_x = {0.036f, 0.f, 0.45f};
  } else {
    const Eigen::Vector3f end(0.004f, -0.046f, 0.45f);
    s.peduncle = {top, end, Eigen::Vector3f(0.020f, -0.05f, 0.45f)};
    s.stem_x = {0.026f, 0.f, 0.45f};
  }
  for (std::size_t i = 0; i + 1 < s.peduncle.size(); ++i)
    addTube(s.cloud, s.peduncle[i], s.peduncle[i + 1], 0.0022f, kGreen);
  addTube(s.cloud, s.stem_x + Eigen::Vector3f(0, 0.03f, 0), s.stem_x + Eigen::Vector3f(0, -0.12f, 0), 0.006f, kGreen);
  finish(s.cloud);
  return s;
}

}  // namespace

class DetectorScenes : public ::testing::TestWithParam<bool> {};

TEST_P(DetectorScenes, FindsTheCutOnThePeduncleThroughTheRightDirection) {
  const bool horizontal = GetParam();
  Scene s = scene(horizontal);
  const Detector detector(paperMethodConfig(), shippedStats(), trainedRedModel());
  const Trace t = detector.run(std::make_shared<const Cloud>(s.cloud), {0, -1, 0});
  ASSERT_EQ(t.clusters.size(), 1u);
  ASSERT_EQ(t.targets.size(), 1u);
  const TargetTrace& target = t.targets[0];
  ASSERT_TRUE(target.accepted) << target.reason;
  const std::string direction = target.directions[target.chosen_direction].name;
  if (horizontal) {
    EXPECT_EQ(direction.rfind("horizontal", 0), 0u) << direction;
  } else {
    EXPECT_EQ(direction, "vertical");
  }
  // On the peduncle (within radius + 4 mm, docs/format.md "Scoring"), not on the stem.
  EXPECT_LT(distanceToPolyline(target.cutting_point, s.peduncle), 0.0022f + 0.004f);
  const Eigen::Vector3f off_axis = target.cutting_point - s.stem_x;
  EXPECT_GT(std::hypot(off_axis.x(), off_axis.z()), 0.006f + 0.003f) << "cut on the stem";
  // The trace explains the choice: the node is a peduncle node on a kept path.
  const DirectionTrace& d = target.directions[target.chosen_direction];
  EXPECT_EQ(d.node_roles[d.choice.node], NodeRole::Peduncle);
  EXPECT_LE(d.choice.mahalanobis, DetectorConfig{}.peduncle_max_mahalanobis);
  EXPECT_EQ(d.paths.paths[d.choice.path][d.choice.position], d.choice.node);
}

INSTANTIATE_TEST_SUITE_P(Peduncles, DetectorScenes, ::testing::Values(false, true),
                         [](const auto& test_info) { return test_info.param ? "Horizontal" : "Vertical"; });

TEST(Detector, RejectsAFruitWhosePeduncleReachesNoStem) {
  Cloud c;
  addSphere(c, {0.f, 0.f, 0.45f}, 0.02f, kRed);
  addTube(c, {0.f, -0.02f, 0.45f}, {0.f, -0.045f, 0.45f}, 0.0022f, kGreen);  // ends in the air
  finish(c);
  const Detector detector(DetectorConfig{}, shippedStats(), trainedRedModel());
  const Trace t = detector.run(std::make_shared<const Cloud>(c), {0, -1, 0});
  ASSERT_EQ(t.targets.size(), 1u);
  EXPECT_FALSE(t.targets[0].accepted);
  EXPECT_NE(t.targets[0].reason.find("stem"), std::string::npos) << t.targets[0].reason;
  const auto j = nlohmann::json::parse(detectionJson(t, "x.pcd"));
  EXPECT_TRUE(j["targets"].empty());
  ASSERT_EQ(j["rejected"].size(), 1u);
  EXPECT_EQ(j["rejected"][0]["reason"], t.targets[0].reason);
}

TEST(Detector, DeterministicAndSpecJson) {
  Scene s = scene(false);
  const Detector detector(paperMethodConfig(), shippedStats(), trainedRedModel());
  auto cloud = std::make_shared<const Cloud>(s.cloud);
  const Trace a = detector.run(cloud, {0, -1, 0});
  const Trace b = detector.run(cloud, {0, -1, 0});
  auto strip = [](const std::string& text) {
    auto j = nlohmann::json::parse(text);
    j.erase("timings_ms");
    return j;
  };
  EXPECT_EQ(strip(traceJson(a, "x")), strip(traceJson(b, "x")));
  const auto j = nlohmann::json::parse(detectionJson(a, "scene.pcd"));
  EXPECT_EQ(j["input"], "scene.pcd");
  ASSERT_EQ(j["targets"].size(), 1u);
  for (const char* key : {"cutting_point", "direction", "search_axis", "mahalanobis", "width_m", "distance_m",
                          "fruit_top", "cluster_voxels"})
    EXPECT_TRUE(j["targets"][0].contains(key)) << key;
  for (const char* key : {"voxelize", "classify", "cluster", "expand", "graph", "paths", "select", "total"})
    EXPECT_TRUE(j["timings_ms"].contains(key)) << key;
}

TEST(Detector, StageTimingsAddUpToNoMoreThanTheTotal) {
  // Each stage's time is counted once: the stages are disjoint laps inside
  // the total, for the paper's method and the default trace.
  Scene s = scene(false);
  auto cloud = std::make_shared<const Cloud>(s.cloud);
  for (const DetectorConfig& config : {paperMethodConfig(), DetectorConfig{}}) {
    const Trace t = Detector(config, shippedStats(), trainedRedModel()).run(cloud, {0, -1, 0});
    ASSERT_FALSE(t.targets.empty()) << config.cut_search;
    const StageTimings& m = t.timings;
    const double stages = m.voxelize + m.classify + m.cluster + m.expand + m.graph + m.paths + m.select;
    EXPECT_GT(m.expand + m.graph + m.paths, 0.0) << config.cut_search;
    EXPECT_LE(stages, m.total * (1 + 1e-9)) << config.cut_search;
  }
}

TEST(Detector, HorizontalSearchAlsoRunsOnRolledCamera) {
  // The same vertical scene seen by a camera rolled 90 degrees: up = -x.
  Scene s = scene(false);
  for (auto& p : s.cloud.points) p = Eigen::Vector3f(p.y(), -p.x(), p.z());
  for (auto& p : s.peduncle) p = Eigen::Vector3f(p.y(), -p.x(), p.z());
  const Detector detector(paperMethodConfig(), shippedStats(), trainedRedModel());
  const Trace t = detector.run(std::make_shared<const Cloud>(s.cloud), {-1, 0, 0});
  ASSERT_EQ(t.targets.size(), 1u);
  ASSERT_TRUE(t.targets[0].accepted) << t.targets[0].reason;
  EXPECT_EQ(t.targets[0].directions[t.targets[0].chosen_direction].name, "vertical");
  EXPECT_LT(distanceToPolyline(t.targets[0].cutting_point, s.peduncle), 0.0062f);
}
