// `cutpoint eval` prints Table 1 as the paper does: one table, a row per
// method, then the misses grouped by reason with a few example scenes; the
// per-scene list goes to --csv; an empty or missing prediction folder is an
// error.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "cli_run.h"
#include "cutpoint/eval/evaluation.h"
#include "scratch_dir.h"

namespace cutpoint {
namespace {
namespace fs = std::filesystem;
using Eigen::Vector3d;
using testing::freshDir;
using testing::quoted;
using testing::runCli;
using testing::slurp;

const fs::path kData = fs::path(CUTPOINT_SOURCE_DIR) / "data";

GroundTruth straightTarget(const std::string& bin) {
  GroundTruth gt;
  GroundTruthTarget t;
  t.bin = bin;
  t.peduncle_length_m = 0.02;
  t.peduncle_radius_m = 0.002;
  for (int k = 0; k <= 20; ++k) t.peduncle_centerline.push_back(Vector3d(0, -0.001 * k, 0.4));
  t.cutting_point = Vector3d(0, -0.01, 0.4);
  t.fruit_top = Vector3d(0, 0, 0.4);
  t.fruit_center = Vector3d(0, 0.02, 0.4);
  t.stem_axis = {Vector3d(0.05, -0.2, 0.4), Vector3d(0.05, 0.2, 0.4)};
  t.stem_radius_m = 0.005;
  gt.targets.push_back(t);
  return gt;
}

TEST(EvalTable, MissesAreGroupedByReasonWithAFewExamples) {
  std::vector<SceneScore> scenes;
  for (int i = 0; i < 5; ++i) {
    SceneScore s = scoreScene(straightTarget("short"), {});
    s.name = "scene_" + std::to_string(i);
    // Four rejections whose D differs: one reason once the number is dropped.
    if (i < 4)
      s.rejections.push_back(
          {Vector3d(0, -0.002, 0.4), "no node matches (lowest D = " + std::to_string(i + 10) + ".5)"});
    scenes.push_back(s);
  }
  SceneScore hit = scoreScene(straightTarget("short"), {Vector3d(0, -0.01, 0.4)});
  hit.name = "scene_hit";
  scenes.push_back(hit);
  // The same failure in every search direction is one reason, said once.
  SceneScore directions = scoreScene(straightTarget("medium"), {});
  directions.name = "scene_directions";
  directions.rejections.push_back({Vector3d(0, 0, 0.4),
                                   "vertical: no node matches (lowest D = 3.1); horizontal+: no "
                                   "node matches (lowest D = 4.2); horizontal-: no node matches"});
  scenes.push_back(directions);
  SceneScore stray = scoreScene(straightTarget("long"), {Vector3d(0.02, -0.03, 0.4)});
  stray.name = "scene_stray";
  scenes.push_back(stray);
  const EvalReport report = tallyScenes(scenes, MatchRules{}, "proposed");
  const auto groups = missSummary(report, 3);
  ASSERT_EQ(groups.size(), 3u);
  EXPECT_EQ(groups[0].reason, "rejected: no node matches");
  EXPECT_EQ(groups[0].count, 5);
  EXPECT_EQ(groups[0].examples, (std::vector<std::string>{"scene_0", "scene_1", "scene_2"}));
  EXPECT_EQ(groups[1].count, 1);
  EXPECT_EQ(groups[2].count, 1);
  EXPECT_EQ(missReason(report.scenes[5], 0), "");  // detected
  EXPECT_EQ(missReason(report.scenes[6], 0), "rejected: no node matches");

  const EvalReport other = tallyScenes(scenes, MatchRules{}, "layers [20]");
  const std::string text = table1Text({report, other}, "test");
  EXPECT_NE(text.find("Detected: proposed"), std::string::npos) << text;
  EXPECT_NE(text.find("Detected: layers [20]"), std::string::npos) << text;
  EXPECT_EQ(text.find("Number of samples"), text.rfind("Number of samples")) << "one table for both: " << text;
  EXPECT_NE(text.find("   5  rejected: no node matches  (e.g. scene_0, scene_1, scene_2)"), std::string::npos) << text;
  EXPECT_EQ(text.find("scene_3"), std::string::npos) << "more examples than asked for: " << text;

  const std::string csv = sceneListCsv({report, other});
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 2 * (8 + 2)) << csv;  // header, 8 targets + 2 points each
  EXPECT_NE(csv.find("proposed,scene_3,target,0,short,missed,rejected: no node matches,"), std::string::npos) << csv;
}

// A target whose fruit lies in a cluster topped on another fruit (two
// trusses grown into one) says so; a cluster whose top is its own fruit's,
// or one that only touches the fruit, leaves "nothing reported".
TEST(EvalTable, AFruitInsideAClusterToppedElsewhereIsToldApart) {
  GroundTruth gt = straightTarget("short");
  gt.targets[0].fruit_radius_m = 0.02;  // centre (0, 0.02, 0.4), top (0, 0, 0.4)
  auto cluster = [](Vector3d top, std::vector<Vector3d> voxels) {
    SceneScore::FoundCluster c;
    c.fruit_top = top;
    c.voxel_centers = std::move(voxels);
    c.voxel_size = 0.012;
    return c;
  };
  const std::vector<Vector3d> on_the_fruit{Vector3d(0, 0.005, 0.39), Vector3d(0.01, 0.01, 0.385),
                                           Vector3d(-0.01, 0.02, 0.382)};
  SceneScore merged = scoreScene(gt, {});
  merged.clusters.push_back(cluster(Vector3d(0, -0.06, 0.38), on_the_fruit));  // top 60 mm away
  EXPECT_EQ(missReason(merged, 0),
            "its fruit is in a cluster whose top is another fruit's (two trusses in one cluster)");
  SceneScore own = scoreScene(gt, {});
  own.clusters.push_back(cluster(Vector3d(0, -0.01, 0.39), on_the_fruit));  // top 10 mm away: its own
  EXPECT_EQ(missReason(own, 0), "nothing reported at this fruit (no tomato cluster found there)");
  SceneScore touching = scoreScene(gt, {});
  touching.clusters.push_back(
      cluster(Vector3d(0, -0.06, 0.38), {Vector3d(0.026, 0.02, 0.4)}));  // one voxel at the edge
  EXPECT_EQ(missReason(touching, 0), "nothing reported at this fruit (no tomato cluster found there)");
}

// A target whose fruit has hardly a point of the cloud inside it (below the
// frame's edge, or behind a leaf) is told apart from a fruit in view that
// no cluster holds; points outside the sphere and NaN points do not count.
TEST(EvalTable, AFruitOutOfViewIsToldApart) {
  GroundTruth gt = straightTarget("short");
  gt.targets[0].fruit_radius_m = 0.02;  // centre (0, 0.02, 0.4)
  GroundTruthTarget no_sphere = gt.targets[0];
  no_sphere.fruit_radius_m = 0;
  gt.targets.push_back(no_sphere);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<Eigen::Vector3f> points{Eigen::Vector3f(0, 0.02f, 0.39f),      // inside
                                      Eigen::Vector3f(0.019f, 0.02f, 0.4f),  // inside, near the surface
                                      Eigen::Vector3f(0.021f, 0.02f, 0.4f),  // just outside
                                      Eigen::Vector3f(nan, nan, nan), Eigen::Vector3f(0, -0.05f, 0.4f)};
  EXPECT_EQ(fruitPointsInView(gt, points), (std::vector<int>{2, -1}));

  SceneScore hidden = scoreScene(gt, {});
  hidden.target_fruit_points = {kMinFruitPointsInView - 1, -1};
  EXPECT_EQ(missReason(hidden, 0),
            "its fruit is out of view: hardly a point of the cloud inside it (outside the image or hidden)");
  EXPECT_EQ(missReason(hidden, 1), "nothing reported at this fruit (no tomato cluster found there)");
  SceneScore seen = scoreScene(gt, {});
  seen.target_fruit_points = {kMinFruitPointsInView, -1};
  EXPECT_EQ(missReason(seen, 0), "nothing reported at this fruit (no tomato cluster found there)");
}

// An organized 64x64 view (fx = fy = 500, centre pixel 32) of a wall at
// 0.45 m with straightTarget's peduncle (x 0, y 0 to -20 mm, z 0.4 m) in
// front of it, its pixels three columns wide; rows from `occluded_from` down
// show a leaf 30 mm in front of the peduncle instead.
Cloud viewOfThePeduncle(int occluded_from) {
  Cloud c;
  c.width = c.height = 64;
  for (int v = 0; v < 64; ++v)
    for (int u = 0; u < 64; ++u) {
      float z = 0.45f;
      if (u >= 31 && u <= 33 && v >= 6 && v <= 32) z = 0.4f;
      if (u >= 28 && u <= 36 && v >= occluded_from && v <= 40) z = 0.37f;
      c.points.emplace_back(static_cast<float>(u - 32) * z / 500.f, static_cast<float>(v - 32) * z / 500.f, z);
    }
  c.colors.assign(c.points.size(), Rgb{0, 0, 0});
  return c;
}

// How much of a peduncle's window the view shows: all of it in plain view,
// under half behind a leaf whose pixels hide its fruit end (the window's
// 15 % to 70 %), none with no returns; an unorganized cloud of the same
// points, with no pixels to look along, gives more but not all; a target
// with no centerline is unknown.
TEST(EvalTable, HowMuchOfThePeduncleTheViewShows) {
  GroundTruth gt = straightTarget("short");
  GroundTruthTarget no_line = gt.targets[0];
  no_line.peduncle_centerline.clear();
  gt.targets.push_back(no_line);
  const std::vector<double> plain = peduncleWindowSeen(gt, viewOfThePeduncle(64));
  ASSERT_EQ(plain.size(), 2u);
  EXPECT_DOUBLE_EQ(plain[0], 1.0);
  EXPECT_EQ(plain[1], -1.0);
  // Rows 16 and down are y from -12.8 mm to the fruit: 9.8 of the window's 14 mm.
  Cloud leaf = viewOfThePeduncle(16);
  const double behind_leaf = peduncleWindowSeen(gt, leaf)[0];
  EXPECT_NEAR(behind_leaf, 4.2 / 14.0, 0.1);
  leaf.height = 1;
  leaf.width = static_cast<int>(leaf.points.size());
  const double unorganized = peduncleWindowSeen(gt, leaf)[0];  // no pixels: errs towards seen
  EXPECT_GE(unorganized, behind_leaf);
  EXPECT_LT(unorganized, 1.0);
  Cloud empty = viewOfThePeduncle(64);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < 64; ++v)
    for (int u = 0; u < 64; ++u)
      if (u != 0 && u != 63 && v != 32)
        empty.points[static_cast<std::size_t>(v * 64 + u)] = Eigen::Vector3f(nan, nan, nan);  // keep the projection
  EXPECT_DOUBLE_EQ(peduncleWindowSeen(gt, empty)[0], 0.0);

