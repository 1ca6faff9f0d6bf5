#include "cutpoint/pipeline/peduncle_chain.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "cutpoint/pipeline/cut_selection.h"
#include "cutpoint/pipeline/geometry.h"
#include "cutpoint/pipeline/voxel_chroma.h"

namespace cutpoint {

namespace {

// The clearance a node at `p` keeps from the fitted stem's surface: the
// configured one, grown in proportion to depth beyond
// stem_clearance_full_range up to far_from. Beyond far_from it is measured
// across the line of sight (stemClearance), where the depth noise that
// grows with range no longer enters it; grown further (6.5 mm at 0.9 m),
// it made 18 more far peduncles too short to cut clear of the stem
// (table1 seeds 1-29: 4630 detected with the cap, 4618 without, 0 stem
// cuts either way, 65 and 64 false positives).
float stemClearanceAt(const DetectorConfig& config, const Eigen::Vector3f& p) {
  float depth = p.dot(kViewAxis);
  if (config.far_from > 0.f) depth = std::min(depth, config.far_from);
  if (config.stem_clearance_full_range <= 0.f || depth <= config.stem_clearance_full_range)
    return config.min_stem_clearance;
  return config.min_stem_clearance * depth / config.stem_clearance_full_range;
}

// Whether a node keeps the clearance from the fitted stem's surface; a far
// one across the line of sight only: there depth noise can put a
// peduncle's node in front of the stem, or the stem's face in front of its
// fit, by more than the clearance (table1 seed 27: a cut 9 mm clear of the
// fit in 3D lay on the stem's silhouette, 2 mm in front of its surface).
// With `in_front` (the second try, far_front_clearance) a far node on the
// silhouette but in front of the stem is clear by depth.
bool clearOfStem(const StemModel& stem, const DetectorConfig& config, const Eigen::Vector3f& p, bool in_front) {
  const float need = stemClearanceAt(config, p);
  if (!beyondFarFrom(config, p)) return stem.surfaceDistance(p) >= need;
  if (stem.silhouetteDistance(p) >= need) return true;
  return in_front && config.far_front_clearance > 0.f && stem.length >= config.far_front_min_stem_length &&
         stem.inFrontOfAxis(p) && stem.surfaceDistance(p) >= need + config.far_front_clearance;
}

// A far node's width: its points' extent runs from the first pixel's centre
// to the last's, one pixel short of the strip they sample; at 0.9 m that
// is a third of a peduncle's width (config.h, far_width_pixels).
float pixelPitchAlong(const PixelProjection& projection, const Eigen::Vector3f& p, const Eigen::Vector3f& axis) {
  return p.z() * std::hypot(axis.x() / projection.fx, axis.y() / projection.fy);
}

Eigen::Vector3f widthAxisFor(const Eigen::Vector3f& tangent, const Eigen::Vector3f& view_axis) {
  Eigen::Vector3f w = tangent.cross(view_axis);
  if (w.norm() < 1e-6f) w = tangent.unitOrthogonal();
  return w.normalized();
}

}  // namespace

DirectionTrace emptyTracedDirection(const PeduncleTraceInput& in) {
  DirectionTrace d;
  d.name = "traced";
  d.graph.view_axis = in.view_axis;
  d.graph.thickness = in.dense->voxelSize();
  return d;
}

namespace {

DirectionTrace evaluateChainClearing(const PeduncleTraceInput& in, const StemModel& stem, const PeduncleStats& stats,
                                     const DetectorConfig& config, std::uint32_t seed,
                                     const std::vector<TraceVoxelKind>& kind, const VoxelScratch& local,
                                     const std::vector<int>& chain, const Eigen::Vector3f& stem_chromaticity,
                                     bool clear_in_front) {
  DirectionTrace d = emptyTracedDirection(in);
  const VoxelGrid& grid = *in.dense;
  const float voxel = grid.voxelSize();
  const float peduncle_max_width = static_cast<float>(stats.mu_w + config.stem_min_width_sigmas * stats.sigma_w);
  const int n = static_cast<int>(in.region.size());
  const int m = static_cast<int>(chain.size());
  std::vector<Eigen::Vector3f> at(m);
  for (int k = 0; k < m; ++k) at[k] = grid.centroid(in.region[chain[k]]);

  // Each node is a path voxel with the free voxels around it that are nearer
  // to it than to any other path voxel (a cross-section of the peduncle).
  const float reach = 0.5f * peduncle_max_width + voxel;
  std::vector<int> owner(n, -1), frontier;
  for (int k = 0; k < m; ++k) {
    owner[chain[k]] = k;
    frontier.push_back(chain[k]);
  }
  auto nearestNode = [&](const Eigen::Vector3f& p, float& best) {
    int arg = -1;
    best = std::numeric_limits<float>::infinity();
    for (int k = 0; k < m; ++k) {
      const float q = (at[k] - p).squaredNorm();
      if (q < best) best = q, arg = k;
    }
    best = std::sqrt(best);
    return arg;
  };
  while (!frontier.empty()) {
    const int i = frontier.back();
    frontier.pop_back();
    grid.forEachNeighbour(in.region[i], [&](int nb) {
      const int j = local.get(nb);
      if (j < 0 || owner[j] >= 0 || kind[j] != TraceVoxelKind::Free) return;
      float gap;
      const int k = nearestNode(grid.centroid(nb), gap);
      if (gap > reach) return;
      owner[j] = k;
      frontier.push_back(j);
    });
  }

  SliceGraph& g = d.graph;
  g.nodes.resize(m);
  g.slice_count = m;
  for (int i = 0; i < n; ++i)
    if (owner[i] >= 0) g.nodes[owner[i]].voxels.push_back(in.region[i]);
  float arc = 0.f;
  std::vector<Eigen::Vector3f> tangent(m);
  for (int k = 0; k < m; ++k) {
    SliceNode& node = g.nodes[k];
    node.slice = k;
    std::sort(node.voxels.begin(), node.voxels.end());
    // Along the path; where it doubles back on itself, along the chain's chord.
    const Eigen::Vector3f along = at[std::min(k + 2, m - 1)] - at[std::max(k - 2, 0)];
    const Eigen::Vector3f chord = at[m - 1] - at[0];
    tangent[k] = along.norm() > 1e-6f   ? along.normalized()
                 : chord.norm() > 1e-6f ? chord.normalized()
                                        : Eigen::Vector3f(in.up.normalized());
    const Eigen::Vector3f width_axis = widthAxisFor(tangent[k], in.view_axis);
    measureCenterAndWidth(grid, *in.cloud, node.voxels, width_axis, node.center, node.width);
    if (in.projection.valid && beyondFarFrom(config, node.center))
      node.width += config.far_width_pixels * pixelPitchAlong(in.projection, node.center, width_axis);
    // Across the line of sight, like the paper's d(n) here: a step across an
    // occlusion gap is mostly depth, not peduncle length.
    // A first step across an occlusion gap from a fruit voxel leaves the
    // fruit's front surface for a peduncle that starts behind it: the
    // peduncle starts there. From a free voxel at the attachment (a sepal or
    // the peduncle's base) the step is along the peduncle and counts.
    const bool bridged_off_fruit =
        k == 1 && kind[chain[0]] == TraceVoxelKind::Fruit &&
        std::abs(grid.coord(in.region[chain[1]]).z() - grid.coord(in.region[chain[0]]).z()) > 1;
    if (k > 0 && !bridged_off_fruit) {
      const Eigen::Vector3f step = at[k] - at[k - 1];
      arc += (step - step.dot(in.view_axis) * in.view_axis).norm();
    }
    node.distance = arc;
    node.height = (node.center - in.fruit_top).dot(in.up);
    node.mahalanobis = mahalanobis(stats, node.width, node.distance);
    for (int v : node.voxels) {
      g.voxels.push_back(v);
      g.voxel_slice.push_back(k);
      g.voxel_node.push_back(k);
    }
    if (k + 1 < m) g.edges.emplace_back(k, k + 1);
  }
  g.children.assign(m, {});
  g.parent_count.assign(m, 0);
  for (const auto& [a, b] : g.edges) {
    g.children[a].push_back(b);
    ++g.parent_count[b];
  }
  d.paths.paths.push_back({});
  for (int k = 0; k < m; ++k) d.paths.paths[0].push_back(k);
  d.paths.total_paths = d.paths.longest_paths = 1;
  d.paths.longest_length = m;

  // The nodes clear of the stem, and where the free part meets it: the
  // first node within min_stem_clearance after a clear one (the stem node
  // when none is). Nodes clear again after it (a trace running along the
  // stem's side, a fit a little off) are no part of the free part: counted
  // in, they made a longer free part and pulled the cut to the stem (table1
  // seed 6).
  std::vector<bool> clear(m, false);
  int meets = m - 1;
  bool clear_seen = false;
  for (int k = 1; k + 1 < m; ++k) {
    clear[k] = clearOfStem(stem, config, g.nodes[k].center, clear_in_front);
    if (!clear[k] && clear_seen) {
      meets = k;
      break;
    }
    clear_seen = clear_seen || clear[k];
  }
  // "middle": d(n) is expected at half the way from the attachment to where
  // the free part meets the stem, not at the statistics' mu_d, so the cut
  // falls mid-way between fruit and stem whatever the peduncle's length.
  const float middle = 0.5f * g.nodes[meets].distance;
  if (config.trace_cut == "middle") {
    PeduncleStats centered = stats;
    centered.mu_d = 0.5 * g.nodes[meets].distance;
    for (SliceNode& node : g.nodes) node.mahalanobis = mahalanobis(centered, node.width, node.distance);
  }
  // Roles along the chain; the cut may only fall on a thin node clear of
  // the stem (a cut at the junction wounds the plant).
  d.node_roles.assign(m, NodeRole::Other);
  d.node_roles[0] = NodeRole::Fruit;
  d.node_roles[m - 1] = NodeRole::Stem;
  std::vector<int> positions;
  std::vector<float> widths;
  for (int k = 1; k < meets; ++k) {
    if (!clear[k]) continue;
    const SliceNode& node = g.nodes[k];
    positions.push_back(k);
    widths.push_back(node.width);
    // A node at the attachment is part of the free part (its width and
    // length count) but no cut: it would cut the calyx.
    if (node.width <= peduncle_max_width && node.mahalanobis <= config.peduncle_max_mahalanobis &&
        node.distance >= config.min_fruit_clearance)
      d.node_roles[k] = NodeRole::Peduncle;
  }
  g.axis = (at[m - 1] - at[0]).norm() > 1e-6f ? Eigen::Vector3f((at[m - 1] - at[0]).normalized()) : tangent[0];
  g.width_axis = widthAxisFor(g.axis, in.view_axis);
  d.choice.path = 0;
  // A chain that leaves the fruit where it already meets the stem (its
  // attachment within trace_stem_contact of the fitted surface, where a
  // path ends) runs along the stem's side: a fruit against the stem, its
  // clear nodes the stem's flank where the fit is a little narrow (table1
  // seeds 1-23: 3 false positives fewer, no detection lost).
  if (config.trace_stem_contact > 0.f && stem.surfaceDistance(g.nodes[0].center) < config.trace_stem_contact) {
    d.choice.reason = "the fruit touches the stem where the traced path leaves it";
    return d;
  }
  // The free part runs from the attachment (node 0, where the path leaves
  // the fruit) to the last clear node before it meets the stem: a short
  // peduncle may hold a single clear node, and that node is a cut.
  if (positions.empty() || g.nodes[positions.back()].distance + voxel < config.trace_min_free_length) {
    d.choice.reason = "the traced peduncle is too short to cut clear of the stem";
    return d;
  }
  d.choice.segment_begin = positions.front();
  d.choice.segment_end = positions.back();
  // The lower median: of a free part of two nodes, the one beside the calyx
  // is widened by sepals, and the thinner one says whether a peduncle is
  // there.
  const auto lower_median = widths.begin() + static_cast<std::ptrdiff_t>((widths.size() - 1) / 2);
  std::nth_element(widths.begin(), lower_median, widths.end());
  if (*lower_median > peduncle_max_width) {
    d.choice.reason = "peduncle not visible: the way from the fruit to the stem is wider than a peduncle";
    return d;
  }
  // Centred on the middle, D(n) no longer says how far from the fruit a
  // peduncle is cut; the statistics still bound that: a middle beyond
  // mu_d + sqrt(peduncle_max_mahalanobis) sigma_d (24.8 mm for the shipped
  // ones) is a way longer than a peduncle, round a leaf or over a
  // neighbouring fruit (table1 seeds 1-12: no hit cut beyond 19.9 mm).
  if (config.trace_cut == "middle" &&
      middle - stats.mu_d > std::sqrt(config.peduncle_max_mahalanobis) * stats.sigma_d) {
    d.choice.reason = "the way from the fruit to the stem is longer than a peduncle (peduncle statistics, mu_d)";
    return d;
  }
  std::vector<double> values;
  for (int k : positions) values.push_back(g.nodes[k].mahalanobis);
  // A peduncle is a branch of the stem and has its colour; the wrong chains
  // that hold a cut run over a sepal (the calyx's darker green), a leaf's
  // edge or an unripe fruit. Rejected, the next junction is tried (table1
  // seeds 1-29: 4562 detected, 51 false positives -> 4567, 38, 0 stem cuts
  // either way; docs/method.md, "A cut of the stem's colour").
  auto stemColoured = [&](int k) {
    return config.trace_max_stem_chroma_gap <= 0.f ||
           chromaticityGap(voxelChromaticity(grid, g.nodes[k].voxels), stem_chromaticity) <=
               config.trace_max_stem_chroma_gap;
  };
  const char* const off_colour = "the cut's colour is not the stem's (a sepal, a leaf or an unripe fruit)";
  if (config.trace_cut == "middle") {
    // The node nearest that middle; widths on a single view of a 3 mm
    // voxel chain are too noisy to pull the cut off-centre.
    int best = -1;
    for (int k : positions)
      if (d.node_roles[k] == NodeRole::Peduncle &&
          (best < 0 || std::abs(g.nodes[k].distance - middle) <= std::abs(g.nodes[best].distance - middle)))
        best = k;
    if (best >= 0 && !stemColoured(best)) {
      d.choice.reason = off_colour;
      return d;
    }
    if (best >= 0) {
      d.choice.position = d.choice.node = best;
      d.choice.mahalanobis = g.nodes[best].mahalanobis;
      d.choice.accepted = true;
      d.choice.local_minima = {best};
      d.cutting_point = g.nodes[best].center;
      g.axis = tangent[best];
      g.width_axis = widthAxisFor(tangent[best], in.view_axis);
      return d;
    }
  }
  const HillClimbResult hc = hillClimbFirstMinimum(values, config.hill_climb_window, config.hill_climb_restarts, seed);
  for (int q : hc.local_minima) d.choice.local_minima.push_back(positions[q]);
  for (int q : hc.local_minima) {
    if (config.trace_cut == "middle") break;
    const int k = positions[q];
    if (d.node_roles[k] != NodeRole::Peduncle) continue;
    if (!stemColoured(k)) {
      d.choice.reason = off_colour;
      return d;
    }
    d.choice.position = d.choice.node = k;
    d.choice.mahalanobis = g.nodes[k].mahalanobis;
    d.choice.accepted = true;
    d.cutting_point = g.nodes[k].center;
    g.axis = tangent[k];
    g.width_axis = widthAxisFor(tangent[k], in.view_axis);
    return d;
  }
  char text[160];
  std::snprintf(text, sizeof(text),
                "no node of the traced peduncle, clear of the stem, matches the peduncle statistics (lowest D %.2f)",
                *std::min_element(values.begin(), values.end()));
  d.choice.reason = text;
  return d;
}

}  // namespace

DirectionTrace evaluateChain(const PeduncleTraceInput& in, const StemModel& stem, const PeduncleStats& stats,
                             const DetectorConfig& config, std::uint32_t seed, const std::vector<TraceVoxelKind>& kind,
                             const VoxelScratch& local, const std::vector<int>& chain,
                             const Eigen::Vector3f& stem_chromaticity) {
  DirectionTrace d = evaluateChainClearing(in, stem, stats, config, seed, kind, local, chain, stem_chromaticity, false);
  if (d.choice.accepted || config.far_front_clearance <= 0.f || d.choice.segment_begin >= 0) return d;
  DirectionTrace in_front =
      evaluateChainClearing(in, stem, stats, config, seed, kind, local, chain, stem_chromaticity, true);
  return in_front.choice.accepted ? in_front : d;
}

}  // namespace cutpoint
