#include "cutpoint/pipeline/far_cut_depth.h"

#include <cmath>

namespace cutpoint {

Eigen::Vector3f cutOnFreePartAxis(const DirectionTrace& traced, const PeduncleStats& stats) {
  const Eigen::Vector3f& cut = traced.cutting_point;
  const auto& nodes = traced.graph.nodes;
  const int begin = traced.choice.segment_begin, end = traced.choice.segment_end;
  if (begin < 0 || end < begin || end >= static_cast<int>(nodes.size()) || cut.norm() <= 0.f) return cut;
  double range = 0.0, weight = 0.0;
  for (int k = begin; k <= end; ++k) {
    const double w = static_cast<double>(nodes[k].voxels.size());
    range += w * nodes[k].center.norm();
    weight += w;
  }
  if (weight <= 0.0) return cut;
  const double quarter_pi = std::atan(1.0);
  const double axis_behind_face = quarter_pi * 0.5 * stats.mu_w;
  return cut.normalized() * static_cast<float>(range / weight + axis_behind_face);
}

Eigen::Vector3f nearCutOnAxis(const DirectionTrace& traced, const StemModel& stem, const PeduncleStats& stats,
                              float stem_clearance) {
  const Eigen::Vector3f& cut = traced.cutting_point;
  const Eigen::Vector3f moved = cutOnFreePartAxis(traced, stats);
  const bool back = moved.norm() > cut.norm();
  const bool clear = !stem.found || stem.surfaceDistance(moved) >= stem_clearance;
  return back && clear ? moved : cut;
}

}  // namespace cutpoint
