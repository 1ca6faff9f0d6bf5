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
constexpr std::array<const char*, 4> kBinTitles{"Short", "Medium", "Long", "All"};
// Peduncle lengths of the bins as Table 1 prints them.
constexpr std::array<const char*, 4> kBinLengths{"11-23", "23-26", "27-42", "11-42"};

int binIndex(const std::string& bin) {
  for (int i = 0; i < 3; ++i)
    if (bin == EvalReport::kBins[i]) return i;
  return -1;
}

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}
std::string percentText(const BinTally& t) { return t.samples > 0 ? fixed(t.percent(), 1) : "-"; }

std::string legend(const MatchRules& r) {
  std::ostringstream s;
  s << "A target is detected when a reported point lies within peduncle radius + "
    << fixed(r.peduncle_margin_m * 1000, 1) << " mm of its centerline and projects between "
    << fixed(r.min_fraction * 100, 0) << " % and " << fixed(r.max_fraction * 100, 0)
    << " % of its length. Each reported point counts once: within stem radius + " << fixed(r.stem_margin_m * 1000, 1)
    << " mm of a stem axis it is a stem cut (even if it is also on a peduncle; it detects nothing);"
       " else a hit on the nearest matching peduncle (further hits on a detected target are"
       " duplicates); else a false positive. A missing prediction file counts as no points.";
  return s.str();
}

std::string pointSummary(const SceneScore& s, const PointScore& p) {
  std::ostringstream o;
  o << outcomeName(p.outcome);
  if (p.target >= 0) o << " t" << p.target << " (" << s.target_bins[p.target] << ")";
  if (p.outcome == PointOutcome::Hit || p.outcome == PointOutcome::Duplicate)
    o << " " << fixed(p.distance_m * 1000, 1) << " mm, " << fixed(p.fraction * 100, 0) << " %";
  else if (p.outcome == PointOutcome::StemCut) {
    o << " " << fixed(p.distance_m * 1000, 1) << " mm from the axis";
    if (p.peduncle_target >= 0) o << ", also on t" << p.peduncle_target << "'s peduncle";
  }
  return o.str();
}

bool notable(const SceneScore& s) {
  return s.prediction_missing || s.detected() < static_cast<int>(s.target_detected.size()) ||
         s.count(PointOutcome::StemCut) > 0 || s.count(PointOutcome::FalsePositive) > 0;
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
      for (BinTally* t : {b >= 0 ? &r.bins[b] : nullptr, &all, depth}) {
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
    for (std::size_t i = 0; i < s.target_bins.size(); ++i) {
      if (i < s.target_gt_cut_is_stem_cut.size() && s.target_gt_cut_is_stem_cut[i]) ++r.gt_cuts_are_stem_cuts;
      if (i < s.target_undetectable.size() && s.target_undetectable[i]) ++r.gt_undetectable;
    }
  }
  r.scenes = std::move(scenes);
  return r;
}

std::string reportText(const EvalReport& r, bool all_scenes) {
  std::ostringstream o;
  char line[256];
  auto row = [&](const char* title, auto cell) {
    std::snprintf(line, sizeof line, "%-26s", title);
    o << line;
    for (int b = 0; b < 4; ++b) {
      std::snprintf(line, sizeof line, "%9s", cell(b).c_str());
      o << line;
    }
    o << "\n";
  };
  o << "Table 1: " << r.label << ", " << r.scenes.size() << " scenes\n";
  row("", [&](int b) { return std::string(kBinTitles[b]); });
  row("Length of peduncles [mm]", [&](int b) { return std::string(kBinLengths[b]); });
  row("Number of samples", [&](int b) { return std::to_string(r.bins[b].samples); });
  row("Detected", [&](int b) { return std::to_string(r.bins[b].detected); });
  row("Detected [%]", [&](int b) { return percentText(r.bins[b]); });
  row("Stem cuts", [&](int b) { return std::to_string(r.bins[b].stem_cuts); });
  o << "Stem cuts: " << r.stem_cuts << "   False positives: " << r.false_positives
    << "   Duplicate hits: " << r.duplicates << "   Reported points: " << r.reported_points
    << "   Missing prediction files: " << r.missing_predictions << "\n";
  o << "Stem cuts also inside a peduncle's window: " << r.stem_cuts_on_peduncle
    << "   Ground truth: cutting points that are stem cuts: " << r.gt_cuts_are_stem_cuts
    << ", undetectable targets: " << r.gt_undetectable << "\n";
  o << "Legend: " << legend(r.rules) << "\n";
  bool header = false;
  for (const SceneScore& s : r.scenes) {
    if (!all_scenes && !notable(s)) continue;
    if (!header) o << (all_scenes ? "Scenes:\n" : "Scenes with a miss, stem cut, false positive or missing file:\n");
    header = true;
    o << "  " << s.name << ": " << s.detected() << "/" << s.target_detected.size() << " detected";
    if (s.prediction_missing) o << ", no prediction file " << s.prediction_file;
    for (const PointScore& p : s.points) o << "; " << pointSummary(s, p);
    o << "\n";
    for (const std::string& note : s.notes) o << "      " << note << "\n";
  }
  return o.str();
}

