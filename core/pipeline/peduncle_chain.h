// One traced path as a chain of cross-sections (the default method's steps
// 4-5): each path voxel with the free voxels nearest to it is a node, so the
// result is the same DirectionTrace the paper's slices give (a chain graph
// from a fruit node through peduncle nodes to a stem node), which the
// studio, the figures and the curves read unchanged; and the cut on it
// (docs/method.md, "Traced peduncle"). tracePeduncle finds the paths.
#pragma once
#include <cstdint>
#include <vector>

#include "cutpoint/pipeline/peduncle_trace.h"
#include "cutpoint/pipeline/voxel_scratch.h"

namespace cutpoint {

// What a voxel of the target's region is to the trace.
enum class TraceVoxelKind : std::uint8_t { Fruit, Free, Stem, OtherFruit };

// A traced direction with nothing found yet: one cross-section per dense voxel.
DirectionTrace emptyTracedDirection(const PeduncleTraceInput& in);

// `chain`: path voxels (local ids into in.region, through `local`), from the
// attachment to the stem; `kind` per local id. The graph, its roles and the
// cut, or the reason there is none. `stem_chromaticity`: that of the
// region's stem voxels (voxel_chroma.h), the same for every chain of a
// target.
DirectionTrace evaluateChain(const PeduncleTraceInput& in, const StemModel& stem, const PeduncleStats& stats,
                             const DetectorConfig& config, std::uint32_t seed, const std::vector<TraceVoxelKind>& kind,
                             const VoxelScratch& local, const std::vector<int>& chain,
                             const Eigen::Vector3f& stem_chromaticity);

}  // namespace cutpoint
