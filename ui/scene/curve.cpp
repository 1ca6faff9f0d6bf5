#include "cutpoint/scene/curve.h"

#include <stdexcept>

#include "cutpoint/pipeline/trace.h"

namespace cutpoint::scene {

namespace {
constexpr double kMm = 1000.0;

int chosenOrFirstDirection(const TargetTrace& t) {
  if (t.chosen_direction >= 0 && t.chosen_direction < static_cast<int>(t.directions.size())) return t.chosen_direction;
  for (int d = 0; d < static_cast<int>(t.directions.size()); ++d)
    if (!t.directions[d].paths.paths.empty()) return d;
  return t.directions.empty() ? -1 : 0;
}
}  // namespace

CurveData curveFor(const Trace& trace, int target, int direction) {
  if (target < 0 || target >= static_cast<int>(trace.targets.size()))
    throw std::out_of_range("no target " + std::to_string(target));
  const TargetTrace& t = trace.targets[target];
  if (direction < 0) direction = chosenOrFirstDirection(t);
  if (direction < 0 || direction >= static_cast<int>(t.directions.size()))
    throw std::out_of_range("target " + std::to_string(target) + " has no direction " + std::to_string(direction));
  const DirectionTrace& d = t.directions[direction];
  CurveData c;
  c.target = target;
  c.direction = direction;
  c.direction_name = d.name;
  c.mu_w_mm = trace.stats.mu_w * kMm;
  c.sigma_w_mm = trace.stats.sigma_w * kMm;
  c.mu_d_mm = trace.stats.mu_d * kMm;
  c.sigma_d_mm = trace.stats.sigma_d * kMm;
  c.max_mahalanobis = trace.config.peduncle_max_mahalanobis;
  c.accepted = d.choice.accepted;
  c.reason = d.choice.reason;

  const auto& paths = d.paths.paths;
  c.path = d.choice.path >= 0 && d.choice.path < static_cast<int>(paths.size()) ? d.choice.path
           : paths.empty()                                                      ? -1
                                                                                : 0;
  if (c.path < 0) return c;
  const bool on_choice_path = c.path == d.choice.path;
  for (int n : paths[c.path]) {
    if (n < 0 || n >= static_cast<int>(d.graph.nodes.size())) continue;
    const SliceNode& node = d.graph.nodes[n];
    c.nodes.push_back(n);
    c.slices.push_back(node.slice);
    c.mahalanobis.push_back(node.mahalanobis);
    c.width_mm.push_back(node.width * kMm);
    c.distance_mm.push_back(node.distance * kMm);
  }
  if (on_choice_path) {
    for (int m : d.choice.local_minima)
      if (m >= 0 && m < static_cast<int>(c.nodes.size())) c.local_minima.push_back(m);
    const int n = static_cast<int>(c.nodes.size());
    if (d.choice.segment_begin >= 0 && d.choice.segment_end < n && d.choice.segment_begin <= d.choice.segment_end) {
      c.segment_begin = d.choice.segment_begin;
      c.segment_end = d.choice.segment_end;
    }
    if (d.choice.position >= 0 && d.choice.position < static_cast<int>(c.nodes.size())) c.chosen = d.choice.position;
  }
  return c;
}

std::vector<CurveData> curvesFor(const Trace& trace, int target) {
  if (target < 0 || target >= static_cast<int>(trace.targets.size()))
    throw std::out_of_range("no target " + std::to_string(target));
  std::vector<CurveData> out;
  for (int d = 0; d < static_cast<int>(trace.targets[target].directions.size()); ++d)
    out.push_back(curveFor(trace, target, d));
  return out;
}

int defaultCurveTarget(const Trace& trace) {
  for (int t = 0; t < static_cast<int>(trace.targets.size()); ++t)
    if (trace.targets[t].accepted) return t;
  for (int t = 0; t < static_cast<int>(trace.targets.size()); ++t)
    for (const auto& d : trace.targets[t].directions)
      if (!d.paths.paths.empty()) return t;
  return -1;
}

}  // namespace cutpoint::scene