std::string reportCsv(const EvalReport& r) {
  std::ostringstream o;
  o << "metric,short,medium,long,all\n";
  auto perBin = [&](const char* name, auto value) {
    o << name;
    for (int b = 0; b < 4; ++b) o << "," << value(r.bins[b]);
    o << "\n";
  };
  perBin("samples", [](const BinTally& t) { return std::to_string(t.samples); });
  perBin("detected", [](const BinTally& t) { return std::to_string(t.detected); });
  perBin("detected_pct", [](const BinTally& t) { return t.samples > 0 ? fixed(t.percent(), 2) : std::string(); });
  perBin("stem_cuts", [](const BinTally& t) { return std::to_string(t.stem_cuts); });
  auto total = [&](const char* name, long v) { o << name << ",,,," << v << "\n"; };
  total("false_positives", r.false_positives);
  total("duplicates", r.duplicates);
  total("reported_points", r.reported_points);
  total("missing_predictions", r.missing_predictions);
  total("stem_cuts_on_peduncle", r.stem_cuts_on_peduncle);
  total("gt_cuts_are_stem_cuts", r.gt_cuts_are_stem_cuts);
  total("gt_undetectable", r.gt_undetectable);
  total("scenes", static_cast<long>(r.scenes.size()));
  return o.str();
}

std::string reportMarkdown(const EvalReport& r) {
  std::ostringstream o;
  o << "# Table 1: " << r.label << "\n\n";
  o << "| | Short | Medium | Long | All |\n|---|---:|---:|---:|---:|\n";
  auto row = [&](const char* title, auto cell) {
    o << "| " << title;
    for (int b = 0; b < 4; ++b) o << " | " << cell(b);
    o << " |\n";
  };
  row("Length of peduncles [mm]", [&](int b) { return std::string(kBinLengths[b]); });
  row("Number of samples", [&](int b) { return std::to_string(r.bins[b].samples); });
  row("Detected", [&](int b) { return std::to_string(r.bins[b].detected); });
  row("Detected [%]", [&](int b) { return percentText(r.bins[b]); });
  row("Stem cuts", [&](int b) { return std::to_string(r.bins[b].stem_cuts); });
  o << "\n- Scenes: " << r.scenes.size() << "\n- Stem cuts: " << r.stem_cuts
    << "\n- False positives: " << r.false_positives << "\n- Duplicate hits: " << r.duplicates
    << "\n- Reported points: " << r.reported_points << "\n- Missing prediction files: " << r.missing_predictions
    << "\n- Stem cuts also inside a peduncle's window: " << r.stem_cuts_on_peduncle
    << "\n- Ground-truth cutting points that are stem cuts: " << r.gt_cuts_are_stem_cuts
    << "\n- Undetectable targets (no window point clear of the stems): " << r.gt_undetectable << "\n\n"
    << legend(r.rules) << "\n\n";
  o << "| Scene | Targets | Detected | Stem cuts | False positives | Points |\n"
       "|---|---:|---:|---:|---:|---|\n";
  for (const SceneScore& s : r.scenes) {
    o << "| " << s.name << " | " << s.target_detected.size() << " | " << s.detected() << " | "
      << s.count(PointOutcome::StemCut) << " | " << s.count(PointOutcome::FalsePositive) << " | ";
    if (s.prediction_missing) o << "no prediction file";
    for (std::size_t i = 0; i < s.points.size(); ++i) o << (i ? "; " : "") << pointSummary(s, s.points[i]);
    for (const std::string& note : s.notes) o << "<br>" << note;
    o << " |\n";
  }
  return o.str();
}

void writeReportCsv(const EvalReport& r, const std::string& file) { writeFileAtomic(file, reportCsv(r)); }
void writeReportMarkdown(const EvalReport& r, const std::string& file) { writeFileAtomic(file, reportMarkdown(r)); }

