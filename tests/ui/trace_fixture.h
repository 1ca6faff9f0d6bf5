// A hand-built Trace for the scene and render tests, independent of the
// detector: two red fruits seen from the sensor, the first with a green
// peduncle up to a horizontal stem, the second without one. Every stage of
// the Trace is filled by simple rules written here (slices along up, one node
// per connected piece of a slice, edges between touching nodes, the chosen
// node at the minimum D of the peduncle nodes), so the tests know what the
// scene must contain.
#pragma once
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <numeric>

#include "cutpoint/pipeline/trace.h"

namespace cutpoint::fixture {

struct FixtureGeometry {
  Eigen::Vector3f fruit_center[2] = {{0.f, 0.02f, 0.40f}, {0.08f, 0.03f, 0.42f}};
  float fruit_radius = 0.02f;
  float peduncle_radius = 0.0025f;
  float peduncle_top_y = -0.027f;  // the stem's lower surface
  float stem_y = -0.032f, stem_radius = 0.005f;
  float spacing = 0.0008f;  // metres between sampled surface points
  Rgb fruit{200, 30, 30}, peduncle{60, 150, 40}, stem{90, 120, 50};
};

inline void addFrontSurface(Cloud& cloud, const Eigen::Vector3f& c, float r, const Rgb& color, float spacing) {
  // The sensor-facing half of a sphere, on an x-y grid.
  for (float x = -r; x <= r; x += spacing)
    for (float y = -r; y <= r; y += spacing) {
      const float h2 = r * r - x * x - y * y;
      if (h2 < 0) continue;
      cloud.points.emplace_back(c.x() + x, c.y() + y, c.z() - std::sqrt(h2));
      cloud.colors.push_back(color);
    }
}

inline void addCylinder(Cloud& cloud, const Eigen::Vector3f& a, const Eigen::Vector3f& b, float r, const Rgb& color,
                        float spacing) {
  const Eigen::Vector3f axis = (b - a).normalized();
  const Eigen::Vector3f u = axis.unitOrthogonal(), v = axis.cross(u);
  const float len = (b - a).norm();
  const int around = std::max(8, static_cast<int>(2 * 3.14159f * r / spacing));
  for (float t = 0; t <= len; t += spacing)
    for (int k = 0; k < around; ++k) {
      const float ang = 2 * 3.14159265f * static_cast<float>(k) / static_cast<float>(around);
      const Eigen::Vector3f p = a + axis * t + (u * std::cos(ang) + v * std::sin(ang)) * r;
      if (p.z() > a.z() + 0.25f * r) continue;  // only what the sensor sees
      cloud.points.push_back(p);
      cloud.colors.push_back(color);
    }
}

inline std::shared_ptr<Cloud> makeFixtureCloud(const FixtureGeometry& g = {}) {
  auto cloud = std::make_shared<Cloud>();
  for (const auto& c : g.fruit_center) addFrontSurface(*cloud, c, g.fruit_radius, g.fruit, g.spacing);
  const Eigen::Vector3f top = g.fruit_center[0] - Eigen::Vector3f(0, g.fruit_radius, 0);
  addCylinder(*cloud, top, Eigen::Vector3f(top.x(), g.peduncle_top_y, top.z()), g.peduncle_radius, g.peduncle,
              g.spacing);
  addCylinder(*cloud, Eigen::Vector3f(-0.05f, g.stem_y, top.z()), Eigen::Vector3f(0.05f, g.stem_y, top.z()),
              g.stem_radius, g.stem, g.spacing);
  cloud->points.emplace_back(NAN, NAN, NAN);  // a sensor hole: must never be drawn
  cloud->colors.push_back({0, 0, 0});
  cloud->width = static_cast<int>(cloud->points.size());
  cloud->source = "fixture";
  return cloud;
}

inline bool isRed(const Rgb& c) { return c[0] > 150 && c[1] < 80 && c[2] < 80; }

// Connected pieces (26-neighbourhood) of `voxels` in `grid`.
inline std::vector<std::vector<int>> components(const VoxelGrid& grid, const std::vector<int>& voxels) {
  std::map<int, int> index;
  for (std::size_t i = 0; i < voxels.size(); ++i) index[voxels[i]] = static_cast<int>(i);
  std::vector<int> label(voxels.size(), -1);
  std::vector<std::vector<int>> out;
  for (std::size_t s = 0; s < voxels.size(); ++s) {
    if (label[s] >= 0) continue;
    std::vector<int> stack{static_cast<int>(s)}, piece;
    label[s] = static_cast<int>(out.size());
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      piece.push_back(voxels[i]);
      grid.forEachNeighbour(voxels[i], [&](int n) {
        auto it = index.find(n);
        if (it != index.end() && label[it->second] < 0) {
          label[it->second] = label[s];
          stack.push_back(it->second);
        }
      });
    }
    out.push_back(piece);
  }
  return out;
}

