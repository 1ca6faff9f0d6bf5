// Scoring detections against ground truth the way the paper's Table 1 does
// (docs/format.md "Scoring"). Pure: no detector, no threads; `cutpoint
// eval` feeds it ground truth and reported cutting points.
//
// How every reported cutting point is counted — each point gets exactly one
// outcome, so hits + stem cuts + false positives = reported points:
//  1. Stem cut: the point lies within stem_radius + stem_margin of the stem
//     axis (a segment) of any target in the scene. This wins over everything
//     else, also when the point is on a peduncle too: a cut there kills the
//     plant, so it never detects a target.
//  2. Hit: otherwise, the point lies within peduncle_radius + peduncle_margin
//     of a target's centerline (polyline distance) and its projection falls
//     between min_fraction and max_fraction of the centerline's arc length.
//     Of several such targets, the one with the nearest centerline gets it.
//     A target is detected when it gets at least one hit; further hits on an
//     already detected target are counted as duplicates, not false positives.
//  3. False positive: anything else.
// Targets count in their Table 1 bin ("short", "medium", "long") and in
// "all"; a target with another or no bin counts in "all" only. A stem cut is
// listed under the bin of the target whose stem tolerance it is deepest in.
// The report also checks the ground truth against these rules: targets whose
// own cutting_point is a stem cut, and targets no point can detect.
#pragma once
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "cutpoint/io/cloud.h"
#include "cutpoint/io/ground_truth.h"

namespace cutpoint {

struct MatchRules {
  double peduncle_margin_m = 0.004;  // added to the peduncle radius
  double stem_margin_m = 0.003;      // added to the stem radius
  double min_fraction = 0.15;        // of the centerline's arc length, from the fruit end
  double max_fraction = 0.85;
  // Why a target was missed (missReason): a fruit the producer rejected
  // within this distance of the target's fruit top was its attempt at it,
  double rejected_fruit_radius_m = 0.03;
  // and a stray reported point within this distance of the fruit top (a
  // peduncle is at most 42 mm long) was a cut meant for it.
  double stray_point_radius_m = 0.06;
};

// Nearest point of a polyline to `p`.
struct PolylineProjection {
  double distance = 0;  // from p to the polyline
  double arc = 0;       // arc length from the first vertex to the nearest point
  double length = 0;    // total arc length
  double fraction() const { return length > 0 ? arc / length : 0; }
};
PolylineProjection projectOntoPolyline(const std::vector<Eigen::Vector3d>& polyline, const Eigen::Vector3d& p);
double distanceToSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& p);

// Per target of `gt`, how many of `points` (a cloud's, NaN where no return)
// lie inside its fruit's sphere (fruit_radius_m around fruit_center); -1
// for a target with no fruit sphere. A visible fruit's surface points fall
// inside it about half the time (depth noise); a fruit with fewer than
// kMinFruitPointsInView is outside the image or hidden (a few calyx or
// peduncle points reach into the sphere of a fruit below the frame's edge).
constexpr int kMinFruitPointsInView = 10;
std::vector<int> fruitPointsInView(const GroundTruth& gt, const std::vector<Eigen::Vector3f>& points);

// Per target of `gt`, the share of its peduncle's window (rules'
// min_fraction to max_fraction of the centerline, sampled every
// kWindowSampleStep of arc) that the view shows: on an organized cloud, a
// sample whose pixels (the peduncle's width about its projection) hold a
// point beside it, within the detection tolerance of the centerline
// (peduncle radius + peduncle_margin_m), so a stretch behind a fruit or a
// leaf, or outside the image, is not seen; on an unorganized one, a sample with any point within
// that reach (a fruit's, the stem's or the peduncle's a few mm on, so the
// share errs towards "seen").
// -1 for a target with no centerline.
constexpr double kWindowSampleStep = 0.001;  // metres of arc, a third of a peduncle's width
std::vector<double> peduncleWindowSeen(const GroundTruth& gt, const Cloud& cloud, const MatchRules& rules = {});
// A peduncle the view shows less of than this is "hidden" in the reports:
// most of the stretch a cut must hit has no point to cut at.
constexpr double kMinWindowSeen = 0.5;

