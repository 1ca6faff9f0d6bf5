#include "cutpoint/pipeline/peduncle_trace.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <queue>

#include "cutpoint/pipeline/cut_selection.h"
#include "cutpoint/pipeline/voxel_scratch.h"

namespace cutpoint {

namespace {

// What a voxel of the target's region is to the trace.
enum class Kind : std::uint8_t { Fruit, Free, Stem, OtherFruit };

Eigen::Vector3f widthAxisFor(const Eigen::Vector3f& tangent, const Eigen::Vector3f& view_axis) {
  Eigen::Vector3f w = tangent.cross(view_axis);
  if (w.norm() < 1e-6f) w = tangent.unitOrthogonal();
  return w.normalized();
}

// A traced direction with nothing found yet: one cross-section per dense voxel.
DirectionTrace emptyTracedDirection(const PeduncleTraceInput& in) {
  DirectionTrace d;
  d.name = "traced";
  d.graph.view_axis = in.view_axis;
  d.graph.thickness = in.dense->voxelSize();
  return d;
}

// One chain of path voxels (local ids, from the attachment to the stem) as a
// graph of cross-sections, its roles and the cut.
DirectionTrace evaluateChain(const PeduncleTraceInput& in, const StemModel& stem, const PeduncleStats& stats,
                             const DetectorConfig& config, std::uint32_t seed, const std::vector<Kind>& kind,
                             const VoxelScratch& local, const std::vector<int>& chain) {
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
      if (j < 0 || owner[j] >= 0 || kind[j] != Kind::Free) return;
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
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double count = 0;
    float lo = std::numeric_limits<float>::infinity(), hi = -lo;
    for (int v : node.voxels) {
      sum += grid.centroid(v).cast<double>() * grid.pointCount(v);
      count += grid.pointCount(v);
      for (const int* p = grid.pointsBegin(v); p != grid.pointsEnd(v); ++p) {
        const float s = in.cloud->points[*p].dot(width_axis);
        lo = std::min(lo, s);
        hi = std::max(hi, s);
      }
    }
    // Across the line of sight, like the paper's d(n) here: a step across an
    // occlusion gap is mostly depth, not peduncle length.
    // A first step across an occlusion gap from a fruit voxel leaves the
    // fruit's front surface for a peduncle that starts behind it: the
    // peduncle starts there. From a free voxel at the attachment (a sepal or
    // the peduncle's base) the step is along the peduncle and counts.
    const bool bridged_off_fruit =
        k == 1 && kind[chain[0]] == Kind::Fruit &&
        std::abs(grid.coord(in.region[chain[1]]).z() - grid.coord(in.region[chain[0]]).z()) > 1;
    if (k > 0 && !bridged_off_fruit) {
      const Eigen::Vector3f step = at[k] - at[k - 1];
      arc += (step - step.dot(in.view_axis) * in.view_axis).norm();
    }
    node.center = (sum / count).cast<float>();
    node.width = hi - lo;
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

  // "middle": d(n) is expected at half the traced length, not at the
  // statistics' mu_d, so the cut falls mid-way between fruit and stem
  // whatever the peduncle's length.
  if (config.trace_cut == "middle") {
    PeduncleStats centered = stats;
    centered.mu_d = 0.5 * g.nodes[m - 1].distance;
    for (SliceNode& node : g.nodes) node.mahalanobis = mahalanobis(centered, node.width, node.distance);
  }
  // Roles along the chain; the cut may only fall on a thin node clear of
  // the stem (a cut at the junction wounds the plant).
  d.node_roles.assign(m, NodeRole::Other);
  d.node_roles[0] = NodeRole::Fruit;
  d.node_roles[m - 1] = NodeRole::Stem;
  std::vector<int> positions;
  std::vector<float> widths;
  for (int k = 1; k + 1 < m; ++k) {
    const SliceNode& node = g.nodes[k];
    if (stem.distance(node.center) - stem.radius < config.min_stem_clearance) continue;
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
  // The free part runs from the attachment (node 0, where the path leaves
  // the fruit) to the last node clear of the stem: a short peduncle may hold
  // a single clear node, and that node is a cut.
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
  std::vector<double> values;
  for (int k : positions) values.push_back(g.nodes[k].mahalanobis);
  if (config.trace_cut == "middle") {
    // The node nearest the middle of the traced length; widths on a single
    // view of a 3 mm voxel chain are too noisy to pull the cut off-centre.
    const float middle = 0.5f * g.nodes[m - 1].distance;
    int best = -1;
    for (int k : positions)
      if (d.node_roles[k] == NodeRole::Peduncle &&
          (best < 0 || std::abs(g.nodes[k].distance - middle) <= std::abs(g.nodes[best].distance - middle)))
        best = k;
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

DirectionTrace tracePeduncle(const PeduncleTraceInput& in, const StemModel& stem, const PeduncleStats& stats,
                             const DetectorConfig& config, std::uint32_t seed) {
  DirectionTrace d = emptyTracedDirection(in);
  const VoxelGrid& grid = *in.dense;
  const float voxel = grid.voxelSize();
  if (!stem.found) {
    d.choice.reason = "peduncle not visible: " + stem.reason;
    return d;
  }
  // A stem's visible voxels lie on its surface, about a radius from the
  // axis. A path reaches the stem where it comes within trace_stem_contact
  // of that surface (or, with 0, touches a stem voxel; 26-adjacent either
  // way: a peduncle in front of the stem is beside it in the image, not
  // joined).
  const float stem_core = stem.radius + 0.5f * voxel;

  const int n = static_cast<int>(in.region.size());
  VoxelScratch local(grid.size(), -1);
  std::vector<Kind> kind(n);
  for (int i = 0; i < n; ++i) {
    const int v = in.region[i];
    local.set(v, i);
    if ((*in.dense_is_tomato)[v])
      kind[i] = i < in.cluster_voxel_count ? Kind::Fruit : Kind::OtherFruit;
    else
      kind[i] = stem.distance(grid.centroid(v)) <= stem_core ? Kind::Stem : Kind::Free;
  }
  // Tomato-coloured voxels the expansion found touching the cluster's own
  // (its fruit's top, above the sparse cluster's reach) are that fruit.
  std::vector<int> grow;
  for (int i = 0; i < n; ++i)
    if (kind[i] == Kind::Fruit) grow.push_back(i);
  while (!grow.empty()) {
    const int i = grow.back();
    grow.pop_back();
    grid.forEachNeighbour(in.region[i], [&](int nb) {
      const int j = local.get(nb);
      if (j >= 0 && kind[j] == Kind::OtherFruit) {
        kind[j] = Kind::Fruit;
        grow.push_back(j);
      }
    });
  }

  // Shortest paths of free voxels from the fruit to the stem's surface. A
  // voxel at the stem ends a path (the search does not go on from it), so no
  // path runs along the stem's surface to another junction. A path that
  // never comes within trace_stem_contact of the surface (a peduncle joining
  // the stem's front, where the fitted surface lies behind its last free
  // voxel) ends where it touches a stem voxel instead.
  std::vector<float> dist(n);
  std::vector<int> prev(n), touching;
  std::vector<char> barred(n, 0);  // free voxels of a contact, out of the search
  // Where no path exists, steps may jump up to trace_gap_voxels missing
  // voxels (a peduncle 3 to 5 pixels wide loses a voxel to noise or a thin
  // occluder): the offsets beyond the 26-neighbourhood, up to that reach.
  std::vector<Eigen::Vector3i> gap_offsets;
  const int reach = 1 + config.trace_gap_voxels;
  for (int dz = -reach; dz <= reach; ++dz)
    for (int dy = -reach; dy <= reach; ++dy)
      for (int dx = -reach; dx <= reach; ++dx)
        if (std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) > 1) gap_offsets.emplace_back(dx, dy, dz);
  bool jump_gaps = false;
  auto searchJunctions = [&](bool by_contact) {
    dist.assign(n, std::numeric_limits<float>::infinity());
    prev.assign(n, -1);
    touching.clear();
    using Entry = std::pair<float, int>;
    std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
    for (int i = 0; i < n; ++i)
      if (kind[i] == Kind::Fruit) {
        dist[i] = 0.f;
        queue.push({0.f, i});
      }
    while (!queue.empty()) {
      // Plain names, not a structured binding: the lambda below captures them.
      const float cost = queue.top().first;
      const int i = queue.top().second;
      queue.pop();
      if (cost > dist[i]) continue;
      const int v = in.region[i];
      bool at_stem = false;
      if (kind[i] == Kind::Free && by_contact)
        at_stem = stem.distance(grid.centroid(v)) - stem.radius < config.trace_stem_contact;
      else if (kind[i] == Kind::Free)
        grid.forEachNeighbour(v, [&](int nb) {
          const int j = local.get(nb);
          if (j >= 0 && kind[j] == Kind::Stem) at_stem = true;
        });
      if (at_stem) {
        touching.push_back(i);
        continue;
      }
      auto relax = [&](int nb) {
        const int j = local.get(nb);
        if (j < 0 || kind[j] != Kind::Free || barred[j]) return;
        const float c = cost + (grid.centroid(nb) - grid.centroid(v)).norm();
        if (c < dist[j]) {
          dist[j] = c;
          prev[j] = i;
          queue.push({c, j});
        }
      };
      const int bridge = kind[i] == Kind::Fruit ? config.occlusionBridgeSteps() : config.traceFreeBridgeSteps();
      grid.forEachBridgedNeighbour(v, bridge, relax);
      if (jump_gaps)
        for (const Eigen::Vector3i& offset : gap_offsets) {
          const int nb = grid.find(grid.coord(v) + offset);
          if (nb >= 0) relax(nb);
        }
    }
  };
  // A path ends within trace_stem_contact of the stem's surface or, where
  // none does, beside a stem voxel; where neither, gaps may be jumped.
  auto searchAll = [&] {
    searchJunctions(config.trace_stem_contact > 0.f);
    if (touching.empty() && config.trace_stem_contact > 0.f) searchJunctions(false);
  };
  searchAll();
  if (touching.empty() && config.trace_gap_voxels > 0) {
    jump_gaps = true;
    searchAll();
  }
  if (touching.empty()) {
    d.choice.reason = "peduncle not visible: no path of non-fruit voxels leads from the fruit to the stem";
    return d;
  }
  auto touchesFruit = [&](int i) {
    bool touches = kind[i] == Kind::Fruit;
    grid.forEachNeighbour(in.region[i], [&](int nb) {
      const int j = local.get(nb);
      if (j >= 0 && kind[j] == Kind::Fruit) touches = true;
    });
    return touches;
  };
  // Junctions in order of path length, at most trace_max_paths of them; of
  // the chains that hold a cut, the one with the longest free part wins. A
  // fruit hanging against the stem gives short paths beside the peduncle's,
  // across the contact through a sepal or a leaf's edge; some of them still
  // hold a cut, nearer the stem than the peduncle's (table1, five seeds:
  // first accepted chain 744 found, 13 false positives; longest free part
  // 750 and 6).
  DirectionTrace first_rejected, best;
  bool any_rejected = false, any_accepted = false;
  float best_free_length = 0.f;
  // A fruit hanging against the stem: every path crosses the contact in a
  // step or two (or in a chain with no node clear of the stem), and the
  // shortest-path tree gives the peduncle's own junction to the contact too.
  // Barring the contact's free voxels at the fruit and searching again lets
  // the paths go round by the peduncle.
  bool any_judged = false;  // a chain long enough that its width or D decided
  auto barAtTheFruit = [&](const std::vector<int>& path, int leave) {
    for (int k = 0; k <= std::max(leave, 1) && k < static_cast<int>(path.size()); ++k)
      if (kind[path[k]] == Kind::Free) barred[path[k]] = 1;
  };
  for (int pass = 0; pass <= config.trace_contact_passes && !any_accepted && !any_judged; ++pass) {
    if (pass > 0) {
      searchAll();
      if (touching.empty()) break;
    }
    int tried = 0;
    for (int end : touching) {
      std::vector<int> path;  // local ids, fruit first
      for (int i = end; i >= 0; i = prev[i]) path.push_back(i);
      std::reverse(path.begin(), path.end());
      // The chain starts where the path leaves the fruit: calyx sepals lie on
      // the fruit, so the last path voxel touching a fruit voxel is the
      // attachment.
      int leave = 0;
      for (int k = 0; k < static_cast<int>(path.size()); ++k)
        if (touchesFruit(path[k])) leave = k;
      if (static_cast<int>(path.size()) - leave < 3) {
        barAtTheFruit(path, leave);
        continue;
      }
      DirectionTrace candidate =
          evaluateChain(in, stem, stats, config, seed, kind, local, std::vector<int>(path.begin() + leave, path.end()));
      if (candidate.choice.accepted) {
        const float free_length = candidate.graph.nodes[candidate.choice.segment_end].distance;
        if (!any_accepted || free_length > best_free_length) {
          best_free_length = free_length;
          best = std::move(candidate);
        }
        any_accepted = true;
      } else {
        // Too short to cut clear of the stem: a way across the contact too.
        if (candidate.choice.segment_begin < 0)
          barAtTheFruit(path, leave);
        else
          any_judged = true;
        if (!any_rejected) {
          first_rejected = std::move(candidate);
          any_rejected = true;
        }
      }
      if (++tried >= config.trace_max_paths) break;
    }
  }
  if (any_accepted) return best;
  if (any_rejected) return first_rejected;
  d.choice.reason = "the fruit touches the stem: no peduncle between them to cut";
  return d;
}

}  // namespace cutpoint
