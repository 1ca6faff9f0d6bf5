// Beyond the paper (steps 4-5 of the default method): the peduncle as the
// shortest path of non-fruit voxels from the fruit to the fitted stem, tried
// junction by junction (nearest first), around a fruit-stem contact and
// across a missing voxel where it must. Each path becomes a chain of
// cross-sections and its cut (peduncle_chain.h); of the chains that hold a
// cut, the one with the longest free part wins (docs/method.md, "Traced
// peduncle").
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "cutpoint/io/cloud.h"
#include "cutpoint/pipeline/config.h"
#include "cutpoint/pipeline/cut_surroundings.h"
#include "cutpoint/pipeline/peduncle_stats.h"
#include "cutpoint/pipeline/stem_model.h"
#include "cutpoint/pipeline/trace.h"
#include "cutpoint/pipeline/voxel_grid.h"
#include "cutpoint/pipeline/voxel_neighbours.h"

namespace cutpoint {

struct PeduncleTraceInput {
  const VoxelGrid* dense = nullptr;
  // `dense`'s neighbour lists, kept across a frame's targets (listed to at
  // least config.occlusionBridgeSteps()); null: the trace lists its own.
  VoxelNeighbours* dense_neighbours = nullptr;
  const Cloud* cloud = nullptr;
  const std::vector<std::uint8_t>* dense_is_tomato = nullptr;
  std::vector<int> region;      // the target's expanded dense voxels, its cluster's first
  int cluster_voxel_count = 0;  // the first this many of `region` are the cluster's
  Eigen::Vector3f fruit_top = Eigen::Vector3f::Zero();
  Eigen::Vector3f up = Eigen::Vector3f(0, -1, 0);
  Eigen::Vector3f view_axis = Eigen::Vector3f::UnitZ();
  // The organized cloud's pinhole, where the far steps run (else not valid):
  // far nodes' widths are read in pixels too (far_width_pixels).
  PixelProjection projection;
};

// Fills a DirectionTrace named "traced": the chain graph, its one path, the
// node roles and the choice (accepted, or the reason it is not).
DirectionTrace tracePeduncle(const PeduncleTraceInput& in, const StemModel& stem, const PeduncleStats& stats,
                             const DetectorConfig& config, std::uint32_t seed);

}  // namespace cutpoint
