// The paper's previous method [20] as a baseline (`--method layers`): it
// shares the proposed method's voxels, tomato clusters, upward expansion and
// colour labels (taken from a Trace of the proposed detector) and the voxels
// its graph is built on (from growth_floor_below_top under the fruit top),
// then cuts those into horizontal layers (perpendicular to up, one slice
// thickness each) WITHOUT splitting a layer into connected components: a
// layer is one node holding every such voxel at that height, so a stem beside
// the peduncle widens it. Only the vertical direction (up itself, not turned
// by the end-effector angle) is searched. The layers form one chain from the
// fruit top upwards, judged by exactly the proposed method's code: widths
// along the same width axis and D(n) (measureNodes), roles (classifyNodes: a
// layer with a tomato-coloured voxel is fruit, one wider than mu_w + k sigma_w
// is stem) and the choice on the fruit-to-stem stretch (choosePathNode: first
// local minimum by hill climbing that is a peduncle layer).
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "cutpoint/pipeline/cut_selection.h"
#include "cutpoint/pipeline/slice_graph.h"
#include "cutpoint/pipeline/trace.h"

namespace cutpoint {

struct LayersTarget {
  int cluster = -1;
  Eigen::Vector3f fruit_top = Eigen::Vector3f::Zero();
  // nodes[i] is the i-th non-empty layer from the lowest, with width,
  // distance and D measured; edges chain layer i to layer i + 1.
  SliceGraph layers;
  std::vector<NodeRole> layer_roles;  // classifyNodes of each layer
  PathChoice choice;                  // over the one path through every layer
  bool accepted = false;
  std::string reason;                                       // why rejected
  Eigen::Vector3f cutting_point = Eigen::Vector3f::Zero();  // centre of the chosen layer
  double mahalanobis = 0;
  float width = 0, distance = 0;
};

struct LayersResult {
  Eigen::Vector3f up = Eigen::Vector3f(0, -1, 0);
  std::vector<LayersTarget> targets;  // one per trace target, same order
  double layers_ms = 0;               // time of the baseline's own steps
};

// One target: `voxels` are dense ids (what the proposed graph is built on);
// `dense_is_tomato` is the colour label per dense voxel (empty: none is).
LayersTarget layersForTarget(const VoxelGrid& dense, const Cloud& cloud,
                             const std::vector<std::uint8_t>& dense_is_tomato, const std::vector<int>& voxels,
                             const Eigen::Vector3f& fruit_top, const Eigen::Vector3f& up, const PeduncleStats& stats,
                             const DetectorConfig& config, std::uint32_t seed);

// Every target of a proposed-method trace.
LayersResult runLayersBaseline(const Trace& trace);

// The `cutpoint detect` JSON shape (docs/format.md "Detect output") for the
// baseline's result (plus
// "method": "layers" and per-target layer details); `input` names the file.
std::string layersDetectionJson(const Trace& trace, const LayersResult& result, const std::string& input);

}  // namespace cutpoint
