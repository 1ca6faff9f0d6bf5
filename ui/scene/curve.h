// The Mahalanobis curve of one target and direction: D(n), w(n), d(n) along
// the kept path, its local minima, the chosen node and the mu/sigma bands.
// Plain data (no VTK) so the studio can draw it with ImGui and `cutpoint
// render --stage curve` with VTK charts (curve_chart.h).
#pragma once
#include <string>
#include <vector>

namespace cutpoint {
struct Trace;
}

namespace cutpoint::scene {

struct CurveData {
  int target = -1;
  int direction = -1;                        // index into the target's directions
  std::string direction_name;                // "vertical", ...
  int path = -1;                             // index into that direction's PathSet::paths
  std::vector<int> nodes;                    // node ids along the path, low to high
  std::vector<int> slices;                   // their slice indices
  std::vector<double> mahalanobis;           // D(n)
  std::vector<double> width_mm;              // w(n)
  std::vector<double> distance_mm;           // d(n)
  std::vector<int> local_minima;             // positions on the path
  int chosen = -1;                           // position of the chosen node, -1 if none
  int segment_begin = -1, segment_end = -1;  // the fruit-to-stem stretch searched (positions)
  double mu_w_mm = 0, sigma_w_mm = 0, mu_d_mm = 0, sigma_d_mm = 0;
  double max_mahalanobis = 0;  // the peduncle threshold of the config
  bool accepted = false;
  std::string reason;  // why the direction was rejected
  bool empty() const { return nodes.empty(); }
};

// direction -1: the target's chosen direction, else its first with a path.
// The path is the choice's path, else the first enumerated one. Throws
// std::out_of_range for a target or direction that does not exist.
CurveData curveFor(const Trace& trace, int target, int direction = -1);
// One curve per direction of the target (for side-by-side plots).
std::vector<CurveData> curvesFor(const Trace& trace, int target);
// The first accepted target, else the first target with any path, else -1.
int defaultCurveTarget(const Trace& trace);

}  // namespace cutpoint::scene
