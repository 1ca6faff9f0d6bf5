#include "cutpoint/pipeline/layers_baseline.h"

#include <chrono>
#include <nlohmann/json.hpp>

#include "cutpoint/io/json_file.h"
#include "cutpoint/pipeline/geometry.h"

namespace cutpoint {
using nlohmann::json;

namespace {

json toJson(const Eigen::Vector3f& v) { return jsonArray(v); }

// The proposed method's slices of `voxels` along up, with every slice's
// components merged back into one node: a layer. Empty slices have no layer.
SliceGraph layerChain(const VoxelGrid& dense, const std::vector<int>& voxels, const Eigen::Vector3f& up,
                      float thickness) {
  const SliceGraph sliced = buildSliceGraph(dense, voxels, up, kViewAxis, thickness);
  SliceGraph chain;
  chain.axis = sliced.axis;
  chain.width_axis = sliced.width_axis;
  chain.thickness = sliced.thickness;
  chain.slice_count = sliced.slice_count;
  chain.voxels = sliced.voxels;
  chain.voxel_slice = sliced.voxel_slice;
  std::vector<int> layer_of_slice(sliced.slice_count, -1);
  for (int s : sliced.voxel_slice) layer_of_slice[s] = 0;
  int layers = 0;
  for (int& l : layer_of_slice)
    if (l == 0) l = layers++;
  chain.nodes.resize(layers);
  chain.voxel_node.resize(voxels.size());
  for (std::size_t i = 0; i < voxels.size(); ++i) {
    const int l = layer_of_slice[sliced.voxel_slice[i]];
    chain.voxel_node[i] = l;
    chain.nodes[l].slice = sliced.voxel_slice[i];
    chain.nodes[l].voxels.push_back(voxels[i]);
  }
  chain.children.assign(layers, {});
  chain.parent_count.assign(layers, 0);
  for (int i = 0; i + 1 < layers; ++i) {
    chain.edges.emplace_back(i, i + 1);
    chain.children[i].push_back(i + 1);
    chain.parent_count[i + 1] = 1;
  }
  return chain;
}

}  // namespace

LayersTarget layersForTarget(const VoxelGrid& dense, const Cloud& cloud,
                             const std::vector<std::uint8_t>& dense_is_tomato, const std::vector<int>& voxels,
                             const Eigen::Vector3f& fruit_top, const Eigen::Vector3f& up, const PeduncleStats& stats,
                             const DetectorConfig& config, std::uint32_t seed) {
  LayersTarget t;
  t.fruit_top = fruit_top;
  if (voxels.empty()) {
    t.reason = "no expanded voxels above the fruit top";
    return t;
  }
  t.layers = layerChain(dense, voxels, up.normalized(), config.effectiveSliceThickness());
  measureNodes(t.layers, dense, cloud, fruit_top, up.normalized(), stats);
  std::vector<std::uint8_t> layer_is_fruit(t.layers.nodes.size(), 0);
  if (!dense_is_tomato.empty())
    for (std::size_t n = 0; n < t.layers.nodes.size(); ++n)
      for (int v : t.layers.nodes[n].voxels)
        if (dense_is_tomato[v]) layer_is_fruit[n] = 1;
  t.layer_roles = classifyNodes(t.layers, layer_is_fruit, stats, config);

  PathSet one_path;
  std::vector<int> path(t.layers.nodes.size());
  for (std::size_t i = 0; i < path.size(); ++i) path[i] = static_cast<int>(i);
  one_path.paths.push_back(path);
  one_path.total_paths = one_path.longest_paths = 1;
  one_path.longest_length = static_cast<int>(path.size());
  t.choice = choosePathNode(t.layers, one_path, t.layer_roles, config, seed);
  t.accepted = t.choice.accepted;
  t.reason = t.choice.reason;
  if (t.accepted) {
    const SliceNode& node = t.layers.nodes[t.choice.node];
    t.cutting_point = node.center;
    t.mahalanobis = node.mahalanobis;
    t.width = node.width;
    t.distance = node.distance;
  }
  return t;
}

LayersResult runLayersBaseline(const Trace& trace) {
  const auto start = std::chrono::steady_clock::now();
  LayersResult result;
  result.up = trace.up;
  const Eigen::Vector3f up = trace.up.normalized();
  for (std::size_t i = 0; i < trace.targets.size(); ++i) {
    const TargetTrace& target = trace.targets[i];
    // Every direction's graph is built on the same voxels; without one, apply
    // the detector's rule to the expansion.
    std::vector<int> voxels;
    if (!target.directions.empty()) {
      voxels = target.directions.front().graph.voxels;
    } else {
      for (int v : target.expanded_voxels)
        if ((trace.dense.center(v) - target.fruit_top).dot(up) >= -trace.config.growth_floor_below_top)
          voxels.push_back(v);
    }
    LayersTarget t = layersForTarget(trace.dense, *trace.cloud, trace.dense_is_tomato, voxels, target.fruit_top, up,
                                     trace.stats, trace.config, trace.config.seed + static_cast<std::uint32_t>(i));
    t.cluster = target.cluster;
    result.targets.push_back(std::move(t));
  }
  result.layers_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return result;
}

std::string layersDetectionJson(const Trace& trace, const LayersResult& result, const std::string& input) {
  json targets = json::array(), rejected = json::array();
  for (const LayersTarget& t : result.targets) {
    if (!t.accepted) {
      rejected.push_back({{"fruit_top", toJson(t.fruit_top)}, {"reason", t.reason}});
      continue;
    }
    const int cluster_voxels = t.cluster >= 0 && t.cluster < static_cast<int>(trace.clusters.size())
                                   ? static_cast<int>(trace.clusters[t.cluster].sparse_voxels.size())
                                   : 0;
    targets.push_back({{"cutting_point", toJson(t.cutting_point)},
                       {"direction", "vertical"},
                       {"search_axis", toJson(t.layers.axis)},
                       {"mahalanobis", jsonNumber(t.mahalanobis)},
                       {"width_m", jsonNumber(t.width)},
                       {"distance_m", jsonNumber(t.distance)},
                       {"fruit_top", toJson(t.fruit_top)},
                       {"cluster_voxels", cluster_voxels},
                       {"layer", t.choice.node},
                       {"layers", t.layers.nodes.size()}});
  }
  const StageTimings& s = trace.timings;
  const double shared = s.voxelize + s.classify + s.cluster + s.expand;
  json timings{{"voxelize", s.voxelize}, {"classify", s.classify},     {"cluster", s.cluster},
               {"expand", s.expand},     {"layers", result.layers_ms}, {"total", shared + result.layers_ms}};
  json j{{"input", input},     {"method", "layers"},   {"up", toJson(result.up)},
         {"targets", targets}, {"rejected", rejected}, {"timings_ms", timings}};
  return dumpJson(j, 2);
}

}  // namespace cutpoint