  // The reports: a miss with its peduncle hidden is counted in its group,
  // and the in-view rows count only the targets whose fruit and peduncle
  // the view shows.
  GroundTruth two = straightTarget("short");
  two.targets.push_back(two.targets[0]);
  SceneScore s = scoreScene(two, {});
  s.name = "scene_000";
  s.target_window_seen = {behind_leaf, 1.0};
  EXPECT_TRUE(s.peduncleHidden(0));
  EXPECT_FALSE(s.inView(0));
  EXPECT_TRUE(s.inView(1));
  const EvalReport r = tallyScenes({s}, {}, "proposed");
  EXPECT_TRUE(r.window_seen_known);
  EXPECT_EQ(r.in_view_depths[0].samples, 1);
  SceneScore no_fruit = s;  // the seen peduncle's fruit out of view: not in view
  no_fruit.target_fruit_points = {kMinFruitPointsInView, kMinFruitPointsInView - 1};
  EXPECT_FALSE(no_fruit.inView(1));
  const std::vector<MissGroup> groups = missSummary(r, 3);
  ASSERT_EQ(groups.size(), 1u);
  EXPECT_EQ(groups[0].count, 2);
  EXPECT_EQ(groups[0].hidden, 1);
  const std::string text = table1Text({r}, "t", 3);
  EXPECT_NE(text.find("Fruit and peduncle in view"), std::string::npos) << text;
  EXPECT_NE(text.find("50 % or more of the peduncle's window"), std::string::npos) << text;
  EXPECT_NE(text.find("; 1 with the peduncle hidden)"), std::string::npos) << text;
}

