// Scoring (core/eval/evaluation.h) against hand-placed predictions on hand-built
// ground truth, the report files parsed back, and `cutpoint eval` end to end.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "cutpoint/eval/evaluation.h"
#include "cutpoint/io/atomic_file.h"
#include "cutpoint/io/errors.h"
#include "cutpoint/io/ground_truth.h"

namespace fs = std::filesystem;
using namespace cutpoint;
using Eigen::Vector3d;

namespace {

// A peduncle from the fruit top (x0, 0, 0.4) rising 20 mm (up = -y) while
// leaning 14 mm towards a vertical stem at x0 + 20 mm (radius 6 mm), so its
// stem end touches the stem's surface. Centerline sampled every 1/20.
GroundTruthTarget makeTarget(int id, double x0, const std::string& bin) {
  GroundTruthTarget t;
  t.id = id;
  t.bin = bin;
  t.peduncle_radius_m = 0.002;
  const Vector3d a(x0, 0, 0.4), b(x0 + 0.014, -0.020, 0.4);
  for (int i = 0; i <= 20; ++i) t.peduncle_centerline.push_back(a + (b - a) * (i / 20.0));
  t.peduncle_length_m = (b - a).norm();
  t.cutting_point = (a + b) / 2;
  t.fruit_top = a;
  t.fruit_center = a + Vector3d(0, 0.02, 0);
  t.fruit_radius_m = 0.02;
  t.stem_axis = {Vector3d(x0 + 0.020, -0.2, 0.4), Vector3d(x0 + 0.020, 0.2, 0.4)};
  t.stem_radius_m = 0.006;
  return t;
}

GroundTruth oneTarget(const std::string& bin = "medium") {
  GroundTruth gt;
  gt.targets.push_back(makeTarget(0, 0.0, bin));
  return gt;
}

// Point at fraction f of the centerline, moved `offset` metres along +z
// (towards/away from the camera, perpendicular to the peduncle and stem).
Vector3d along(const GroundTruthTarget& t, double f, double offset = 0) {
  const Vector3d a = t.peduncle_centerline.front(), b = t.peduncle_centerline.back();
  return a + (b - a) * f + Vector3d(0, 0, offset);
}

fs::path freshDir(const std::string& name) {
  fs::path dir = fs::temp_directory_path() / ("cutpoint_test_eval_" + std::to_string(getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void writeText(const fs::path& file, const std::string& text) { std::ofstream(file) << text; }

std::string predictionJson(const std::vector<Vector3d>& points) {
  nlohmann::json targets = nlohmann::json::array();
  for (const auto& p : points) targets.push_back({{"cutting_point", {p.x(), p.y(), p.z()}}, {"direction", "vertical"}});
  return nlohmann::json{{"input", "x.pcd"}, {"targets", targets}, {"rejected", nlohmann::json::array()}}.dump();
}

// CSV "metric,short,medium,long,all" back into metric -> 4 cells.
std::map<std::string, std::vector<std::string>> parseCsv(const std::string& text) {
  std::map<std::string, std::vector<std::string>> rows;
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "metric,short,medium,long,all");
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::string cell;
    std::istringstream ls(line);
    while (std::getline(ls, cell, ',')) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.push_back("");
    EXPECT_EQ(cells.size(), 5u) << line;
    rows[cells[0]] = std::vector<std::string>(cells.begin() + 1, cells.end());
  }
  return rows;
}

}  // namespace

TEST(Polyline, ProjectionGivesDistanceAndArcFraction) {
  const std::vector<Vector3d> line{{0, 0, 0}, {0.01, 0, 0}, {0.01, 0.03, 0}};
  const PolylineProjection mid = projectOntoPolyline(line, Vector3d(0.013, 0.01, 0));
  EXPECT_NEAR(mid.distance, 0.003, 1e-12);
  EXPECT_NEAR(mid.length, 0.04, 1e-12);
  EXPECT_NEAR(mid.arc, 0.02, 1e-12);
  EXPECT_NEAR(mid.fraction(), 0.5, 1e-12);
  // Beyond the first vertex the nearest point is the vertex itself.
  const PolylineProjection before = projectOntoPolyline(line, Vector3d(-0.004, 0.003, 0));
  EXPECT_NEAR(before.distance, 0.005, 1e-12);
  EXPECT_NEAR(before.fraction(), 0.0, 1e-12);
  EXPECT_NEAR(distanceToSegment(Vector3d(0, -1, 0), Vector3d(0, 1, 0), Vector3d(0.02, 0.5, 0)), 0.02, 1e-12);
}

TEST(Scoring, PointOnPeduncleAtHalfLengthCounts) {
  const GroundTruth gt = oneTarget();
  const SceneScore s = scoreScene(gt, {along(gt.targets[0], 0.5, 0.005)});  // 5 mm < 2 + 4 mm
  ASSERT_EQ(s.points.size(), 1u);
  EXPECT_EQ(s.points[0].outcome, PointOutcome::Hit);
  EXPECT_EQ(s.points[0].target, 0);
  EXPECT_NEAR(s.points[0].distance_m, 0.005, 1e-9);
  EXPECT_NEAR(s.points[0].fraction, 0.5, 1e-9);
  EXPECT_EQ(s.detected(), 1);
}

TEST(Scoring, PointJustOutsideThePeduncleToleranceIsAFalsePositive) {
  const GroundTruth gt = oneTarget();
  const SceneScore s = scoreScene(gt, {along(gt.targets[0], 0.5, 0.0065)});  // 6.5 mm > 6 mm
  EXPECT_EQ(s.points[0].outcome, PointOutcome::FalsePositive);
  EXPECT_EQ(s.detected(), 0);
}

TEST(Scoring, PointsNearTheEndsOfTheCenterlineDoNotCount) {
  const GroundTruth gt = oneTarget();
  // 5 %: on the peduncle, far from the stem (the fruit end): a false positive.
  const SceneScore low = scoreScene(gt, {along(gt.targets[0], 0.05)});
  EXPECT_EQ(low.points[0].outcome, PointOutcome::FalsePositive);
  EXPECT_EQ(low.detected(), 0);
  // 95 %: on the peduncle where it meets the stem: a stem cut, not a detection.
  const SceneScore high = scoreScene(gt, {along(gt.targets[0], 0.95)});
  EXPECT_EQ(high.points[0].outcome, PointOutcome::StemCut);
  EXPECT_EQ(high.detected(), 0);
  // Inside the window near its ends, away from the stem: 16 % counts.
  EXPECT_EQ(scoreScene(gt, {along(gt.targets[0], 0.16)}).detected(), 1);
}

TEST(Scoring, PointNearBothPeduncleAndStemIsAStemCut) {
  const GroundTruth gt = oneTarget();
  // 84 % is inside the peduncle window but 8.2 mm from the stem axis (< 6 + 3 mm).
  const Vector3d p = along(gt.targets[0], 0.84);
  ASSERT_LT(projectOntoPolyline(gt.targets[0].peduncle_centerline, p).distance, 1e-9);
  const SceneScore s = scoreScene(gt, {p});
  EXPECT_EQ(s.points[0].outcome, PointOutcome::StemCut);
  EXPECT_NEAR(s.points[0].distance_m, 0.020 - 0.014 * 0.84, 1e-9);
  EXPECT_EQ(s.points[0].peduncle_target, 0);  // recorded, but it detects nothing
  EXPECT_EQ(s.detected(), 0);
  EXPECT_EQ(tallyScenes({s}, MatchRules{}, "x").stem_cuts_on_peduncle, 1);
  // A stem cut away from any peduncle is not "on a peduncle".
  EXPECT_EQ(scoreScene(gt, {Vector3d(0.02, -0.1, 0.4)}).points[0].peduncle_target, -1);
}

TEST(Scoring, GroundTruthIsCheckedAgainstTheRules) {
  GroundTruth gt = oneTarget();
  SceneScore s = scoreScene(gt, {});
  EXPECT_EQ(s.target_gt_cut_is_stem_cut, (std::vector<bool>{false}));  // its midpoint is 13 mm from the axis
  EXPECT_EQ(s.target_undetectable, (std::vector<bool>{false}));
  // A stem axis along the whole peduncle: its cut and every window point are stem cuts.
  gt.targets[0].stem_axis = {gt.targets[0].peduncle_centerline.front(), gt.targets[0].peduncle_centerline.back()};
  s = scoreScene(gt, {});
  EXPECT_EQ(s.target_gt_cut_is_stem_cut, (std::vector<bool>{true}));
  EXPECT_EQ(s.target_undetectable, (std::vector<bool>{true}));
  const EvalReport r = tallyScenes({s}, MatchRules{}, "x");
  EXPECT_EQ(r.gt_cuts_are_stem_cuts, 1);
  EXPECT_EQ(r.gt_undetectable, 1);
  // Stem only beside the upper half (from 70 % on within tolerance): the cut
  // at 50 % is clear, so it is detectable.
  gt = oneTarget();
  const Vector3d at60 = along(gt.targets[0], 0.6);
  gt.targets[0].stem_axis = {at60 + Vector3d(0.0095, 0, 0), at60 + Vector3d(0.0095, -0.2, 0)};
  s = scoreScene(gt, {});
  EXPECT_EQ(s.target_gt_cut_is_stem_cut, (std::vector<bool>{false}));
  EXPECT_EQ(s.target_undetectable, (std::vector<bool>{false}));
}

TEST(Scoring, PointOnTheStemIsAStemCutAndPointInTheAirAFalsePositive) {
  const GroundTruth gt = oneTarget();
  const SceneScore s = scoreScene(gt, {Vector3d(0.022, -0.05, 0.4), Vector3d(0.1, 0.1, 0.5)});
  EXPECT_EQ(s.points[0].outcome, PointOutcome::StemCut);
  EXPECT_EQ(s.points[0].target, 0);
  EXPECT_NEAR(s.points[0].distance_m, 0.002, 1e-9);
  EXPECT_EQ(s.points[1].outcome, PointOutcome::FalsePositive);
  EXPECT_EQ(s.points[1].target, -1);
  EXPECT_EQ(s.count(PointOutcome::StemCut), 1);
  EXPECT_EQ(s.count(PointOutcome::FalsePositive), 1);
  EXPECT_EQ(s.detected(), 0);
}

TEST(Scoring, SecondHitOnTheSameTargetIsADuplicateNotAFalsePositive) {
  const GroundTruth gt = oneTarget();
  const SceneScore s = scoreScene(gt, {along(gt.targets[0], 0.4), along(gt.targets[0], 0.6)});
  EXPECT_EQ(s.points[0].outcome, PointOutcome::Hit);
  EXPECT_EQ(s.points[1].outcome, PointOutcome::Duplicate);
  EXPECT_EQ(s.count(PointOutcome::FalsePositive), 0);
  EXPECT_EQ(s.detected(), 1);
}

TEST(Scoring, APointMatchingTwoPeduncleGoesToTheNearest) {
  GroundTruth gt;
  gt.targets.push_back(makeTarget(0, 0.0, "short"));
  gt.targets.push_back(makeTarget(1, 0.004, "long"));  // 4 mm to the right, its own stem further right
  gt.targets[0].stem_axis = gt.targets[1].stem_axis;   // one shared stem, far from both midpoints
  const Vector3d p = along(gt.targets[1], 0.5) + Vector3d(-0.0015, 0, 0);  // 1.5 mm from t1, 2.5 mm from t0
  const SceneScore s = scoreScene(gt, {p});
  EXPECT_EQ(s.points[0].outcome, PointOutcome::Hit);
  EXPECT_EQ(s.points[0].target, 1);
  EXPECT_EQ(s.target_detected, (std::vector<bool>{false, true}));
}

TEST(Scoring, TargetWithoutStemAxisHasNoStemCuts) {
  GroundTruth gt = oneTarget();
  gt.targets[0].stem_axis = {Vector3d::Zero(), Vector3d::Zero()};
  gt.targets[0].stem_radius_m = 0;
  EXPECT_EQ(scoreScene(gt, {Vector3d(0.0, 0.0, 0.0)}).points[0].outcome, PointOutcome::FalsePositive);
  EXPECT_EQ(scoreScene(gt, {along(gt.targets[0], 0.95)}).points[0].outcome, PointOutcome::FalsePositive);
}

class Tally : public ::testing::Test {
 protected:
  // short: 2 targets, 1 detected (+1 stem cut); medium: 1 target, 0 detected
  // (prediction file missing); long: 1 target, detected (+ a false positive
  // and a duplicate); one target with a length outside every bin.
  void SetUp() override {
    GroundTruth shorts;
    shorts.targets = {makeTarget(0, 0.0, "short"), makeTarget(1, 0.1, "short")};
    SceneScore a = scoreScene(shorts, {along(shorts.targets[0], 0.5), Vector3d(0.12, -0.1, 0.4)});
    a.name = "a";
    SceneScore b = scoreScene(oneTarget("medium"), {});
    b.name = "b";
    b.prediction_missing = true;
    b.prediction_file = "pred/b.json";
    const GroundTruth longs = oneTarget("long");
    SceneScore c =
        scoreScene(longs, {along(longs.targets[0], 0.3), along(longs.targets[0], 0.7), Vector3d(-0.1, 0, 0.4)});
    c.name = "c";
    SceneScore d = scoreScene(oneTarget(""), {});
    d.name = "d";
    report = tallyScenes({a, b, c, d}, MatchRules{}, "hand-placed");
  }
  EvalReport report;
};

TEST_F(Tally, CountsPerBinAndTotals) {
  const auto& bins = report.bins;
  EXPECT_EQ(bins[0].samples, 2);
  EXPECT_EQ(bins[0].detected, 1);
  EXPECT_EQ(bins[0].stem_cuts, 1);
  EXPECT_EQ(bins[1].samples, 1);
  EXPECT_EQ(bins[1].detected, 0);
  EXPECT_EQ(bins[2].samples, 1);
  EXPECT_EQ(bins[2].detected, 1);
  EXPECT_EQ(bins[2].stem_cuts, 0);
  EXPECT_EQ(bins[3].samples, 5);  // the unbinned target counts in "all" only
  EXPECT_EQ(bins[3].detected, 2);
  EXPECT_DOUBLE_EQ(bins[3].percent(), 40.0);
  EXPECT_EQ(report.stem_cuts, 1);
  EXPECT_EQ(report.false_positives, 1);
  EXPECT_EQ(report.duplicates, 1);
  EXPECT_EQ(report.reported_points, 5);
  EXPECT_EQ(report.missing_predictions, 1);
}

TEST(TallyByDepth, TargetsCountInTheBandOfTheirFruitsDepth) {
  // Three targets, their fruit centres at 0.4, 0.8 and 1.2 m; the first and
  // the last detected.
  GroundTruth gt;
  for (int i = 0; i < 3; ++i) {
    GroundTruthTarget t = makeTarget(i, 0.1 * i, "medium");
    const Vector3d shift(0, 0, 0.4 * i);
    for (Vector3d& p : t.peduncle_centerline) p += shift;
    t.cutting_point += shift;
    t.fruit_top += shift;
    t.fruit_center += shift;
    t.stem_axis.first += shift;
    t.stem_axis.second += shift;
    gt.targets.push_back(t);
  }
  SceneScore s = scoreScene(gt, {along(gt.targets[0], 0.5), along(gt.targets[2], 0.5)});
  s.name = "depths";
  const EvalReport r = tallyScenes({s}, MatchRules{}, "hand-placed");
  ASSERT_EQ(r.depths.size(), 3u);
  EXPECT_EQ(r.depths[0].samples, 1);
  EXPECT_EQ(r.depths[0].detected, 1);
  EXPECT_EQ(r.depths[1].samples, 1);
  EXPECT_EQ(r.depths[1].detected, 0);
  EXPECT_EQ(r.depths[2].samples, 1);
  EXPECT_EQ(r.depths[2].detected, 1);
  const std::string text = table1Text({r}, "depths");
  EXPECT_NE(text.find("0.6 to 1 m"), std::string::npos) << text;
  EXPECT_NE(text.find("0 (0.0%)"), std::string::npos) << text;
  const std::string md = table1Markdown({r}, "depths");
  EXPECT_NE(md.find("| Detected: hand-placed | 1 (100.0%) | 0 (0.0%) | 1 (100.0%) |"), std::string::npos) << md;
}

TEST_F(Tally, CsvAndMarkdownFilesReadBack) {
  const fs::path dir = freshDir("report");
  writeReportCsv(report, (dir / "t1.csv").string());
  writeReportMarkdown(report, (dir / "t1.md").string());
  auto rows = parseCsv(readFileText((dir / "t1.csv").string()));
  EXPECT_EQ(rows["samples"], (std::vector<std::string>{"2", "1", "1", "5"}));
  EXPECT_EQ(rows["detected"], (std::vector<std::string>{"1", "0", "1", "2"}));
  EXPECT_EQ(rows["detected_pct"], (std::vector<std::string>{"50.00", "0.00", "100.00", "40.00"}));
  EXPECT_EQ(rows["stem_cuts"], (std::vector<std::string>{"1", "0", "0", "1"}));
  EXPECT_EQ(rows["false_positives"][3], "1");
  EXPECT_EQ(rows["duplicates"][3], "1");
  EXPECT_EQ(rows["reported_points"][3], "5");
  EXPECT_EQ(rows["missing_predictions"][3], "1");
  EXPECT_EQ(rows["stem_cuts_on_peduncle"][3], "0");
  EXPECT_EQ(rows["gt_cuts_are_stem_cuts"][3], "0");
  EXPECT_EQ(rows["gt_undetectable"][3], "0");
  EXPECT_EQ(rows["scenes"][3], "4");

  const std::string md = readFileText((dir / "t1.md").string());
  EXPECT_NE(md.find("| Number of samples | 2 | 1 | 1 | 5 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| Detected | 1 | 0 | 1 | 2 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| Detected [%] | 50.0 | 0.0 | 100.0 | 40.0 |"), std::string::npos) << md;
  EXPECT_NE(md.find("- Stem cuts: 1"), std::string::npos);
  EXPECT_NE(md.find("- False positives: 1"), std::string::npos);
  EXPECT_NE(md.find("| b | 1 | 0 | 0 | 0 | no prediction file |"), std::string::npos) << md;
  EXPECT_NE(md.find("stem cut"), std::string::npos);  // the legend says how overlaps count
  // No temp files left beside the outputs.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 2);
}

TEST_F(Tally, TextListsOnlyNotableScenesUnlessAskedForAll) {
  const std::string text = reportText(report);
  EXPECT_NE(text.find("Number of samples"), std::string::npos);
  EXPECT_NE(text.find("  a: 1/2 detected"), std::string::npos) << text;
  EXPECT_NE(text.find("  b: 0/1 detected, no prediction file pred/b.json"), std::string::npos) << text;
  EXPECT_NE(text.find("Legend:"), std::string::npos);
  EXPECT_NE(text.find("  c: 1/1 detected; hit t0 (long)"), std::string::npos) << text;  // has a false positive

  const GroundTruth gt = oneTarget();
  SceneScore clean = scoreScene(gt, {along(gt.targets[0], 0.5)});
  clean.name = "clean";
  const EvalReport one = tallyScenes({clean}, MatchRules{}, "clean");
  EXPECT_EQ(reportText(one).find("clean: "), std::string::npos);
  EXPECT_NE(reportText(one, true).find("  clean: 1/1 detected; hit t0 (medium) 0.0 mm, 50 %"), std::string::npos)
      << reportText(one, true);
}

TEST(EvalFiles, BadPredictionFilesNameTheFile) {
  const fs::path dir = freshDir("badpred");
  const std::map<std::string, std::string> bad{
      {"notjson.json", "{not json"},
      {"array.json", "[1, 2]"},
      {"notargets.json", "{\"input\": \"x\"}"},
      {"shortpoint.json", "{\"targets\": [{\"cutting_point\": [1, 2]}]}"},
      {"stringpoint.json", "{\"targets\": [{\"cutting_point\": [1, \"a\", 2]}]}"},
      {"nopoint.json", "{\"targets\": [{\"direction\": \"vertical\"}]}"},
  };
  for (const auto& [name, text] : bad) {
    const std::string file = (dir / name).string();
    writeText(file, text);
    try {
      loadPredictedPoints(file);
      ADD_FAILURE() << name << " was accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), file);
    }
  }
  EXPECT_THROW(loadPredictedPoints((dir / "absent.json").string()), InputError);
  writeText(dir / "good.json", predictionJson({Vector3d(1, 2, 3)}));
  const auto points = loadPredictedPoints((dir / "good.json").string());
  ASSERT_EQ(points.size(), 1u);
  EXPECT_EQ(points[0], Vector3d(1, 2, 3));
}

TEST(EvalFiles, BadGroundTruthFolderOrFileNamesIt) {
  const fs::path dir = freshDir("badgt");
  try {
    loadEvalScenes(dir.string());
    ADD_FAILURE() << "empty folder accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), dir.string());
  }
  GroundTruth gt = oneTarget();
  gt.cloud = "scene_a.pcd";
  saveGroundTruth(gt, (dir / "scene_a.gt.json").string());
  writeText(dir / "scene_b.gt.json", "{\"targets\": [{\"id\": 3}]}");
  try {
    loadEvalScenes(dir.string());
    ADD_FAILURE() << "bad gt accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), (dir / "scene_b.gt.json").string());
  }
  fs::remove(dir / "scene_b.gt.json");
  const auto scenes = loadEvalScenes(dir.string());
  ASSERT_EQ(scenes.size(), 1u);
  EXPECT_EQ(scenes[0].name, "scene_a");
  EXPECT_EQ(scenes[0].cloud_file, (dir / "scene_a.pcd").string());
}

namespace {

std::vector<std::string> splitCsvLine(const std::string& line) {
  std::vector<std::string> cells(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
      cells.back() += '"';
      ++i;
    } else if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      cells.emplace_back();
    } else {
      cells.back() += c;
    }
  }
  return cells;
}

