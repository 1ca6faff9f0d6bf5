// Step 5 (paper 3.5): enumerate the longest low-to-high paths by backtracking
// (bounded), then pick on each path the node at the first local minimum of the
// Mahalanobis distance with seeded randomized hill climbing, and check that
// the path passes from a peduncle node to a stem node.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "cutpoint/pipeline/config.h"
#include "cutpoint/pipeline/peduncle_stats.h"
#include "cutpoint/pipeline/slice_graph.h"

namespace cutpoint {

struct PathSet {
  double total_paths = 0;               // source-to-sink paths, counted by DP (saturates at 1e300)
  double longest_paths = 0;             // of those, how many are full length, counted by DP
  int longest_length = 0;               // nodes on a longest path
  bool truncated = false;               // enumeration hit the cap
  std::vector<std::vector<int>> paths;  // enumerated longest paths (node ids, low to high)
  double dropped_short = 0;             // source-to-sink paths that end before the top slice (DP)
};

// Longest paths within each weakly connected part of the graph: a path must
// start at a source and end on the highest slice of its part. Paths that end
// lower (calyx tips) are dropped. At most `max_paths` are enumerated; if more
// exist, the enumeration is cut and the DP longest path is always included.
PathSet enumerateLongestPaths(const SliceGraph& graph, int max_paths);

// Index of the first local minimum of `values` (exhaustive; for tests and for
// checking the randomized search).
int firstLocalMinimum(const std::vector<double>& values);

struct HillClimbResult {
  int position = -1;              // index into the sequence
  std::vector<int> local_minima;  // every distinct minimum the restarts reached, sorted
};
// The paper's search: pick a random position, move to the smallest value in a
// window of consecutive values around it, repeat until it stays; restart
// several times and keep the earliest minimum reached. Deterministic in `seed`.
HillClimbResult hillClimbFirstMinimum(const std::vector<double>& values, int window, int restarts, std::uint32_t seed);

// Fruit: holds a tomato-coloured dense voxel. Stem: wider than any peduncle
// (w > mu_w + k sigma_w). Calyx: that wide but within calyx_height above the
// fruit top. Peduncle: D(n) within the chi-square bound.
enum class NodeRole : std::uint8_t { Other = 0, Peduncle = 1, Stem = 2, Fruit = 3, Calyx = 4 };
const char* roleName(NodeRole role);

// A cut only makes sense where it separates the fruit from the stem, so on
// each path the search runs over the stretch between a fruit (or calyx) node
// and the next stem node (either order along the path), starting from the
// fruit side. This is how we read the paper's "the path must continue from the
// peduncle node to the stem node"; it also keeps the horizontal search off
// calyx sepals and the fruit-top cap, which slice into thin, near nodes.
struct PathChoice {
  int path = -1;      // index into PathSet::paths
  int position = -1;  // position of the chosen node on that path
  int node = -1;      // node id
  double mahalanobis = 0;
  bool accepted = false;
  std::string reason;                        // why it was rejected (empty when accepted)
  int segment_begin = -1, segment_end = -1;  // the fruit-to-stem stretch (positions, inclusive)
  std::vector<int> local_minima;             // positions on the chosen path
};

// `node_is_fruit[n]`: node n holds a tomato-coloured dense voxel.
std::vector<NodeRole> classifyNodes(const SliceGraph& graph, const std::vector<std::uint8_t>& node_is_fruit,
                                    const PeduncleStats& stats, const DetectorConfig& config);
// `dense` gives the stem node's voxel centroids for the clearance check.
PathChoice choosePathNode(const SliceGraph& graph, const PathSet& paths, const std::vector<NodeRole>& roles,
                          const DetectorConfig& config, std::uint32_t seed, const VoxelGrid* dense = nullptr);

}  // namespace cutpoint