// Reported cutting points of one `cutpoint detect` JSON (targets[].cutting_point).
// Throws InputError naming `file` when it is unreadable or not that shape.
std::vector<Eigen::Vector3d> loadPredictedPoints(const std::string& file);

enum class PointOutcome { Hit, Duplicate, StemCut, FalsePositive };
const char* outcomeName(PointOutcome outcome);

struct PointScore {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  PointOutcome outcome = PointOutcome::FalsePositive;
  int target = -1;           // index into the scene's targets: hit/duplicate target, or stem owner
  double distance_m = 0;     // to that target's centerline (hit) or stem axis (stem cut)
  double fraction = 0;       // projection along the centerline (hits only)
  int peduncle_target = -1;  // stem cuts: the target it would have hit otherwise, or -1
};

struct SceneScore {
  std::string name;  // scene stem, e.g. "scene_003"
  std::string gt_file;
  std::string prediction_file;  // empty when predictions came from memory
  bool prediction_missing = false;
  std::vector<std::string> target_bins;
  std::vector<bool> target_detected;
  // Checks of the ground truth against the rules: the target's own
  // cutting_point scores as a stem cut / no centerline vertex inside the
  // window is clear of every stem tolerance (no point can detect it).
  std::vector<bool> target_gt_cut_is_stem_cut, target_undetectable;
  std::vector<PointScore> points;
  std::vector<std::string> notes;                     // free text from the producer, e.g. the detector's rejections
  std::vector<Eigen::Vector3d> target_fruit_tops;     // per target, for matching rejections
  std::vector<double> target_depths;                  // per target, its fruit centre's camera z (metres)
  std::vector<Eigen::Vector3d> target_fruit_centers;  // per target (zero when the ground truth has none)
  std::vector<double> target_fruit_radii;             // per target, metres (0 when unknown)
  struct Rejection {
    Eigen::Vector3d fruit_top = Eigen::Vector3d::Zero();
    std::string reason;
  };
  std::vector<Rejection> rejections;  // fruits the producer found but gave no cut for
  // The producer's fruit clusters, cut or not, where it says what they hold
  // (`eval --run`): a target's fruit inside a cluster whose top lies on
  // another fruit was missed for that (two trusses grown into one cluster).
  struct FoundCluster {
    Eigen::Vector3d fruit_top = Eigen::Vector3d::Zero();
    std::vector<Eigen::Vector3d> voxel_centers;
    double voxel_size = 0;
  };
  std::vector<FoundCluster> clusters;
  // Per target, the cloud's points inside its fruit (fruitPointsInView;
  // empty when the cloud was not at hand): a fruit with hardly any is
  // outside the image or hidden, where a fruit-first method cannot start.
  std::vector<int> target_fruit_points;
  // Per target, the share of its peduncle's window the cloud shows
  // (peduncleWindowSeen; empty when the cloud was not at hand).
  std::vector<double> target_window_seen;
  // Whether target i's peduncle is known to be hidden (seen share under kMinWindowSeen).
  bool peduncleHidden(std::size_t i) const {
    return i < target_window_seen.size() && target_window_seen[i] >= 0 && target_window_seen[i] < kMinWindowSeen;
  }
  // Whether the view is known to show target i: its peduncle seen
  // (kMinWindowSeen or more) and its fruit not out of view (a fruit with no
  // sphere counts as shown), what a fruit-first method needs to find it.
  bool inView(std::size_t i) const {
    const bool fruit = i >= target_fruit_points.size() || target_fruit_points[i] < 0 ||
                       target_fruit_points[i] >= kMinFruitPointsInView;
    return fruit && i < target_window_seen.size() && target_window_seen[i] >= kMinWindowSeen;
  }
  int detected() const;
  int count(PointOutcome outcome) const;
};

SceneScore scoreScene(const GroundTruth& gt, const std::vector<Eigen::Vector3d>& points, const MatchRules& rules = {});

struct BinTally {
  int samples = 0, detected = 0, stem_cuts = 0;
  double percent() const { return samples > 0 ? 100.0 * detected / samples : 0.0; }
};