// `eval --csv` (a row per target and per point) tallied back into the
// metric -> short,medium,long,all cells of Table 1.
std::map<std::string, std::vector<std::string>> tableFromSceneCsv(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "method,scene,kind,target,bin,outcome,reason,distance_mm,x,y,z,window_seen");
  const std::vector<std::string> bins{"short", "medium", "long"};
  std::map<std::string, std::vector<int>> counts;
  for (const char* m :
       {"samples", "detected", "stem_cuts", "false_positives", "duplicates", "reported_points", "missing_predictions"})
    counts[m] = std::vector<int>(4, 0);
  std::set<std::string> missing;
  auto add = [&](const char* metric, const std::string& bin) {
    const auto b = std::find(bins.begin(), bins.end(), bin);
    if (b != bins.end()) ++counts[metric][b - bins.begin()];
    ++counts[metric][3];
  };
  while (std::getline(in, line)) {
    const auto cells = splitCsvLine(line);
    EXPECT_EQ(cells.size(), 12u) << line;
    if (cells.size() != 12u) continue;
    if (cells[2] == "target") {
      add("samples", cells[4]);
      if (cells[5] == "detected") add("detected", cells[4]);
      if (cells[6] == "no prediction file") missing.insert(cells[1]);
    } else {
      add("reported_points", "");
      if (cells[5] == "stem cut") add("stem_cuts", cells[4]);
      if (cells[5] == "false positive") add("false_positives", "");
      if (cells[5] == "duplicate") add("duplicates", "");
    }
  }
  counts["missing_predictions"][3] = static_cast<int>(missing.size());
  std::map<std::string, std::vector<std::string>> rows;
  for (const auto& [metric, cells] : counts)
    for (int c : cells) rows[metric].push_back(std::to_string(c));
  return rows;
}