inline DirectionTrace makeDirection(const Trace& trace, const TargetTrace& target) {
  DirectionTrace d;
  d.name = "vertical";
  SliceGraph& g = d.graph;
  g.axis = trace.up.normalized();
  g.width_axis = Eigen::Vector3f(1, 0, 0);
  g.thickness = trace.dense.voxelSize();
  g.voxels = target.expanded_voxels;
  float lo = 1e9f;
  for (int v : g.voxels) lo = std::min(lo, g.axis.dot(trace.dense.center(v)));
  std::map<int, std::vector<int>> by_slice;
  for (int v : g.voxels)
    by_slice[static_cast<int>(std::floor((g.axis.dot(trace.dense.center(v)) - lo) / g.thickness))].push_back(v);
  g.slice_count = by_slice.empty() ? 0 : by_slice.rbegin()->first + 1;
  for (const auto& [slice, voxels] : by_slice)
    for (const auto& piece : components(trace.dense, voxels)) {
      SliceNode node;
      node.slice = slice;
      node.voxels = piece;
      float wmin = 1e9f, wmax = -1e9f;
      for (int v : piece) {
        node.center += trace.dense.centroid(v);
        wmin = std::min(wmin, g.width_axis.dot(trace.dense.center(v)));
        wmax = std::max(wmax, g.width_axis.dot(trace.dense.center(v)));
      }
      node.center /= static_cast<float>(piece.size());
      node.width = wmax - wmin + trace.dense.voxelSize();
      node.distance = (node.center - target.fruit_top).norm();
      node.mahalanobis = mahalanobis(trace.stats, node.width, node.distance);
      g.nodes.push_back(node);
    }
  const int n = static_cast<int>(g.nodes.size());
  g.children.assign(n, {});
  g.parent_count.assign(n, 0);
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) {
      if (g.nodes[b].slice != g.nodes[a].slice + 1) continue;
      bool touch = false;
      for (int va : g.nodes[a].voxels)
        for (int vb : g.nodes[b].voxels)
          touch = touch || (trace.dense.coord(va) - trace.dense.coord(vb)).cwiseAbs().maxCoeff() <= 1;
      if (!touch) continue;
      g.edges.emplace_back(a, b);
      g.children[a].push_back(b);
      ++g.parent_count[b];
    }
  // Roles as the core defines them: fruit, stem (too wide), peduncle (D in bound).
  for (int i = 0; i < n; ++i) {
    bool fruit = false;
    for (int v : g.nodes[i].voxels) fruit = fruit || isRed(trace.dense.meanColor(v));
    const SliceNode& node = g.nodes[i];
    d.node_roles.push_back(fruit                                                       ? NodeRole::Fruit
                           : node.width > trace.stats.mu_w + 3 * trace.stats.sigma_w   ? NodeRole::Stem
                           : node.mahalanobis <= trace.config.peduncle_max_mahalanobis ? NodeRole::Peduncle
                                                                                       : NodeRole::Other);
  }
  // Longest source-to-sink paths by depth-first search (the graphs are tiny).
  std::vector<std::vector<int>> all;
  std::vector<int> path;
  std::function<void(int)> walk = [&](int v) {
    path.push_back(v);
    if (g.children[v].empty()) all.push_back(path);
    for (int c : g.children[v]) walk(c);
    path.pop_back();
  };
  for (int i = 0; i < n; ++i)
    if (g.parent_count[i] == 0) walk(i);
  std::size_t longest = 0;
  for (const auto& p : all) longest = std::max(longest, p.size());
  for (const auto& p : all)
    if (p.size() == longest) d.paths.paths.push_back(p);
  d.paths.longest_length = static_cast<int>(longest);
  d.paths.total_paths = static_cast<double>(all.size());
  d.paths.longest_paths = static_cast<double>(d.paths.paths.size());
  // The chosen node: minimum D among peduncle nodes of the first path.
  PathChoice& c = d.choice;
  if (!d.paths.paths.empty()) {
    c.path = 0;
    const auto& p = d.paths.paths[0];
    for (int pos = 0; pos < static_cast<int>(p.size()); ++pos) {
      if (d.node_roles[p[pos]] != NodeRole::Peduncle) continue;
      if (c.position < 0 || g.nodes[p[pos]].mahalanobis < g.nodes[p[c.position]].mahalanobis) c.position = pos;
    }
    for (int pos = 1; pos + 1 < static_cast<int>(p.size()); ++pos)
      if (g.nodes[p[pos]].mahalanobis <= g.nodes[p[pos - 1]].mahalanobis &&
          g.nodes[p[pos]].mahalanobis <= g.nodes[p[pos + 1]].mahalanobis)
        c.local_minima.push_back(pos);
    if (c.position >= 0) {
      c.node = p[c.position];
      c.mahalanobis = g.nodes[c.node].mahalanobis;
      c.accepted = true;
      d.cutting_point = g.nodes[c.node].center;
    } else {
      c.reason = "no peduncle node on the path";
    }
  } else {
    c.reason = "no path";
  }
  return d;
}

