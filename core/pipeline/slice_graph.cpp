#include "cutpoint/pipeline/slice_graph.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "cutpoint/pipeline/peduncle_stats.h"
#include "cutpoint/pipeline/voxel_scratch.h"

namespace cutpoint {

namespace {

Eigen::Vector3f widthAxisFor(const Eigen::Vector3f& axis, const Eigen::Vector3f& view_axis) {
  Eigen::Vector3f w = axis.cross(view_axis);
  if (w.norm() < 1e-6f) w = axis.unitOrthogonal();  // looking along the search axis
  return w.normalized();
}

}  // namespace

SliceGraph buildSliceGraph(const VoxelGrid& dense, const std::vector<int>& voxels, const Eigen::Vector3f& axis,
                           const Eigen::Vector3f& view_axis, float thickness, int bridge_steps) {
  SliceGraph g;
  g.axis = axis.normalized();
  g.width_axis = widthAxisFor(g.axis, view_axis);
  g.view_axis = view_axis.normalized();
  g.thickness = thickness;
  g.voxels = voxels;
  const int n = static_cast<int>(voxels.size());
  if (n == 0) return g;

  // Slice index of every voxel from its centre's position along the axis.
  std::vector<float> t(n);
  float tmin = std::numeric_limits<float>::infinity();
  for (int i = 0; i < n; ++i) {
    t[i] = dense.center(voxels[i]).dot(g.axis);
    tmin = std::min(tmin, t[i]);
  }
  g.voxel_slice.resize(n);
  for (int i = 0; i < n; ++i) {
    // A thousandth of a slice absorbs rounding: voxel rows exactly one
    // thickness apart must not fall into the same slice.
    g.voxel_slice[i] = static_cast<int>(std::floor((t[i] - tmin) / thickness + 1e-3f));
    g.slice_count = std::max(g.slice_count, g.voxel_slice[i] + 1);
  }
  VoxelScratch local(dense.size());
  for (int i = 0; i < n; ++i) local.set(voxels[i], i);
  // Neighbours inside the set, found once: components and edges both use them.
  std::vector<int> adj_offsets(n + 1, 0), adj;
  for (int i = 0; i < n; ++i) {
    dense.forEachBridgedNeighbour(voxels[i], bridge_steps, [&](int nb) {
      const int b = local.get(nb);
      if (b >= 0) adj.push_back(b);
    });
    adj_offsets[i + 1] = static_cast<int>(adj.size());
  }

  // Connected components within each slice are the nodes.
  std::vector<int> component(n, -1);
  std::vector<std::vector<int>> members;
  std::vector<int> stack;
  for (int i = 0; i < n; ++i) {
    if (component[i] >= 0) continue;
    const int c = static_cast<int>(members.size());
    members.emplace_back();
    component[i] = c;
    stack.assign(1, i);
    while (!stack.empty()) {
      const int a = stack.back();
      stack.pop_back();
      members[c].push_back(a);
      for (int q = adj_offsets[a]; q < adj_offsets[a + 1]; ++q) {
        const int b = adj[q];
        if (component[b] < 0 && g.voxel_slice[b] == g.voxel_slice[a]) {
          component[b] = c;
          stack.push_back(b);
        }
      }
    }
  }
  // Order nodes by slice (then by their first voxel) so ids run low to high.
  std::vector<int> order(members.size());
  for (std::size_t c = 0; c < order.size(); ++c) order[c] = static_cast<int>(c);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    const int sa = g.voxel_slice[members[a][0]], sb = g.voxel_slice[members[b][0]];
    return sa != sb ? sa < sb : members[a][0] < members[b][0];
  });
  std::vector<int> node_of_component(members.size());
  g.nodes.resize(members.size());
  g.voxel_node.resize(n);
  for (std::size_t k = 0; k < order.size(); ++k) {
    const auto& m = members[order[k]];
    node_of_component[order[k]] = static_cast<int>(k);
    SliceNode& node = g.nodes[k];
    node.slice = g.voxel_slice[m[0]];
    std::vector<int> sorted = m;
    std::sort(sorted.begin(), sorted.end());
    for (int a : sorted) node.voxels.push_back(voxels[a]);
  }
  for (int i = 0; i < n; ++i) g.voxel_node[i] = node_of_component[component[i]];

  // Edges join nodes whose voxels touch, from the lower slice to the higher.
  for (int i = 0; i < n; ++i)
    for (int q = adj_offsets[i]; q < adj_offsets[i + 1]; ++q) {
      const int b = adj[q];
      if (g.voxel_slice[b] > g.voxel_slice[i]) g.edges.emplace_back(g.voxel_node[i], g.voxel_node[b]);
    }
  std::sort(g.edges.begin(), g.edges.end());
  g.edges.erase(std::unique(g.edges.begin(), g.edges.end()), g.edges.end());
  g.children.assign(g.nodes.size(), {});
  g.parent_count.assign(g.nodes.size(), 0);
  for (const auto& [a, b] : g.edges) {
    g.children[a].push_back(b);
    ++g.parent_count[b];
  }
  return g;
}

void measureCenterAndWidth(const VoxelGrid& dense, const Cloud& cloud, const std::vector<int>& voxels,
                           const Eigen::Vector3f& width_axis, Eigen::Vector3f& center, float& width) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double count = 0;
  float lo = std::numeric_limits<float>::infinity(), hi = -lo;
  for (int v : voxels) {
    sum += dense.centroid(v).cast<double>() * dense.pointCount(v);
    count += dense.pointCount(v);
    for (const int* p = dense.pointsBegin(v); p != dense.pointsEnd(v); ++p) {
      const float s = cloud.points[*p].dot(width_axis);
      lo = std::min(lo, s);
      hi = std::max(hi, s);
    }
  }
  center = (sum / count).cast<float>();
  width = hi - lo;
}

void measureNodes(SliceGraph& graph, const VoxelGrid& dense, const Cloud& cloud, const Eigen::Vector3f& fruit_top,
                  const Eigen::Vector3f& up, const PeduncleStats& stats) {
  for (SliceNode& node : graph.nodes) {
    measureCenterAndWidth(dense, cloud, node.voxels, graph.width_axis, node.center, node.width);
    // Across the line of sight, like the width: from one view the fruit top
    // is measured on the fruit's front surface, about a fruit radius nearer
    // the camera than where the peduncle leaves it, so the depth component
    // of (centre - top) is mostly that offset, not peduncle length.
    const Eigen::Vector3f rel = node.center - fruit_top;
    node.distance = (rel - rel.dot(graph.view_axis) * graph.view_axis).norm();
    node.height = rel.dot(up);
    node.mahalanobis = mahalanobis(stats, node.width, node.distance);
  }
}

}  // namespace cutpoint
