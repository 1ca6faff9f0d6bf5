// Why a target was missed, in words that group (missReason), and the misses
// grouped by it (missSummary); the reports that print them are
// eval_report.cpp.
#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

#include "cutpoint/eval/evaluation.h"

namespace cutpoint {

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
      if (g == groups.end()) g = groups.insert(groups.end(), MissGroup{reason, 0, 0, {}});
      ++g->count;
      g->hidden += s.peduncleHidden(static_cast<std::size_t>(i));
      if (g->examples.size() < max_examples &&
          std::find(g->examples.begin(), g->examples.end(), s.name) == g->examples.end())
        g->examples.push_back(s.name);
    }
  }
  std::stable_sort(groups.begin(), groups.end(),
                   [](const MissGroup& a, const MissGroup& b) { return a.count > b.count; });
  return groups;
}

}  // namespace cutpoint
