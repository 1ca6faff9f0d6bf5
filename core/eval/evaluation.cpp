// Scoring reported cutting points against the ground truth (SPEC.md "When a
// detection counts") and tallying them by bin and depth band; the reports
// are eval_report.cpp.
#include "cutpoint/eval/evaluation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cutpoint/io/atomic_file.h"
#include "cutpoint/io/cloud_io.h"
#include "cutpoint/io/errors.h"
#include "cutpoint/io/json_file.h"
#include "cutpoint/labels/annotation.h"

namespace cutpoint {
using nlohmann::json;
namespace fs = std::filesystem;

namespace {
constexpr const char* kGtSuffix = ".gt.json";

int binIndex(const std::string& bin) {
  for (int i = 0; i < 3; ++i)
    if (bin == EvalReport::kBins[i]) return i;
  return -1;
}

}  // namespace

PolylineProjection projectOntoPolyline(const std::vector<Eigen::Vector3d>& line, const Eigen::Vector3d& p) {
  PolylineProjection best;
  best.distance = std::numeric_limits<double>::infinity();
  double arc = 0;
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const Eigen::Vector3d a = line[i], ab = line[i + 1] - line[i];
    const double len = ab.norm();
    const double t = len > 0 ? std::clamp((p - a).dot(ab) / (len * len), 0.0, 1.0) : 0.0;
    const double d = (a + t * ab - p).norm();
    if (d < best.distance) {
      best.distance = d;
      best.arc = arc + t * len;
    }
    arc += len;
  }
  if (line.size() == 1) best = {(line[0] - p).norm(), 0, 0};
  best.length = arc;
  return best;
}

double distanceToSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& p) {
  return projectOntoPolyline({a, b}, p).distance;
}

std::vector<Eigen::Vector3d> loadPredictedPoints(const std::string& file) {
  nlohmann::json j = readJsonObject(file, "a detection file");
  auto targets = j.find("targets");
  if (targets == j.end() || !targets->is_array()) throw InputError(file, "missing array 'targets'");
  std::vector<Eigen::Vector3d> points;
  for (const json& t : *targets) {
    const std::string what = "target " + std::to_string(points.size()) + ": ";
    if (!t.is_object()) throw InputError(file, what + "must be an object");
    auto cp = t.find("cutting_point");
    if (cp == t.end() || !cp->is_array() || cp->size() != 3)
      throw InputError(file, what + "'cutting_point' must be [x, y, z]");
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) {
      if (!(*cp)[i].is_number()) throw InputError(file, what + "'cutting_point' must be [x, y, z]");
      v[i] = (*cp)[i].get<double>();
    }
    if (!v.allFinite()) throw InputError(file, what + "'cutting_point' is not finite");
    points.push_back(v);
  }
  return points;
}

const char* outcomeName(PointOutcome outcome) {
  switch (outcome) {
    case PointOutcome::Hit:
      return "hit";
    case PointOutcome::Duplicate:
      return "duplicate";
    case PointOutcome::StemCut:
      return "stem cut";
    case PointOutcome::FalsePositive:
      return "false positive";
  }
  return "?";
}

int SceneScore::detected() const {
  return static_cast<int>(std::count(target_detected.begin(), target_detected.end(), true));
}
int SceneScore::count(PointOutcome outcome) const {
  return static_cast<int>(
      std::count_if(points.begin(), points.end(), [&](const PointScore& p) { return p.outcome == outcome; }));
}

namespace {

// The target whose stem tolerance `p` is deepest inside, or -1; `distance`
// gets the distance to that stem axis.
int stemCutOwner(const GroundTruth& gt, const Eigen::Vector3d& p, const MatchRules& rules, double* distance) {
  int owner = -1;
  double best_excess = 0;
  for (int i = 0; i < static_cast<int>(gt.targets.size()); ++i) {
    const auto& t = gt.targets[i];
    if (t.stem_radius_m <= 0 && t.stem_axis.first == t.stem_axis.second) continue;  // no stem given
    const double d = distanceToSegment(t.stem_axis.first, t.stem_axis.second, p);
    const double excess = d - (t.stem_radius_m + rules.stem_margin_m);
    if (excess <= 0 && (owner < 0 || excess < best_excess)) {
      owner = i;
      best_excess = excess;
      if (distance) *distance = d;
    }
  }
  return owner;
}

// The target whose centerline `p` matches (nearest first), or -1.
int peduncleMatch(const GroundTruth& gt, const Eigen::Vector3d& p, const MatchRules& rules, double* distance,
                  double* fraction) {
  int match = -1;
  for (int i = 0; i < static_cast<int>(gt.targets.size()); ++i) {
    const auto& t = gt.targets[i];
    const PolylineProjection proj = projectOntoPolyline(t.peduncle_centerline, p);
    const double f = proj.fraction();
    if (proj.distance > t.peduncle_radius_m + rules.peduncle_margin_m) continue;
    if (f < rules.min_fraction || f > rules.max_fraction) continue;
    if (match < 0 || proj.distance < *distance) {
      match = i;
      *distance = proj.distance;
      *fraction = f;
    }
  }
  return match;
}

}  // namespace