struct EvalReport {
  std::string label;  // what was scored, e.g. "proposed (--run)" or "predictions in DIR"
  MatchRules rules;
  static constexpr std::array<const char*, 4> kBins{"short", "medium", "long", "all"};
  std::array<BinTally, 4> bins;  // in kBins order
  // Every target again by its fruit's depth along the line of sight: one
  // view resolves a 3 to 5 mm peduncle less well the farther it is.
  static constexpr std::array<const char*, 3> kDepthBands{"under 0.6 m", "0.6 to 1 m", "over 1 m"};
  static int depthBand(double depth_m) { return depth_m < 0.6 ? 0 : depth_m < 1.0 ? 1 : 2; }
  std::array<BinTally, 3> depths;  // in kDepthBands order
  // The targets of each band the view shows (SceneScore::inView).
  std::array<BinTally, 3> in_view_depths;
  bool window_seen_known = false;  // some scene had its cloud at hand
  int stem_cuts = 0, false_positives = 0, duplicates = 0, reported_points = 0;
  int stem_cuts_on_peduncle = 0;                       // stem cuts that were also inside a peduncle's window
  int gt_cuts_are_stem_cuts = 0, gt_undetectable = 0;  // targets failing the ground-truth checks
  int missing_predictions = 0;
  std::vector<SceneScore> scenes;
};

EvalReport tallyScenes(std::vector<SceneScore> scenes, const MatchRules& rules, std::string label);

// Table 1 layout plus the counts and the legend, for stdout; `all_scenes`
// lists every scene, otherwise only those with a miss, stem cut, false
// positive or missing prediction file.
std::string reportText(const EvalReport& report, bool all_scenes = false);
// Rows metric,short,medium,long,all: samples, detected, detected_pct,
// stem_cuts, then false_positives, duplicates, reported_points,
// missing_predictions, stem_cuts_on_peduncle, gt_cuts_are_stem_cuts,
// gt_undetectable, scenes (in the "all" column only).
std::string reportCsv(const EvalReport& report);
std::string reportMarkdown(const EvalReport& report);                         // Table 1, counts, legend, every scene
void writeReportCsv(const EvalReport& report, const std::string& file);       // atomic
void writeReportMarkdown(const EvalReport& report, const std::string& file);  // atomic

// --- Table 1 over several methods, as the paper prints it -------------------
// Why target `target` of a scored scene was missed, in words that group
// (numbers dropped): no prediction file, undetectable by the rules, a cut on
// the stem, a point off the peduncle, the producer's rejection reason, the
// fruit in another fruit's cluster, the fruit out of view (where
// target_fruit_points says so), or nothing reported near the fruit. "" when
// it was detected.
std::string missReason(const SceneScore& scene, int target, const MatchRules& rules = {});
struct MissGroup {
  std::string reason;
  int count = 0;
  int hidden = 0;                     // of count, targets whose peduncle is hidden (SceneScore::peduncleHidden)
  std::vector<std::string> examples;  // scene names, at most the few asked for
};
// Every miss of `report` grouped by reason, the most frequent first.
std::vector<MissGroup> missSummary(const EvalReport& report, std::size_t max_examples = 3);
// One table, a row per method (each report's label), the bins as columns;
// then stem cuts and false positives per method, the misses grouped by
// reason with a few example scenes, and the legend.
std::string table1Text(const std::vector<EvalReport>& methods, const std::string& title, std::size_t max_examples = 3);
std::string table1Markdown(const std::vector<EvalReport>& methods, const std::string& title,
                           std::size_t max_examples = 3);
// Every scene of every method, one row per target and one per reported
// point: method,scene,kind,target,bin,outcome,reason,distance_mm,x,y,z.
std::string sceneListCsv(const std::vector<EvalReport>& methods);

// A ground-truth folder: every `*.gt.json` in it (not recursive), sorted.
struct EvalScene {
  std::string name;  // stem of the scene's cloud (captureStem), else of the gt file
  std::string gt_file;
  std::string cloud_file;  // gt.cloud resolved against the gt file's folder ("" if none)
  GroundTruth gt;
};
// Throws InputError naming the folder when it is missing or holds no gt file,
// and naming the gt file when one does not load.
std::vector<EvalScene> loadEvalScenes(const std::string& gt_dir);

}  // namespace cutpoint