namespace {

// "no node ... statistics (lowest D = 12.31)" and "... (lowest D = 9.80)"
// are one reason: a trailing parenthesis holding a number is dropped.
std::string withoutNumbers(std::string reason) {
  const std::size_t open = reason.rfind(" (");
  if (open != std::string::npos && !reason.empty() && reason.back() == ')' &&
      reason.find_first_of("0123456789", open) != std::string::npos)
    reason.erase(open);
  return reason;
}

// The detector gives one reason per search direction ("vertical: X;
// horizontal+: X; horizontal-: Y"): each said once, numbers dropped, in one
// order, so the same failure in every direction reads as that failure.
std::string groupableReason(const std::string& reason) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (;;) {
    const std::size_t end = reason.find("; ", start);
    std::string part = reason.substr(start, end == std::string::npos ? std::string::npos : end - start);
    for (const char* direction : {"vertical: ", "horizontal+: ", "horizontal-: "})
      if (part.rfind(direction, 0) == 0) part.erase(0, std::strlen(direction));
    part = withoutNumbers(part);
    if (std::find(parts.begin(), parts.end(), part) == parts.end()) parts.push_back(part);
    if (end == std::string::npos) break;
    start = end + 2;
  }
  std::sort(parts.begin(), parts.end());  // "A; B" and "B; A" are one group
  std::string joined;
  for (const std::string& part : parts) joined += (joined.empty() ? "" : "; ") + part;
  return joined;
}

std::string cell(const BinTally& t) {
  if (t.samples == 0) return "-";
  return std::to_string(t.detected) + " (" + fixed(t.percent(), 1) + "%)";
}

std::string plural(int n, const char* one, const char* many) { return std::to_string(n) + " " + (n == 1 ? one : many); }

std::string countsLine(const EvalReport& r) {
  std::string line = plural(r.stem_cuts, "stem cut", "stem cuts") + ", " +
                     plural(r.false_positives, "false positive", "false positives") + ", " +
                     plural(r.duplicates, "duplicate hit", "duplicate hits") + " of " +
                     plural(r.reported_points, "reported point", "reported points");
  if (r.missing_predictions > 0)
    line += "; " + plural(r.missing_predictions, "scene", "scenes") + " without a prediction file";
  return line;
}

int targetCount(const EvalReport& r) { return r.bins[3].samples; }

// The cluster holding target i's fruit: the one with the most voxel centres
// inside the fruit's sphere grown by half a voxel (the visible surface's
// voxels straddle it), at least kMinFruitVoxels of them; null if none.
constexpr int kMinFruitVoxels = 2;
const SceneScore::FoundCluster* clusterHolding(const SceneScore& s, int i) {
  if (i >= static_cast<int>(s.target_fruit_radii.size()) || s.target_fruit_radii[i] <= 0) return nullptr;
  const Eigen::Vector3d& center = s.target_fruit_centers[i];
  const SceneScore::FoundCluster* best = nullptr;
  int best_count = kMinFruitVoxels - 1;
  for (const SceneScore::FoundCluster& c : s.clusters) {
    const double reach = s.target_fruit_radii[i] + 0.5 * c.voxel_size;
    int inside = 0;
    for (const Eigen::Vector3d& v : c.voxel_centers) inside += (v - center).norm() <= reach;
    if (inside > best_count) {
      best_count = inside;
      best = &c;
    }
  }
  return best;
}

}  // namespace

std::vector<int> fruitPointsInView(const GroundTruth& gt, const std::vector<Eigen::Vector3f>& points) {
  std::vector<int> counts;
  for (const GroundTruthTarget& t : gt.targets) {
    if (t.fruit_radius_m <= 0 || t.fruit_center.isZero()) {
      counts.push_back(-1);
      continue;
    }
    const Eigen::Vector3f center = t.fruit_center.cast<float>();
    const float reach = static_cast<float>(t.fruit_radius_m);
    int inside = 0;
    for (const Eigen::Vector3f& p : points) inside += (p - center).squaredNorm() <= reach * reach;  // NaN: false
    counts.push_back(inside);
  }
  return counts;
}

