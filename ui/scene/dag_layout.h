// The slice graph of one target and search direction as the paper draws it
// (Figs. 9 and 10): one row per slice (the fruit's end at the bottom), the
// nodes of a slice side by side in the order they lie across the search
// axis, the edges between consecutive rows, the enumerated longest paths and
// the kept one marked. GUI-free: the studio's DAG panel draws it with ImGui,
// `cutpoint render --stage dag-graph` turns it into a Scene (dagGraphScene)
// for the PNG and SVG backends.
#pragma once
#include <Eigen/Core>
#include <string>
#include <vector>

#include "cutpoint/scene/camera.h"
#include "cutpoint/scene/scene.h"

namespace cutpoint {
struct Trace;
}

namespace cutpoint::scene {

struct DagLayoutOptions {
  double row_spacing = 1.0;     // layout units between two slice rows
  double column_spacing = 1.0;  // between neighbouring nodes of one row
  double node_radius = 0.32;    // circle radius, layout units
  int max_paths_marked = 300;   // enumerated paths marked as "longest" (as SceneOptions::max_paths_drawn)
};

struct DagNodeLayout {
  int node = -1;                                       // id in the direction's SliceGraph
  int slice = 0;                                       // the graph's slice index
  int row = 0;                                         // slice - the lowest slice: row 0 is drawn at the bottom
  int column = 0;                                      // rank within the row, left to right
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  // x right, y up, layout units
  int role = 0;                                        // NodeRole as int
  float width = 0.f, distance = 0.f;                   // w(n), d(n) in metres
  double mahalanobis = 0;                              // D(n)
  bool on_longest_path = false, on_kept_path = false, chosen = false;
};

struct DagEdgeLayout {
  int from = -1, to = -1;  // indices into DagLayout::nodes (== node ids)
  bool on_longest_path = false, on_kept_path = false;
};

struct DagLayout {
  int target = -1, direction = -1;
  std::string direction_name;
  std::vector<DagNodeLayout> nodes;  // nodes[i].node == i
  std::vector<DagEdgeLayout> edges;
  std::vector<int> kept_path;  // node ids, low to high
  int chosen_node = -1;
  int rows = 0;
  Eigen::Vector2d min = Eigen::Vector2d::Zero(), max = Eigen::Vector2d::Zero();  // node centres' extent
  double node_radius = 0.32;
  bool empty() const { return nodes.empty(); }
  // The node whose circle holds layout point p (nearest centre), else -1.
  int nodeAt(const Eigen::Vector2d& p) const;
};

// The graph of `direction` of `target` (-1: the direction the scene builder
// shows, see shownDirection). Empty when there is no such graph.
DagLayout layoutDag(const Trace& trace, int target, int direction = -1, const DagLayoutOptions& options = {});

// "node 5, slice 3: w 4.1 mm, d 12.0 mm, D 1.23 (peduncle, kept path, chosen)"
std::string dagNodeSummary(const DagLayout& layout, int node);

// The layout as a flat Scene in the z = 0 plane (x right, y up): node circles
// ("graph_nodes", Discs coloured by role, pick: Node), their outlines
// ("graph_outlines"), thin edges ("graph_edges"), the longest paths
// ("graph_paths"), the kept path in bold ("graph_kept"), the chosen node's
// ring ("graph_chosen"), slice numbers ("graph_rows", Text) and a legend.
struct DagGraphStyle {
  Color background{1.f, 1.f, 1.f};
  float edge_width = 1.5f, path_width = 3.f, kept_width = 7.f, outline_width = 1.5f;  // pixels
  float row_font_px = 13.f;
  bool caption = true;
  std::string title;  // caption prefix (the capture), may be empty
};
Scene dagGraphScene(const DagLayout& layout, const DagGraphStyle& style = {});
// A parallel camera looking down -z that frames the layout (with room for the
// slice numbers on the left and the legend and caption).
Camera dagGraphCamera(const DagLayout& layout, double aspect);
// The same from the extent of the node centres (e.g. of a built scene's "graph_nodes").
Camera dagGraphCamera(const Eigen::Vector2d& min, const Eigen::Vector2d& max, double aspect);

}  // namespace cutpoint::scene
