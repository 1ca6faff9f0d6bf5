#include "cutpoint/pipeline/cut_selection.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <random>
#include <set>

namespace cutpoint {

namespace {

constexpr double kCountCeiling = 1e300;  // path counts saturate here instead of overflowing
double saturatingAdd(double a, double b) { return std::min(a + b, kCountCeiling); }

int findRoot(std::vector<int>& parent, int x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

}  // namespace

const char* roleName(NodeRole role) {
  switch (role) {
    case NodeRole::Peduncle:
      return "peduncle";
    case NodeRole::Stem:
      return "stem";
    case NodeRole::Fruit:
      return "fruit";
    case NodeRole::Calyx:
      return "calyx";
    default:
      return "other";
  }
}

PathSet enumerateLongestPaths(const SliceGraph& g, int max_paths) {
  PathSet result;
  const int n = static_cast<int>(g.nodes.size());
  if (n == 0) return result;

  // Weakly connected parts and the highest slice of each.
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  for (const auto& [a, b] : g.edges) parent[findRoot(parent, a)] = findRoot(parent, b);
  std::vector<int> part(n), top_slice(n, -1);
  for (int i = 0; i < n; ++i) part[i] = findRoot(parent, i);
  for (int i = 0; i < n; ++i) top_slice[part[i]] = std::max(top_slice[part[i]], g.nodes[i].slice);

  // Dynamic programming from the top down. Edges go from lower to higher
  // slices, so nodes by decreasing slice are a reverse topological order.
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return g.nodes[a].slice > g.nodes[b].slice; });
  //   best[i]  nodes on the longest path from i to its part's top slice (0: none)
  //   ways[i]  how many such longest paths
  //   to_top[i], all[i]  paths from i ending on the top slice / anywhere.
  std::vector<int> best(n, 0);
  std::vector<double> ways(n, 0), to_top(n, 0), all(n, 0);
  for (const int i : order) {
    const bool at_top = g.nodes[i].slice == top_slice[part[i]];
    if (g.children[i].empty()) all[i] = 1;
    if (at_top) {
      best[i] = 1;
      ways[i] = 1;
      to_top[i] = 1;
    }
    for (int c : g.children[i]) {
      all[i] = saturatingAdd(all[i], all[c]);
      to_top[i] = saturatingAdd(to_top[i], to_top[c]);
      if (best[c] == 0) continue;
      if (best[c] + 1 > best[i]) {
        best[i] = best[c] + 1;
        ways[i] = ways[c];
      } else if (best[c] + 1 == best[i]) {
        ways[i] = saturatingAdd(ways[i], ways[c]);
      }
    }
  }
  std::vector<int> part_best(n, 0);
  double ending_on_top = 0;
  for (int i = 0; i < n; ++i) {
    if (g.parent_count[i] != 0) continue;
    part_best[part[i]] = std::max(part_best[part[i]], best[i]);
    result.total_paths = saturatingAdd(result.total_paths, all[i]);
    ending_on_top = saturatingAdd(ending_on_top, to_top[i]);
  }
  result.dropped_short = std::max(0.0, result.total_paths - ending_on_top);
  for (int i = 0; i < n; ++i)
    if (g.parent_count[i] == 0 && best[i] > 0 && best[i] == part_best[part[i]]) {
      result.longest_paths = saturatingAdd(result.longest_paths, ways[i]);
      result.longest_length = std::max(result.longest_length, best[i]);
    }

  // Backtracking (paper, Fig. 10b): depth first, but a node finished from one
  // parent is searched again from the next, so every path is listed. Only
  // children that keep the path longest are followed, and the listing stops
  // at the cap; the first path listed is always the DP longest path.
  std::vector<int> path;
  std::vector<std::size_t> next_child;
  for (int s = 0; s < n && !result.truncated; ++s) {
    if (g.parent_count[s] != 0 || best[s] == 0 || best[s] != part_best[part[s]]) continue;
    path.assign(1, s);
    next_child.assign(1, 0);
    while (!path.empty()) {
      const int u = path.back();
      if (best[u] == 1) {  // on the top slice
        if (static_cast<int>(result.paths.size()) >= max_paths) {
          result.truncated = true;
          break;
        }
        result.paths.push_back(path);
        path.pop_back();
        next_child.pop_back();
        continue;
      }
      std::size_t& k = next_child.back();
      while (k < g.children[u].size() && best[g.children[u][k]] != best[u] - 1) ++k;
      if (k == g.children[u].size()) {
        path.pop_back();
        next_child.pop_back();
        continue;
      }
      const int c = g.children[u][k++];
      path.push_back(c);
      next_child.push_back(0);
    }
  }
  return result;
}

