// Step 5 (paper 3.5): enumerate the longest low-to-high paths by backtracking
// (bounded), then pick on each path the node at the first local minimum of the
// Mahalanobis distance with seeded randomized hill climbing, and check that
// the path passes from a peduncle node to a stem node.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "config.h"
#include "peduncle_stats.h"
#include "slice_graph.h"

namespace cutpoint {

struct PathSet {
  double total_paths = 0;        // source-to-sink paths, counted by DP (saturates at 1e300)
  double longest_paths = 0;      // of those, how many are full length, counted by DP
  int longest_length = 0;        // nodes on a longest path
  bool truncated = false;        // enumeration hit the cap
  std::vector<std::vector<int>> paths;  // enumerated longest paths (node ids, low to high)
  int dropped_short = 0;         // maximal paths seen that end before the top slice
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
  int position = -1;               // index into the sequence
  std::vector<int> local_minima;   // every distinct minimum the restarts reached, sorted
};
// The paper's search: pick a random position, move to the smallest value in a
// window of consecutive values around it, repeat until it stays; restart
// several times and keep the earliest minimum reached. Deterministic in `seed`.
HillClimbResult hillClimbFirstMinimum(const std::vector<double>& values, int window, int restarts,
                                      std::uint32_t seed);

enum class NodeRole : std::uint8_t { Other = 0, Peduncle = 1, Stem = 2 };

struct PathChoice {
  int path = -1;           // index into PathSet::paths
  int position = -1;       // position on that path
  int node = -1;           // node id
  double mahalanobis = 0;
  bool accepted = false;
  std::string reason;      // why it was rejected (empty when accepted)
  std::vector<int> local_minima;  // positions on the chosen path
};

NodeRole classifyNode(const SliceNode& node, const PeduncleStats& stats, const DetectorConfig& c);
PathChoice choosePathNode(const SliceGraph& graph, const PathSet& paths, const PeduncleStats& stats,
                          const DetectorConfig& config, std::uint32_t seed);

}  // namespace cutpoint