TEST(EvalCommand, OneTableForEveryMethod) {
  const fs::path root = freshDir("methods"), csv = root / "scenes.csv";
  const auto r = runCli("eval " + quoted(kData.string()) + " --run --jobs 2 --csv " + quoted(csv.string()), root);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out.find("Table 1: "), 0u) << r.out;
  EXPECT_NE(r.out.find("Detected: proposed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Detected: layers [20]"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("inf"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Misses of proposed"), std::string::npos) << r.out;
  const std::string rows = slurp(csv);
  EXPECT_NE(rows.find("\nproposed,scene_000,target,"), std::string::npos) << rows;
  EXPECT_NE(rows.find("\nlayers [20],scene_000,target,"), std::string::npos) << rows;

  // A chosen list, in the order given; one job gives the same per-scene list.
  const fs::path csv1 = root / "one.csv";
  const auto one = runCli("eval " + quoted(kData.string()) + " --run --method layers,proposed,paper --jobs 1 --csv " +
                              quoted(csv1.string()),
                          root);
  ASSERT_EQ(one.status, 0) << one.err;
  EXPECT_LT(one.out.find("Detected: layers [20]"), one.out.find("Detected: proposed")) << one.out;
  std::string sorted_a = rows, sorted_b = slurp(csv1);
  std::vector<std::string> a, b;
  for (auto [text, lines] : {std::pair{&sorted_a, &a}, std::pair{&sorted_b, &b}}) {
    std::istringstream in(*text);
    for (std::string line; std::getline(in, line);) lines->push_back(line);
    std::sort(lines->begin(), lines->end());
  }
  EXPECT_EQ(a, b);

  const auto bad = runCli("eval " + quoted(kData.string()) + " --run --method proposed,nope", root);
  EXPECT_EQ(bad.status, 2);
  EXPECT_EQ(bad.err.rfind("error: --method: ", 0), 0u) << bad.err;
}

TEST(EvalCommand, EmptyOrMissingPredictionFolderIsAnError) {
  const fs::path root = freshDir("emptypred"), empty = root / "empty";
  fs::create_directories(empty);
  const auto r = runCli("eval " + quoted(kData.string()) + " --pred " + quoted(empty.string()), root);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_EQ(r.err.rfind("error: " + empty.string() + ": ", 0), 0u) << r.err;
  EXPECT_EQ(r.out, "");
  const auto missing = runCli("eval " + quoted(kData.string()) + " --pred " + quoted((root / "nope").string()), root);
  EXPECT_EQ(missing.status, 2);
  EXPECT_EQ(missing.err.rfind("error: " + (root / "nope").string() + ": no such folder", 0), 0u) << missing.err;
  // Predictions, but for none of the scenes: also an error.
  std::ofstream(empty / "other.json") << R"({"targets": []})";
  const auto none = runCli("eval " + quoted(kData.string()) + " --pred " + quoted(empty.string()), root);
  EXPECT_EQ(none.status, 2);
  EXPECT_NE(none.err.find("none of the 4 scenes"), std::string::npos) << none.err;
}

}  // namespace
}  // namespace cutpoint