int firstLocalMinimum(const std::vector<double>& v) {
  const int n = static_cast<int>(v.size());
  for (int i = 0; i < n; ++i)
    if ((i == 0 || v[i] <= v[i - 1]) && (i == n - 1 || v[i] <= v[i + 1])) return i;
  return -1;
}

HillClimbResult hillClimbFirstMinimum(const std::vector<double>& v, int window, int restarts, std::uint32_t seed) {
  HillClimbResult r;
  const int n = static_cast<int>(v.size());
  if (n == 0) return r;
  // mt19937's output sequence is fixed by the standard, and the start is
  // taken modulo n, so the same seed gives the same search everywhere.
  std::mt19937 rng(seed);
  for (int k = 0; k < restarts; ++k) {
    int i = static_cast<int>(rng() % static_cast<std::uint32_t>(n));
    for (;;) {
      const int lo = std::max(0, i - window), hi = std::min(n - 1, i + window);
      int j = lo;
      for (int q = lo + 1; q <= hi; ++q)
        if (v[q] < v[j]) j = q;
      if (!(v[j] < v[i])) break;
      i = j;
    }
    r.local_minima.push_back(i);
  }
  std::sort(r.local_minima.begin(), r.local_minima.end());
  r.local_minima.erase(std::unique(r.local_minima.begin(), r.local_minima.end()), r.local_minima.end());
  r.position = r.local_minima.front();
  return r;
}

std::vector<NodeRole> classifyNodes(const SliceGraph& g, const std::vector<std::uint8_t>& node_is_fruit,
                                    const PeduncleStats& stats, const DetectorConfig& c) {
  std::vector<NodeRole> roles(g.nodes.size(), NodeRole::Other);
  const double stem_width = stats.mu_w + c.stem_min_width_sigmas * stats.sigma_w;
  for (std::size_t i = 0; i < g.nodes.size(); ++i) {
    if (node_is_fruit[i])
      roles[i] = NodeRole::Fruit;
    else if (g.nodes[i].width > stem_width)
      roles[i] = g.nodes[i].height <= c.calyx_height ? NodeRole::Calyx : NodeRole::Stem;
    else if (g.nodes[i].mahalanobis <= c.peduncle_max_mahalanobis)
      roles[i] = NodeRole::Peduncle;
  }
  return roles;
}

namespace {

// Distance across the line of sight from `p` to the nearest voxel centroid
// of `node`.
float clearance(const SliceGraph& g, const VoxelGrid& dense, const SliceNode& node, const Eigen::Vector3f& p) {
  float best = std::numeric_limits<float>::infinity();
  for (int v : node.voxels) {
    const Eigen::Vector3f rel = dense.centroid(v) - p;
    best = std::min(best, (rel - rel.dot(g.view_axis) * g.view_axis).norm());
  }
  return best;
}

}  // namespace