std::string missReason(const SceneScore& s, int i, const MatchRules& rules) {
  if (i < 0 || i >= static_cast<int>(s.target_detected.size()) || s.target_detected[i]) return "";
  if (s.prediction_missing) return "no prediction file";
  if (i < static_cast<int>(s.target_undetectable.size()) && s.target_undetectable[i])
    return "undetectable by the rules (no point of the window is clear of the stem)";
  for (const PointScore& p : s.points)
    if (p.outcome == PointOutcome::StemCut && (p.target == i || p.peduncle_target == i)) return "cut on the stem";
  const bool have_top = i < static_cast<int>(s.target_fruit_tops.size());
  if (have_top) {
    const Eigen::Vector3d& top = s.target_fruit_tops[i];
    for (const PointScore& p : s.points)
      if (p.outcome == PointOutcome::FalsePositive && (p.point - top).norm() <= rules.stray_point_radius_m)
        return "cutting point off the peduncle (outside the tolerance)";
    const SceneScore::Rejection* nearest = nullptr;
    double best = rules.rejected_fruit_radius_m;
    for (const SceneScore::Rejection& r : s.rejections) {
      const double d = (r.fruit_top - top).norm();
      if (d <= best) {
        best = d;
        nearest = &r;
      }
    }
    if (nearest) return "rejected: " + groupableReason(nearest->reason);
    if (const SceneScore::FoundCluster* holder = clusterHolding(s, i);
        holder && (holder->fruit_top - top).norm() > rules.rejected_fruit_radius_m)
      return "its fruit is in a cluster whose top is another fruit's (two trusses in one cluster)";
  }
  if (i < static_cast<int>(s.target_fruit_points.size()) && s.target_fruit_points[i] >= 0 &&
      s.target_fruit_points[i] < kMinFruitPointsInView)
    return "its fruit is out of view: hardly a point of the cloud inside it (outside the image or hidden)";
  return "nothing reported at this fruit (no tomato cluster found there)";
}

std::vector<MissGroup> missSummary(const EvalReport& r, std::size_t max_examples) {
  std::vector<MissGroup> groups;
  for (const SceneScore& s : r.scenes) {
    for (int i = 0; i < static_cast<int>(s.target_detected.size()); ++i) {
      const std::string reason = missReason(s, i, r.rules);
      if (reason.empty()) continue;
      auto g = std::find_if(groups.begin(), groups.end(), [&](const MissGroup& m) { return m.reason == reason; });
      if (g == groups.end()) g = groups.insert(groups.end(), MissGroup{reason, 0, {}});
      ++g->count;
      if (g->examples.size() < max_examples &&
          std::find(g->examples.begin(), g->examples.end(), s.name) == g->examples.end())
        g->examples.push_back(s.name);
    }
  }
  std::stable_sort(groups.begin(), groups.end(),
                   [](const MissGroup& a, const MissGroup& b) { return a.count > b.count; });
  return groups;
}

std::string table1Text(const std::vector<EvalReport>& methods, const std::string& title, std::size_t max_examples) {
  std::ostringstream o;
  if (methods.empty()) return "";
  char line[256];
  auto row = [&](const std::string& head, auto value) {
    std::snprintf(line, sizeof line, "%-28s", head.c_str());
    o << line;
    for (int b = 0; b < 4; ++b) {
      std::snprintf(line, sizeof line, "%14s", value(b).c_str());
      o << line;
    }
    o << "\n";
  };
  const EvalReport& first = methods.front();
  o << "Table 1: " << title << "\n";
  row("", [&](int b) { return std::string(kBinTitles[b]); });
  row("Length of peduncles [mm]", [&](int b) { return std::string(kBinLengths[b]); });
  row("Number of samples", [&](int b) { return std::to_string(first.bins[b].samples); });
  for (const EvalReport& m : methods) row("Detected: " + m.label, [&](int b) { return cell(m.bins[b]); });
  for (const EvalReport& m : methods)
    row("Stem cuts: " + m.label, [&](int b) { return std::to_string(m.bins[b].stem_cuts); });
  o << "\n";
  auto depthRow = [&](const std::string& head, auto value) {
    std::snprintf(line, sizeof line, "%-28s", head.c_str());
    o << line;
    for (std::size_t b = 0; b < EvalReport::kDepthBands.size(); ++b) {
      std::snprintf(line, sizeof line, "%14s", value(b).c_str());
      o << line;
    }
    o << "\n";
  };
  depthRow("Fruit depth", [&](std::size_t b) { return std::string(EvalReport::kDepthBands[b]); });
  depthRow("Targets at that depth", [&](std::size_t b) { return std::to_string(first.depths[b].samples); });
  for (const EvalReport& m : methods)
    depthRow("Detected: " + m.label, [&](std::size_t b) { return cell(m.depths[b]); });
  o << "\n";
  for (const EvalReport& m : methods) o << m.label << ": " << countsLine(m) << "\n";
  if (first.gt_cuts_are_stem_cuts > 0 || first.gt_undetectable > 0)
    o << "Ground truth: " << plural(first.gt_cuts_are_stem_cuts, "cutting point is a", "cutting points are")
      << " stem cut, " << plural(first.gt_undetectable, "target is", "targets are") << " undetectable by the rules\n";
  for (const EvalReport& m : methods) {
    const std::vector<MissGroup> groups = missSummary(m, max_examples);
    int misses = 0;
    for (const MissGroup& g : groups) misses += g.count;
    o << "\nMisses of " << m.label << ": " << misses << " of " << targetCount(m) << " targets\n";
    for (const MissGroup& g : groups) {
      std::snprintf(line, sizeof line, "  %4d  ", g.count);
      o << line << g.reason << "  (e.g. ";
      for (std::size_t k = 0; k < g.examples.size(); ++k) o << (k ? ", " : "") << g.examples[k];
      o << ")\n";
    }
  }
  o << "\nLegend: " << legend(first.rules) << "\n";
  return o.str();
}

