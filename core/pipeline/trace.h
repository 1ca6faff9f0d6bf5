// Every intermediate result of one detection, kept for the studio, the
// figures and the tests. The pipeline fills it; nobody else recomputes it.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cutpoint/io/cloud.h"
#include "cutpoint/pipeline/config.h"
#include "cutpoint/pipeline/cut_selection.h"
#include "cutpoint/pipeline/cut_surroundings.h"
#include "cutpoint/pipeline/peduncle_stats.h"
#include "cutpoint/pipeline/slice_graph.h"
#include "cutpoint/pipeline/stem_model.h"
#include "cutpoint/pipeline/tomato_clusters.h"
#include "cutpoint/pipeline/voxel_grid.h"

namespace cutpoint {

struct DirectionTrace {
  std::string name;  // "vertical", "horizontal+", "horizontal-"
  SliceGraph graph;  // over the target's expanded voxels
  PathSet paths;
  std::vector<NodeRole> node_roles;  // per graph node
  PathChoice choice;
  Eigen::Vector3f cutting_point = Eigen::Vector3f::Zero();  // centre of the chosen node
};

struct TargetTrace {
  int cluster = -1;
  Eigen::Vector3f fruit_top = Eigen::Vector3f::Zero();  // the cluster's, or one of its other_top_points
  int fruit_top_point = -1;                             // index into the cloud
  std::vector<int> cluster_dense_voxels;
  std::vector<int> expanded_voxels;        // dense ids; the cluster's own first
  int expanded_cluster_count = 0;          // the first this many of expanded_voxels
  StemModel stem;                          // cut_search "trace": the stem fitted around this fruit
  std::vector<DirectionTrace> directions;  // the paper's search directions, or the one "traced" chain
  int chosen_direction = -1;               // index into directions, -1 if none accepted
  bool accepted = false;
  std::string reason;  // why rejected
  Eigen::Vector3f cutting_point = Eigen::Vector3f::Zero();
  double mahalanobis = 0;
  float width = 0, distance = 0;
};

struct StageTimings {
  double voxelize = 0, classify = 0, cluster = 0, expand = 0, graph = 0, paths = 0, select = 0,
         total = 0;  // milliseconds
};

struct Trace {
  // The points the dense grid was built from: the capture, with the depths
  // of far points near the fruit smoothed (depth_smoothing.h) when any are.
  std::shared_ptr<const Cloud> cloud;
  DetectorConfig config;
  PeduncleStats stats;
  Eigen::Vector3f up = Eigen::Vector3f(0, -1, 0);
  VoxelGrid sparse;
  std::vector<std::uint8_t> sparse_is_tomato;  // SVM label per sparse voxel
  std::vector<int> sparse_cluster;             // cluster per sparse voxel, -1 none
  std::vector<TomatoCluster> clusters;
  VoxelGrid dense;                            // only where expansion can reach (around the clusters)
  std::vector<std::uint8_t> dense_is_tomato;  // SVM label per dense voxel
  std::vector<TargetTrace> targets;           // one per cluster, same order; then one per further top
  StageTimings timings;
  PixelProjection projection;  // of the organized cloud, read where the far steps run (else not valid)
};

// The `cutpoint detect` JSON (docs/format.md "Detect output"), with our extra
// keys; `input` names the file.
std::string detectionJson(const Trace& trace, const std::string& input);
// Everything in the trace, for --trace FILE.
std::string traceJson(const Trace& trace, const std::string& input);

}  // namespace cutpoint