PathChoice choosePathNode(const SliceGraph& g, const PathSet& paths, const std::vector<NodeRole>& roles,
                          const DetectorConfig& config, std::uint32_t seed, const VoxelGrid* dense) {
  PathChoice best;
  best.mahalanobis = std::numeric_limits<double>::infinity();
  if (paths.paths.empty()) {
    best.reason = "no path reaches the highest slice";
    return best;
  }
  bool any_stretch = false;
  std::set<std::vector<int>> searched;
  double lowest_rejected = std::numeric_limits<double>::infinity();
  for (std::size_t pi = 0; pi < paths.paths.size(); ++pi) {
    const auto& path = paths.paths[pi];
    // Which side each node anchors: 1 fruit, 2 stem, 0 neither. The calyx
    // sits on the fruit, so a run of calyx nodes touching a fruit node along
    // the path is on the fruit's side; a calyx-like node elsewhere (a wide
    // stem just above the fruit top) is on the stem's.
    const int len = static_cast<int>(path.size());
    std::vector<int> sides(len, 0);
    for (int q = 0; q < len; ++q) {
      const NodeRole r = roles[path[q]];
      sides[q] = r == NodeRole::Fruit ? 1 : (r == NodeRole::Stem || r == NodeRole::Calyx) ? 2 : 0;
    }
    for (int q = 1; q < len; ++q)
      if (roles[path[q]] == NodeRole::Calyx && sides[q - 1] == 1) sides[q] = 1;
    for (int q = len - 2; q >= 0; --q)
      if (roles[path[q]] == NodeRole::Calyx && sides[q + 1] == 1) sides[q] = 1;
    auto side = [&](int position) { return sides[position]; };
    int anchor = -1;  // position of the last fruit, calyx or stem node
    for (int j = 0; j < static_cast<int>(path.size()); ++j) {
      if (side(j) == 0) continue;
      if (anchor >= 0 && side(anchor) != side(j) && j - anchor > 1) {
        any_stretch = true;
        // Orient the stretch from its fruit end.
        const bool forward = side(anchor) == 1;
        // Nodes too near the stem node ending the stretch are not candidates:
        // the search runs over the part of the stretch clear of the stem.
        const SliceNode& stem_node = g.nodes[path[forward ? j : anchor]];
        std::vector<int> positions;
        for (int q = anchor + 1; q < j; ++q)
          if (!dense || clearance(g, *dense, stem_node, g.nodes[path[q]].center) >= config.min_stem_clearance)
            positions.push_back(q);
        if (!forward) std::reverse(positions.begin(), positions.end());
        if (positions.empty()) {
          anchor = j;
          continue;
        }
        // Paths that differ only beyond the stretch share it: search it once.
        std::vector<int> stretch_nodes;
        for (int q : positions) stretch_nodes.push_back(path[q]);
        if (!searched.insert(stretch_nodes).second) {
          anchor = j;
          continue;
        }
        std::vector<double> values;
        for (int q : positions) values.push_back(g.nodes[path[q]].mahalanobis);
        const std::uint32_t s = seed ^ static_cast<std::uint32_t>(0x9E3779B9u * (pi + 1) + 0x85EBCA6Bu * j);
        const HillClimbResult hc =
            hillClimbFirstMinimum(values, config.hill_climb_window, config.hill_climb_restarts, s);
        // The first local minimum that is a peduncle node is the cut.
        for (int m : hc.local_minima) {
          const int node = path[positions[m]];
          const double d = g.nodes[node].mahalanobis;
          if (roles[node] != NodeRole::Peduncle) {
            lowest_rejected = std::min(lowest_rejected, d);
            continue;
          }
          if (d < best.mahalanobis) {
            best.path = static_cast<int>(pi);
            best.position = positions[m];
            best.node = node;
            best.mahalanobis = d;
            best.accepted = true;
            best.segment_begin = anchor + 1;
            best.segment_end = j - 1;
            best.local_minima.clear();
            for (int q : hc.local_minima) best.local_minima.push_back(positions[q]);
            std::sort(best.local_minima.begin(), best.local_minima.end());
          }
          break;
        }
      }
      anchor = j;
    }
  }
  if (best.accepted) return best;
  if (!any_stretch) {
    best.reason = "path does not pass from the fruit through a peduncle to a stem node";
  } else if (!std::isfinite(lowest_rejected)) {
    // Every stretch was too near its stem node: no D was ever measured.
    best.reason = "no node between fruit and stem is clear of the stem (min_stem_clearance)";
  } else {
    char text[160];
    std::snprintf(
        text, sizeof(text),
        "no node between fruit and stem, clear of the stem, matches the peduncle statistics (lowest D = %.2f)",
        lowest_rejected);
    best.reason = text;
  }
  best.mahalanobis = 0;
  return best;
}

}  // namespace cutpoint