SceneScore scoreScene(const GroundTruth& gt, const std::vector<Eigen::Vector3d>& points, const MatchRules& rules) {
  SceneScore s;
  const int n = static_cast<int>(gt.targets.size());
  s.target_detected.assign(n, false);
  for (const auto& t : gt.targets) {
    s.target_bins.push_back(t.bin);
    s.target_gt_cut_is_stem_cut.push_back(stemCutOwner(gt, t.cutting_point, rules, nullptr) >= 0);
    const double length = polylineLength(t.peduncle_centerline);
    bool clear = false;
    double arc = 0;
    for (std::size_t k = 0; k < t.peduncle_centerline.size() && !clear; ++k) {
      if (k > 0) arc += (t.peduncle_centerline[k] - t.peduncle_centerline[k - 1]).norm();
      const double f = length > 0 ? arc / length : 0;
      clear = f >= rules.min_fraction && f <= rules.max_fraction &&
              stemCutOwner(gt, t.peduncle_centerline[k], rules, nullptr) < 0;
    }
    s.target_undetectable.push_back(!clear);
    s.target_fruit_tops.push_back(!t.fruit_top.isZero()      ? t.fruit_top
                                  : !t.fruit_center.isZero() ? t.fruit_center
                                                             : t.peduncle_centerline.front());
    s.target_depths.push_back(!t.fruit_center.isZero() ? t.fruit_center.z() : s.target_fruit_tops.back().z());
    s.target_fruit_centers.push_back(t.fruit_center);
    s.target_fruit_radii.push_back(t.fruit_radius_m);
  }
  for (const Eigen::Vector3d& p : points) {
    PointScore ps;
    ps.point = p;
    double distance = 0, fraction = 0;
    const int match = peduncleMatch(gt, p, rules, &distance, &fraction);
    // Rule 1: a stem cut wins over everything.
    if (const int owner = stemCutOwner(gt, p, rules, &ps.distance_m); owner >= 0) {
      ps.outcome = PointOutcome::StemCut;
      ps.target = owner;
      ps.peduncle_target = match;
    } else if (match >= 0) {  // rule 2
      ps.outcome = s.target_detected[match] ? PointOutcome::Duplicate : PointOutcome::Hit;
      ps.target = match;
      ps.distance_m = distance;
      ps.fraction = fraction;
      s.target_detected[match] = true;
    }
    s.points.push_back(ps);
  }
  return s;
}

EvalReport tallyScenes(std::vector<SceneScore> scenes, const MatchRules& rules, std::string label) {
  EvalReport r;
  r.label = std::move(label);
  r.rules = rules;
  BinTally& all = r.bins[3];
  for (const SceneScore& s : scenes) {
    for (std::size_t i = 0; i < s.target_bins.size(); ++i) {
      const int b = binIndex(s.target_bins[i]);
      BinTally* depth = i < s.target_depths.size() ? &r.depths[EvalReport::depthBand(s.target_depths[i])] : nullptr;
      BinTally* shown = depth && s.inView(i) ? &r.in_view_depths[EvalReport::depthBand(s.target_depths[i])] : nullptr;
      for (BinTally* t : {b >= 0 ? &r.bins[b] : nullptr, &all, depth, shown}) {
        if (!t) continue;
        ++t->samples;
        if (s.target_detected[i]) ++t->detected;
      }
    }
    for (const PointScore& p : s.points) {
      ++r.reported_points;
      if (p.outcome == PointOutcome::StemCut) {
        ++r.stem_cuts;
        ++all.stem_cuts;
        if (const int b = binIndex(s.target_bins[p.target]); b >= 0) ++r.bins[b].stem_cuts;
        if (p.peduncle_target >= 0) ++r.stem_cuts_on_peduncle;
      }
      if (p.outcome == PointOutcome::FalsePositive) ++r.false_positives;
      if (p.outcome == PointOutcome::Duplicate) ++r.duplicates;
    }
    if (s.prediction_missing) ++r.missing_predictions;
    if (!s.target_window_seen.empty()) r.window_seen_known = true;
    for (std::size_t i = 0; i < s.target_bins.size(); ++i) {
      if (i < s.target_gt_cut_is_stem_cut.size() && s.target_gt_cut_is_stem_cut[i]) ++r.gt_cuts_are_stem_cuts;
      if (i < s.target_undetectable.size() && s.target_undetectable[i]) ++r.gt_undetectable;
    }
  }
  r.scenes = std::move(scenes);
  return r;
}

std::vector<EvalScene> loadEvalScenes(const std::string& gt_dir) {
  std::error_code ec;
  if (!fs::is_directory(gt_dir, ec)) throw InputError(gt_dir, "not a folder");
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(gt_dir, ec)) {
    const std::string name = entry.path().filename().string();
    if ((name.size() > std::string(kGtSuffix).size() &&
         name.compare(name.size() - std::string(kGtSuffix).size(), std::string::npos, kGtSuffix) == 0) ||
        isLabelsFile(entry.path().string()))
      files.push_back(entry.path().string());
  }
  if (ec) throw InputError(gt_dir, "cannot list the folder: " + ec.message());
  if (files.empty()) throw InputError(gt_dir, "holds no *.gt.json ground-truth file (nor *.labels.json)");
  std::sort(files.begin(), files.end());
  std::vector<EvalScene> scenes;
  for (const std::string& f : files) {
    EvalScene s;
    s.gt_file = f;
    const bool from_labels = isLabelsFile(f);
    // Labels (a labelling session's file, its capture possibly elsewhere) count as ground truth.
    s.gt = from_labels ? loadGroundTruthOrLabels(f) : loadGroundTruth(f);
    const std::string base = fs::path(f).filename().string();
    const std::string suffix = from_labels ? ".labels.json" : kGtSuffix;
    s.name = base.substr(0, base.size() - suffix.size());
    if (!s.gt.cloud.empty()) {
      s.cloud_file = (fs::path(f).parent_path() / s.gt.cloud).string();
      if (!from_labels) s.name = captureStem(s.gt.cloud);
    }
    scenes.push_back(std::move(s));
  }
  return scenes;
}

}  // namespace cutpoint
