#include "cutpoint/pipeline/trace.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "cutpoint/io/json_file.h"

namespace cutpoint {
using nlohmann::json;

namespace {

json vec(const Eigen::Vector3f& v) { return jsonArray(v); }
json ivec(const Eigen::Vector3i& v) { return json::array({v.x(), v.y(), v.z()}); }

// Timings in ms to the nanosecond the clock counts in: sums of durations
// carry binary noise (0.038583000000000006) that means nothing.
constexpr double kTimingStepsPerMs = 1e6;
json timing(double ms) { return jsonNumber(std::round(ms * kTimingStepsPerMs) / kTimingStepsPerMs); }

json timingsJson(const StageTimings& t) {
  return {{"voxelize", timing(t.voxelize)}, {"classify", timing(t.classify)}, {"cluster", timing(t.cluster)},
          {"expand", timing(t.expand)},     {"graph", timing(t.graph)},       {"paths", timing(t.paths)},
          {"select", timing(t.select)},     {"total", timing(t.total)}};
}

// "vertical" or "horizontal", as the detect output names the search
// direction (docs/format.md "Detect output"):
// a traced peduncle's is its own direction at the cut.
std::string directionName(const DirectionTrace& d, const Eigen::Vector3f& up) {
  if (d.name == "traced")
    return std::abs(d.graph.axis.dot(up.normalized())) >= std::sqrt(0.5f) ? "vertical" : "horizontal";
  return d.name.rfind("horizontal", 0) == 0 ? "horizontal" : "vertical";
}

}  // namespace

std::string detectionJson(const Trace& trace, const std::string& input) {
  json targets = json::array(), rejected = json::array();
  for (const TargetTrace& t : trace.targets) {
    const int cluster_voxels = static_cast<int>(trace.clusters[t.cluster].sparse_voxels.size());
    if (!t.accepted) {
      rejected.push_back({{"fruit_top", vec(t.fruit_top)}, {"reason", t.reason}, {"cluster_voxels", cluster_voxels}});
      continue;
    }
    const DirectionTrace& d = t.directions[t.chosen_direction];
    targets.push_back({{"cutting_point", vec(t.cutting_point)},
                       {"direction", directionName(d, trace.up)},
                       {"direction_sign", d.name},
                       {"search_axis", vec(d.graph.axis)},
                       {"mahalanobis", jsonNumber(t.mahalanobis)},
                       {"width_m", jsonNumber(t.width)},
                       {"distance_m", jsonNumber(t.distance)},
                       {"fruit_top", vec(t.fruit_top)},
                       {"cluster_voxels", cluster_voxels}});
  }
  json j{{"input", input},
         {"up", vec(trace.up)},
         {"targets", targets},
         {"rejected", rejected},
         {"timings_ms", timingsJson(trace.timings)}};
  return dumpJson(j, 2);
}

namespace {
// The stem fitted around a target (cut_search "trace"); found false with the
// reason otherwise, and for the paper's method, which fits none.
json stemJson(const StemModel& stem) {
  if (!stem.found) return {{"found", false}, {"reason", stem.reason}};
  return {{"found", true},
          {"point", vec(stem.point)},
          {"direction", vec(stem.direction)},
          {"radius", jsonNumber(stem.radius)},
          {"length", jsonNumber(stem.length)},
          {"inliers", stem.inliers}};
}
}  // namespace

std::string traceJson(const Trace& trace, const std::string& input) {
  json sparse = json::array();
  for (int v = 0; v < trace.sparse.size(); ++v) {
    const Rgb& c = trace.sparse.meanColor(v);
    sparse.push_back({{"coord", ivec(trace.sparse.coord(v))},
                      {"points", trace.sparse.pointCount(v)},
                      {"rgb", json::array({c[0], c[1], c[2]})},
                      {"tomato", trace.sparse_is_tomato[v] != 0},
                      {"cluster", trace.sparse_cluster[v]}});
  }
  json dense = json::array();
  for (int v = 0; v < trace.dense.size(); ++v)
    dense.push_back({{"coord", ivec(trace.dense.coord(v))},
                     {"points", trace.dense.pointCount(v)},
                     {"tomato", trace.dense_is_tomato[v] != 0}});
  json clusters = json::array();
  for (const auto& c : trace.clusters)
    clusters.push_back({{"sparse_voxels", c.sparse_voxels},
                        {"centroid", vec(c.centroid)},
                        {"fruit_top", vec(c.fruit_top)},
                        {"fruit_top_point", c.fruit_top_point}});
  json targets = json::array();
  for (const TargetTrace& t : trace.targets) {
    json directions = json::array();
    for (const DirectionTrace& d : t.directions) {
      json nodes = json::array();
      for (std::size_t i = 0; i < d.graph.nodes.size(); ++i) {
        const SliceNode& n = d.graph.nodes[i];
        nodes.push_back({{"slice", n.slice},
                         {"voxels", n.voxels},
                         {"center", vec(n.center)},
                         {"w", jsonNumber(n.width)},
                         {"d", jsonNumber(n.distance)},
                         {"D", jsonNumber(n.mahalanobis)},
                         {"role", roleName(d.node_roles[i])}});
      }
      json edges = json::array();
      for (const auto& [a, b] : d.graph.edges) edges.push_back({a, b});
      directions.push_back({{"name", d.name},
                            {"axis", vec(d.graph.axis)},
                            {"width_axis", vec(d.graph.width_axis)},
                            {"slice_thickness", jsonNumber(d.graph.thickness)},
                            {"slice_count", d.graph.slice_count},
                            {"voxel_slice", d.graph.voxel_slice},
                            {"nodes", nodes},
                            {"edges", edges},
                            {"path_count", d.paths.total_paths},
                            {"longest_path_count", d.paths.longest_paths},
                            {"dropped_short_paths", d.paths.dropped_short},
                            {"paths_truncated", d.paths.truncated},
                            {"paths", d.paths.paths},
                            {"chosen_path", d.choice.path},
                            {"chosen_position", d.choice.position},
                            {"chosen_node", d.choice.node},
                            {"segment", json::array({d.choice.segment_begin, d.choice.segment_end})},
                            {"local_minima", d.choice.local_minima},
                            {"accepted", d.choice.accepted},
                            {"mahalanobis", jsonNumber(d.choice.mahalanobis)},
                            {"reason", d.choice.reason},
                            {"cutting_point", vec(d.cutting_point)}});
    }
    targets.push_back({{"cluster", t.cluster},
                       {"fruit_top", vec(t.fruit_top)},
                       {"expanded_voxels", t.expanded_voxels},
                       {"expanded_cluster_count", t.expanded_cluster_count},
                       {"stem", stemJson(t.stem)},
                       {"directions", directions},
                       {"chosen_direction", t.chosen_direction},
                       {"accepted", t.accepted},
                       {"reason", t.reason},
                       {"cutting_point", vec(t.cutting_point)},
                       {"mahalanobis", jsonNumber(t.mahalanobis)}});
  }
  const auto& s = trace.stats;
  json j{{"input", input},
         {"up", vec(trace.up)},
         {"points", trace.cloud ? trace.cloud->size() : 0},
         {"stats",
          {{"mu_w", jsonNumber(s.mu_w)},
           {"sigma_w", jsonNumber(s.sigma_w)},
           {"mu_d", jsonNumber(s.mu_d)},
           {"sigma_d", jsonNumber(s.sigma_d)}}},
         {"config", json::parse(configToJsonText(trace.config))},
         {"sparse", {{"voxel_size", jsonNumber(trace.sparse.voxelSize())}, {"voxels", sparse}}},
         {"dense", {{"voxel_size", jsonNumber(trace.dense.voxelSize())}, {"voxels", dense}}},
         {"clusters", clusters},
         {"targets", targets},
         {"timings_ms", timingsJson(trace.timings)}};
  return dumpJson(j, -1);
}

}  // namespace cutpoint