inline Trace makeFixtureTrace(const FixtureGeometry& geometry = {}) {
  constexpr float kGrowHeight = 0.04f, kGrowRadius = 0.015f;  // reaches the stem above fruit 0 only
  Trace trace;
  trace.cloud = makeFixtureCloud(geometry);
  trace.up = Eigen::Vector3f(0, -1, 0);
  trace.config.up = trace.up;
  const Cloud& cloud = *trace.cloud;
  trace.sparse = VoxelGrid::build(cloud, trace.config.sparse_voxel_size, 1);
  trace.dense = VoxelGrid::build(cloud, trace.config.dense_voxel_size, 1);
  for (int v = 0; v < trace.sparse.size(); ++v) trace.sparse_is_tomato.push_back(isRed(trace.sparse.meanColor(v)));
  for (int v = 0; v < trace.dense.size(); ++v) trace.dense_is_tomato.push_back(isRed(trace.dense.meanColor(v)));
  trace.sparse_cluster.assign(trace.sparse.size(), -1);
  for (int f = 0; f < 2; ++f) {
    TomatoCluster cluster;
    const Eigen::Vector3f& c = geometry.fruit_center[f];
    for (int v = 0; v < trace.sparse.size(); ++v)
      if (trace.sparse_is_tomato[v] && (trace.sparse.centroid(v) - c).norm() < geometry.fruit_radius * 1.5f) {
        cluster.sparse_voxels.push_back(v);
        trace.sparse_cluster[v] = f;
      }
    cluster.centroid = c;
    cluster.fruit_top = c - Eigen::Vector3f(0, geometry.fruit_radius, 0);
    trace.clusters.push_back(cluster);
  }
  for (int f = 0; f < 2; ++f) {
    TargetTrace t;
    t.cluster = f;
    t.fruit_top = trace.clusters[f].fruit_top;
    for (int v = 0; v < trace.dense.size(); ++v) {
      const int s = trace.sparse.findPoint(trace.dense.center(v));
      if (s >= 0 && trace.sparse_cluster[s] == f) t.cluster_dense_voxels.push_back(v);
    }
    t.expanded_voxels = t.cluster_dense_voxels;
    t.expanded_cluster_count = static_cast<int>(t.expanded_voxels.size());
    // Grown: everything above the fruit top (a little below allowed) nearby.
    for (int v = 0; v < trace.dense.size(); ++v) {
      const Eigen::Vector3f p = trace.dense.center(v);
      const Eigen::Vector3f off = p - t.fruit_top;
      const float height = trace.up.dot(off);
      const float horizontal = (off - trace.up * height).norm();
      if (height > -trace.config.growth_floor_below_top && height < kGrowHeight && horizontal < kGrowRadius &&
          std::find(t.expanded_voxels.begin(), t.expanded_voxels.end(), v) == t.expanded_voxels.end())
        t.expanded_voxels.push_back(v);
    }
    t.directions.push_back(makeDirection(trace, t));
    const DirectionTrace& d = t.directions[0];
    t.accepted = d.choice.accepted;
    t.chosen_direction = t.accepted ? 0 : -1;
    t.reason = d.choice.reason;
    if (t.accepted) {
      t.cutting_point = d.cutting_point;
      t.mahalanobis = d.choice.mahalanobis;
      t.width = d.graph.nodes[d.choice.node].width;
      t.distance = d.graph.nodes[d.choice.node].distance;
    }
    trace.targets.push_back(std::move(t));
  }
  return trace;
}

}  // namespace cutpoint::fixture