struct RunResult {
  int status = -1;
  std::string out, err;
};

RunResult runCutpoint(const std::string& args, const fs::path& scratch) {
  const fs::path out = scratch / "stdout.txt", err = scratch / "stderr.txt";
  const std::string cmd =
      std::string(CUTPOINT_BIN_DIR "/cutpoint ") + args + " >" + out.string() + " 2>" + err.string();
  const int raw = std::system(cmd.c_str());
  RunResult r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.out = readFileText(out.string());
  r.err = readFileText(err.string());
  return r;
}

// The binary is a build dependency of this test: missing, it is a failure.
bool haveBinary() { return fs::exists(CUTPOINT_BIN_DIR "/cutpoint"); }

}  // namespace

// Four hand-built scenes, predictions placed by hand: a hit (short), a stem
// cut plus a point in the air (medium), a point at 95 % of the peduncle
// (long, no detection), and a scene with no prediction file (long).
TEST(EvalCommand, ScoresAPredictionFolder) {
  ASSERT_TRUE(haveBinary()) << "no cutpoint binary at " CUTPOINT_BIN_DIR "/cutpoint";
  const fs::path root = freshDir("cmd"), gt_dir = root / "gt", pred = root / "pred";
  fs::create_directories(gt_dir);
  fs::create_directories(pred);
  const std::vector<std::string> bins{"short", "medium", "long", "long"};
  for (int i = 0; i < 4; ++i) {
    GroundTruth gt = oneTarget(bins[i]);
    gt.cloud = "scene_" + std::to_string(i) + ".pcd";
    saveGroundTruth(gt, (gt_dir / ("scene_" + std::to_string(i) + ".gt.json")).string());
  }
  const GroundTruthTarget t = makeTarget(0, 0.0, "");
  writeText(pred / "scene_0.json", predictionJson({along(t, 0.5, 0.002)}));
  writeText(pred / "scene_1.json", predictionJson({Vector3d(0.02, -0.1, 0.4), Vector3d(0, -0.2, 0.3)}));
  writeText(pred / "scene_2.json", predictionJson({along(t, 0.95, 0.0)}));

  const fs::path csv = root / "t1.csv", md = root / "t1.md";
  const RunResult r = runCutpoint(
      "eval " + gt_dir.string() + " --pred " + pred.string() + " --csv " + csv.string() + " --md " + md.string(), root);
  ASSERT_EQ(r.status, 0) << r.err;
  auto rows = tableFromSceneCsv(readFileText(csv.string()));
  EXPECT_EQ(rows["samples"], (std::vector<std::string>{"1", "1", "2", "4"}));
  EXPECT_EQ(rows["detected"], (std::vector<std::string>{"1", "0", "0", "1"}));
  EXPECT_EQ(rows["stem_cuts"], (std::vector<std::string>{"0", "1", "1", "2"}));
  EXPECT_EQ(rows["false_positives"][3], "1");
  EXPECT_EQ(rows["missing_predictions"][3], "1");
  EXPECT_NE(r.out.find("Number of samples"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("no prediction file  (e.g. scene_3)"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("scene_3.json"), std::string::npos) << r.err;  // the missing file is reported
  EXPECT_NE(readFileText(md.string()).find("| 1 (100.0%) | 0 (0.0%) | 0 (0.0%) | 1 (25.0%) |"), std::string::npos)
      << readFileText(md.string());

  // A broken prediction file: one line naming it, non-zero exit, no report written.
  writeText(pred / "scene_3.json", "{\"targets\": [{\"cutting_point\": [0, 0]}]}");
  fs::remove(csv);
  const RunResult bad =
      runCutpoint("eval " + gt_dir.string() + " --pred " + pred.string() + " --csv " + csv.string(), root);
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.err.find((pred / "scene_3.json").string()), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(csv));

  // --run on scenes whose clouds are not there: named before anything runs.
  const RunResult noclouds = runCutpoint("eval " + gt_dir.string() + " --run", root);
  EXPECT_NE(noclouds.status, 0);
  EXPECT_NE(noclouds.err.find((gt_dir / "scene_0.pcd").string() + ": no such file"), std::string::npos) << noclouds.err;
  // Neither --pred nor --run, or both: a usage error.
  EXPECT_NE(runCutpoint("eval " + gt_dir.string(), root).status, 0);
  EXPECT_NE(runCutpoint("eval " + gt_dir.string() + " --run --pred " + pred.string(), root).status, 0);
  // A ground-truth folder that does not exist is named.
  const RunResult nogt = runCutpoint("eval " + (root / "nope").string() + " --pred " + pred.string(), root);
  EXPECT_NE(nogt.status, 0);
  EXPECT_NE(nogt.err.find((root / "nope").string()), std::string::npos) << nogt.err;
}

namespace {

// A point on the centerline inside the window and clear of every stem
// tolerance (the one farthest from the stems), so it must score as a hit.
Vector3d clearWindowPoint(const GroundTruth& gt, const GroundTruthTarget& t) {
  Vector3d best = t.cutting_point;
  double best_clearance = -1;
  double length = 0;
  for (std::size_t k = 1; k < t.peduncle_centerline.size(); ++k)
    length += (t.peduncle_centerline[k] - t.peduncle_centerline[k - 1]).norm();
  double arc = 0;
  for (std::size_t k = 0; k < t.peduncle_centerline.size(); ++k) {
    if (k > 0) arc += (t.peduncle_centerline[k] - t.peduncle_centerline[k - 1]).norm();
    if (arc < 0.2 * length || arc > 0.8 * length) continue;
    double clearance = 1e9;
    for (const auto& u : gt.targets)
      clearance =
          std::min(clearance, distanceToSegment(u.stem_axis.first, u.stem_axis.second, t.peduncle_centerline[k]) -
                                  u.stem_radius_m - 0.003);
    if (clearance > best_clearance) {
      best_clearance = clearance;
      best = t.peduncle_centerline[k];
    }
  }
  return best;
}

Vector3d atFraction(const GroundTruthTarget& t, double f) {
  double length = 0;
  for (std::size_t k = 1; k < t.peduncle_centerline.size(); ++k)
    length += (t.peduncle_centerline[k] - t.peduncle_centerline[k - 1]).norm();
  double arc = 0;
  for (std::size_t k = 1; k < t.peduncle_centerline.size(); ++k) {
    const Vector3d a = t.peduncle_centerline[k - 1], b = t.peduncle_centerline[k];
    const double seg = (b - a).norm();
    if (arc + seg >= f * length) return a + (b - a) * ((f * length - arc) / seg);
    arc += seg;
  }
  return t.peduncle_centerline.back();
}

}  // namespace

// Generated scenes (`cutpoint generate`), predictions placed by hand from
// their ground truth: scene 0 a clear point on every peduncle, scene 1 a point
// on every target's stem axis, scene 2 one point 30 cm behind the fruit,
// scene 3 points at 5 % and 95 % of every peduncle.
TEST(EvalCommand, ScoresHandPlacedPredictionsOnGeneratedScenes) {
  ASSERT_TRUE(haveBinary()) << "no cutpoint binary at " CUTPOINT_BIN_DIR "/cutpoint";
  const fs::path root = freshDir("generated"), gt_dir = root / "gt", pred = root / "pred";
  fs::create_directories(pred);
  const RunResult gen = runCutpoint("generate --out " + gt_dir.string() + " --count 4 --seed 7 --quiet", root);
  ASSERT_EQ(gen.status, 0) << gen.err;
  const auto scenes = loadEvalScenes(gt_dir.string());
  ASSERT_EQ(scenes.size(), 4u);
  std::map<std::string, int> targets_per_bin, hits_per_bin;
  int stem_points = 0, end_points = 0, all_targets = 0;
  std::vector<Vector3d> points[4];
  for (int i = 0; i < 4; ++i) {
    const GroundTruth& gt = scenes[i].gt;
    for (const auto& t : gt.targets) {
      ++targets_per_bin[t.bin];
      ++all_targets;
      if (i == 0) {
        points[0].push_back(clearWindowPoint(gt, t));
        ++hits_per_bin[t.bin];
      }
      if (i == 1) points[1].push_back((t.stem_axis.first + t.stem_axis.second) / 2);
      if (i == 3) {
        points[3].push_back(atFraction(t, 0.05));
        points[3].push_back(atFraction(t, 0.95));
      }
    }
    if (i == 2) points[2].push_back(gt.targets.at(0).fruit_center + Vector3d(0, 0, 0.3));
    writeText(pred / (scenes[i].name + ".json"), predictionJson(points[i]));
  }
  stem_points = static_cast<int>(points[1].size());
  end_points = static_cast<int>(points[3].size());

  const fs::path csv = root / "t1.csv";
  const RunResult r =
      runCutpoint("eval " + gt_dir.string() + " --pred " + pred.string() + " --csv " + csv.string(), root);
  ASSERT_EQ(r.status, 0) << r.err;
  auto rows = tableFromSceneCsv(readFileText(csv.string()));
  const std::vector<std::string> bins{"short", "medium", "long"};
  for (int b = 0; b < 3; ++b) {
    EXPECT_EQ(rows["samples"][b], std::to_string(targets_per_bin[bins[b]])) << bins[b];
    EXPECT_EQ(rows["detected"][b], std::to_string(hits_per_bin[bins[b]])) << bins[b];
  }
  EXPECT_EQ(rows["samples"][3], std::to_string(all_targets));
  const int stem_cuts = std::stoi(rows["stem_cuts"][3]), fps = std::stoi(rows["false_positives"][3]);
  // Every stem point is a stem cut; the air point a false positive; the
  // points near the ends detect nothing (each is a stem cut or a false positive).
  EXPECT_GE(stem_cuts, stem_points);
  EXPECT_GE(fps, 1);
  EXPECT_EQ(stem_cuts + fps, stem_points + 1 + end_points);
  EXPECT_EQ(rows["duplicates"][3], "0");
  EXPECT_EQ(rows["reported_points"][3],
            std::to_string(static_cast<int>(points[0].size()) + stem_points + 1 + end_points));
}

// --run on generated scenes: the predictions it writes, scored again with
// --pred, give the same table; the layers baseline runs the same way.
TEST(EvalCommand, RunWritesPredictionsThatScoreTheSameWithPred) {
  ASSERT_TRUE(haveBinary()) << "no cutpoint binary at " CUTPOINT_BIN_DIR "/cutpoint";
  const fs::path root = freshDir("run"), gt_dir = root / "gt";
  const RunResult gen =
      runCutpoint("generate --out " + gt_dir.string() + " --count 3 --seed 11 --format pcd-compressed --quiet", root);
  ASSERT_EQ(gen.status, 0) << gen.err;
  // A colour model from the scenes' own labels, so the test does not depend on the shipped one.
  const fs::path svm = root / "svm.yml";
  const RunResult train = runCutpoint("train-svm " + gt_dir.string() + " --out " + svm.string(), root);
  ASSERT_EQ(train.status, 0) << train.err;

  for (const std::string method : {"proposed", "layers"}) {
    const fs::path out = root / ("pred_" + method), run_csv = root / (method + "_run.csv"),
                   pred_csv = root / (method + "_pred.csv");
    const RunResult run =
        runCutpoint("eval " + gt_dir.string() + " --run --method " + method + " --svm " + svm.string() +
                        " --jobs 2 --out-pred " + out.string() + " --csv " + run_csv.string(),
                    root);
    ASSERT_EQ(run.status, 0) << run.err;
    EXPECT_NE(run.err.find("eval: 3/3 scenes"), std::string::npos) << run.err;  // plain progress lines off a tty
    for (const char* name : {"scene_000", "scene_001", "scene_002"}) {
      const auto j = nlohmann::json::parse(readFileText((out / method / (std::string(name) + ".json")).string()));
      EXPECT_TRUE(j["targets"].is_array());
      EXPECT_EQ(j.value("method", "proposed"), method);
    }
    const RunResult again = runCutpoint(
        "eval " + gt_dir.string() + " --pred " + (out / method).string() + " --csv " + pred_csv.string(), root);
    ASSERT_EQ(again.status, 0) << again.err;
    EXPECT_EQ(tableFromSceneCsv(readFileText(run_csv.string())), tableFromSceneCsv(readFileText(pred_csv.string())))
        << method;
    EXPECT_EQ(tableFromSceneCsv(readFileText(run_csv.string()))["samples"][3], std::to_string([&] {
                int n = 0;
                for (const auto& s : loadEvalScenes(gt_dir.string())) n += static_cast<int>(s.gt.targets.size());
                return n;
              }()));
  }
}