std::string table1Markdown(const std::vector<EvalReport>& methods, const std::string& title, std::size_t max_examples) {
  std::ostringstream o;
  if (methods.empty()) return "";
  const EvalReport& first = methods.front();
  o << "# Table 1: " << title << "\n\n";
  o << "| | Short | Medium | Long | All |\n|---|---:|---:|---:|---:|\n";
  auto row = [&](const std::string& head, auto value) {
    o << "| " << head;
    for (int b = 0; b < 4; ++b) o << " | " << value(b);
    o << " |\n";
  };
  row("Length of peduncles [mm]", [&](int b) { return std::string(kBinLengths[b]); });
  row("Number of samples", [&](int b) { return std::to_string(first.bins[b].samples); });
  for (const EvalReport& m : methods) row("Detected: " + m.label, [&](int b) { return cell(m.bins[b]); });
  for (const EvalReport& m : methods)
    row("Stem cuts: " + m.label, [&](int b) { return std::to_string(m.bins[b].stem_cuts); });
  o << "\n| Fruit depth";
  for (const char* band : EvalReport::kDepthBands) o << " | " << band;
  o << " |\n|---|---:|---:|---:|\n| Targets at that depth";
  for (const BinTally& t : first.depths) o << " | " << t.samples;
  o << " |\n";
  for (const EvalReport& m : methods) {
    o << "| Detected: " << m.label;
    for (const BinTally& t : m.depths) o << " | " << cell(t);
    o << " |\n";
  }
  o << "\n";
  for (const EvalReport& m : methods) o << "- " << m.label << ": " << countsLine(m) << "\n";
  for (const EvalReport& m : methods) {
    o << "\n## Misses of " << m.label << "\n\n| Targets | Reason | Examples |\n|---:|---|---|\n";
    for (const MissGroup& g : missSummary(m, max_examples)) {
      o << "| " << g.count << " | " << g.reason << " | ";
      for (std::size_t k = 0; k < g.examples.size(); ++k) o << (k ? ", " : "") << g.examples[k];
      o << " |\n";
    }
  }
  o << "\n" << legend(first.rules) << "\n";
  return o.str();
}

std::string sceneListCsv(const std::vector<EvalReport>& methods) {
  auto field = [](const std::string& v) {
    if (v.find_first_of(",\"\n") == std::string::npos) return v;
    std::string q = "\"";
    for (char c : v) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
  };
  std::ostringstream o;
  o << "method,scene,kind,target,bin,outcome,reason,distance_mm,x,y,z\n";
  for (const EvalReport& m : methods) {
    for (const SceneScore& s : m.scenes) {
      for (int i = 0; i < static_cast<int>(s.target_detected.size()); ++i)
        o << field(m.label) << "," << field(s.name) << ",target," << i << "," << field(s.target_bins[i]) << ","
          << (s.target_detected[i] ? "detected" : "missed") << "," << field(missReason(s, i, m.rules)) << ",,,,\n";
      for (const PointScore& p : s.points) {
        o << field(m.label) << "," << field(s.name) << ",point,";
        if (p.target >= 0)
          o << p.target << "," << field(s.target_bins[p.target]);
        else
          o << ",";
        o << "," << outcomeName(p.outcome) << ",,";
        if (p.outcome != PointOutcome::FalsePositive) o << fixed(p.distance_m * 1000, 2);
        o << "," << fixed(p.point.x(), 5) << "," << fixed(p.point.y(), 5) << "," << fixed(p.point.z(), 5) << "\n";
      }
    }
  }
  return o.str();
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
