#include "cutpoint/scene/dag_layout.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "cutpoint/pipeline/trace.h"
#include "cutpoint/scene/scene_builder.h"

namespace cutpoint::scene {

namespace {
constexpr double kMetresToMm = 1000.0;
constexpr float kOutlineScale = 1.12f;     // outline circle vs node circle
constexpr float kChosenRingScale = 1.55f;  // ring around the chosen node
constexpr int kCircleSides = 40;           // polygon resolution of node circles
constexpr double kLeftMargin = 1.6;        // layout units left of the nodes for slice numbers
constexpr double kFrameMargin = 1.0;       // layout units around the graph
constexpr double kLegendRoom = 0.30;       // fraction of the width kept free for the legend (bottom left)
constexpr double kCaptionRoom = 0.08;      // fraction of the height kept for the caption
const Color kOutline = rgb8(40, 40, 40);
const Color kPlainEdge = rgb8(165, 165, 165);  // lighter than the paths, so they stand out

int roleOf(const DirectionTrace& d, int node) {
  return node < static_cast<int>(d.node_roles.size()) ? static_cast<int>(d.node_roles[node]) : 0;
}

Structure flat(const char* name, StructureKind kind, float size, const Color& c) {
  Structure s;
  s.name = name;
  s.kind = kind;
  s.size = size;
  s.color = c;
  s.layer = Stage::Dag;
  s.pickable = false;
  return s;
}

Eigen::Vector3f at(const Eigen::Vector2d& p, float z = 0.f) {
  return {static_cast<float>(p.x()), static_cast<float>(p.y()), z};
}

// A closed circle of `sides` segments as one polyline in `s`.
void addCircle(Structure& s, const Eigen::Vector2d& c, double r, float z, const Color& color, const PickId& id) {
  std::vector<int> line;
  for (int k = 0; k <= kCircleSides; ++k) {
    const double a = 2.0 * 3.14159265358979323846 * k / kCircleSides;
    line.push_back(static_cast<int>(s.positions.size()));
    s.positions.push_back(at(c + r * Eigen::Vector2d(std::cos(a), std::sin(a)), z));
  }
  s.polylines.push_back(std::move(line));
  s.colors.push_back(color);
  s.picks.push_back(id);
}
}  // namespace

int DagLayout::nodeAt(const Eigen::Vector2d& p) const {
  int best = -1;
  double best_d = node_radius;
  for (const DagNodeLayout& n : nodes) {
    const double d = (n.position - p).norm();
    if (d <= best_d) best = n.node, best_d = d;
  }
  return best;
}

DagLayout layoutDag(const Trace& trace, int target, int direction, const DagLayoutOptions& options) {
  DagLayout out;
  out.node_radius = options.node_radius;
  if (target < 0 || target >= static_cast<int>(trace.targets.size())) return out;
  if (direction < 0) {
    SceneOptions shown;
    direction = shownDirection(trace, target, shown);
  }
  const TargetTrace& t = trace.targets[target];
  if (direction < 0 || direction >= static_cast<int>(t.directions.size())) return out;
  const DirectionTrace& d = t.directions[direction];
  const SliceGraph& g = d.graph;
  const int n = static_cast<int>(g.nodes.size());
  out.target = target;
  out.direction = direction;
  out.direction_name = d.name;
  if (n == 0) return out;

  // Rows: one per slice; within a row, nodes in the order they lie across
  // the search axis (the graph's width axis), so the picture keeps the
  // left-right sense of the cloud.
  int min_slice = g.nodes[0].slice, max_slice = g.nodes[0].slice;
  for (const SliceNode& node : g.nodes)
    min_slice = std::min(min_slice, node.slice), max_slice = std::max(max_slice, node.slice);
  std::map<int, std::vector<int>> by_slice;
  for (int i = 0; i < n; ++i) by_slice[g.nodes[i].slice].push_back(i);
  Eigen::Vector3f across = g.width_axis;
  if (!(across.norm() > 0) || !across.allFinite()) across = Eigen::Vector3f::UnitX();
  out.nodes.resize(n);
  out.rows = max_slice - min_slice + 1;
  for (auto& [slice, ids] : by_slice) {
    std::stable_sort(ids.begin(), ids.end(),
                     [&](int a, int b) { return g.nodes[a].center.dot(across) < g.nodes[b].center.dot(across); });
    const double half = (static_cast<double>(ids.size()) - 1.0) * 0.5;
    for (int k = 0; k < static_cast<int>(ids.size()); ++k) {
      const int i = ids[k];
      DagNodeLayout& l = out.nodes[i];
      const SliceNode& node = g.nodes[i];
      l.node = i;
      l.slice = node.slice;
      l.row = node.slice - min_slice;
      l.column = k;
      l.position = Eigen::Vector2d((k - half) * options.column_spacing, l.row * options.row_spacing);
      l.role = roleOf(d, i);
      l.width = node.width;
      l.distance = node.distance;
      l.mahalanobis = node.mahalanobis;
    }
  }

  // Paths: the enumerated longest ones, and the kept one.
  std::set<std::pair<int, int>> longest_edges, kept_edges;
  const int marked = std::min<int>(static_cast<int>(d.paths.paths.size()), std::max(0, options.max_paths_marked));
  for (int p = 0; p < marked; ++p) {
    const auto& path = d.paths.paths[p];
    for (std::size_t k = 0; k < path.size(); ++k) {
      if (path[k] < 0 || path[k] >= n) continue;
      out.nodes[path[k]].on_longest_path = true;
      if (k + 1 < path.size()) longest_edges.insert({path[k], path[k + 1]});
    }
  }
  const int kp = d.choice.path;
  if (kp >= 0 && kp < static_cast<int>(d.paths.paths.size())) {
    const auto& path = d.paths.paths[kp];
    for (std::size_t k = 0; k < path.size(); ++k) {
      if (path[k] < 0 || path[k] >= n) continue;
      out.kept_path.push_back(path[k]);
      out.nodes[path[k]].on_kept_path = out.nodes[path[k]].on_longest_path = true;
      if (k + 1 < path.size()) kept_edges.insert({path[k], path[k + 1]}), longest_edges.insert({path[k], path[k + 1]});
    }
  }
  if (d.choice.node >= 0 && d.choice.node < n) {
    out.chosen_node = d.choice.node;
    out.nodes[d.choice.node].chosen = true;
  }
  for (const auto& [from, to] : g.edges) {
    if (from < 0 || to < 0 || from >= n || to >= n) continue;
    DagEdgeLayout e;
    e.from = from;
    e.to = to;
    e.on_longest_path = longest_edges.count({from, to}) > 0;
    e.on_kept_path = kept_edges.count({from, to}) > 0;
    out.edges.push_back(e);
  }
  out.min = out.max = out.nodes[0].position;
  for (const DagNodeLayout& l : out.nodes)
    out.min = out.min.cwiseMin(l.position), out.max = out.max.cwiseMax(l.position);
  return out;
}

std::string dagNodeSummary(const DagLayout& layout, int node) {
  if (node < 0 || node >= static_cast<int>(layout.nodes.size())) return "";
  const DagNodeLayout& l = layout.nodes[node];
  static const char* const kRoles[] = {"other", "peduncle", "stem", "fruit", "calyx"};
  std::string flags = l.role >= 0 && l.role < 5 ? kRoles[l.role] : "other";
  if (l.on_kept_path)
    flags += ", kept path";
  else if (l.on_longest_path)
    flags += ", longest path";
  if (l.chosen) flags += ", chosen";
  char buf[192];
  std::snprintf(buf, sizeof buf, "node %d, slice %d: w %.1f mm, d %.1f mm, D %.2f (%s)", l.node, l.slice,
                l.width * kMetresToMm, l.distance * kMetresToMm, l.mahalanobis, flags.c_str());
  return buf;
}

Scene dagGraphScene(const DagLayout& layout, const DagGraphStyle& style) {
  Scene scene;
  scene.background = style.background;
  scene.up = Eigen::Vector3f::UnitY();
  scene.lighting = false;
  if (style.caption) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "Slice graph of T%d, %s direction: %zu nodes, %zu edges, %d slices", layout.target,
                  layout.direction_name.c_str(), layout.nodes.size(), layout.edges.size(), layout.rows);
    scene.caption = style.title.empty() ? std::string(buf) : style.title + "  -  " + buf;
  }
  const Color ink = palette::contrast(style.background);
  Structure edges = flat("graph_edges", StructureKind::Lines, style.edge_width, kPlainEdge);
  Structure paths = flat("graph_paths", StructureKind::Lines, style.path_width, palette::path());
  Structure kept = flat("graph_kept", StructureKind::Lines, style.kept_width, palette::keptPath());
  Structure outlines = flat("graph_outlines", StructureKind::Lines, style.outline_width, kOutline);
  Structure chosen = flat("graph_chosen", StructureKind::Lines, style.path_width, palette::cutMarker());
  Structure nodes = flat("graph_nodes", StructureKind::Discs, static_cast<float>(layout.node_radius), ink);
  nodes.pickable = true;
  nodes.disc_sides = kCircleSides;
  Structure rows = flat("graph_rows", StructureKind::Text, style.row_font_px, ink);
  // Painted back to front by depth in the SVG: edges lowest, nodes and their
  // rings above, so the z offsets order the layers.
  constexpr float kEdgeZ = -0.03f, kPathZ = -0.02f, kKeptZ = -0.01f, kNodeZ = 0.f, kRingZ = 0.01f;
  for (const DagEdgeLayout& e : layout.edges) {
    Structure& s = e.on_kept_path ? kept : e.on_longest_path ? paths : edges;
    const int first = static_cast<int>(s.positions.size());
    const float z = e.on_kept_path ? kKeptZ : e.on_longest_path ? kPathZ : kEdgeZ;
    s.positions.push_back(at(layout.nodes[e.from].position, z));
    s.positions.push_back(at(layout.nodes[e.to].position, z));
    s.polylines.push_back({first, first + 1});
    s.colors.push_back(s.color);
    s.picks.push_back({});
  }
  for (const DagNodeLayout& l : layout.nodes) {
    const PickId id{PickKind::Node, l.node, layout.target, layout.direction};
    nodes.positions.push_back(at(l.position, kNodeZ));
    nodes.normals.emplace_back(0.f, 0.f, 1.f);
    nodes.colors.push_back(palette::role(l.role));
    nodes.picks.push_back(id);
    addCircle(outlines, l.position, layout.node_radius * kOutlineScale, kRingZ, kOutline, {});
    if (l.chosen)
      addCircle(chosen, l.position, layout.node_radius * kChosenRingScale, kRingZ, palette::cutMarker(), {});
  }
  // Slice numbers left of each row.
  for (int r = 0; r < layout.rows; ++r) {
    const DagNodeLayout* any = nullptr;
    for (const DagNodeLayout& l : layout.nodes)
      if (l.row == r) any = &l;
    if (!any) continue;
    rows.positions.push_back(at(Eigen::Vector2d(layout.min.x() - kLeftMargin, any->position.y())));
    rows.texts.push_back("s" + std::to_string(any->slice));
  }
  for (Structure* s : {&edges, &paths, &kept, &nodes, &outlines, &chosen, &rows}) scene.add(std::move(*s));

  std::set<int> roles;
  for (const DagNodeLayout& l : layout.nodes) roles.insert(l.role);
  static const char* const kRoleNames[] = {"other node", "peduncle node", "stem node", "fruit node", "calyx node"};
  for (int r : roles)
    scene.legend.push_back({r >= 0 && r < 5 ? kRoleNames[r] : "node", palette::role(r), LegendSwatch::Dot});
  scene.legend.push_back({"edge (touching voxels)", kPlainEdge, LegendSwatch::Line});
  scene.legend.push_back({"longest path", palette::path(), LegendSwatch::Line});
  scene.legend.push_back({"kept path", palette::keptPath(), LegendSwatch::Line});
  if (layout.chosen_node >= 0) scene.legend.push_back({"chosen node (cut)", palette::cutMarker(), LegendSwatch::Ring});
  return scene;
}

Camera dagGraphCamera(const DagLayout& layout, double aspect) { return dagGraphCamera(layout.min, layout.max, aspect); }

Camera dagGraphCamera(const Eigen::Vector2d& min, const Eigen::Vector2d& max, double aspect) {
  Camera cam;
  cam.parallel = true;
  aspect = std::max(aspect, 1e-3);
  // The graph sits right of the legend's column and under the caption.
  const double lo_x = min.x() - kLeftMargin - kFrameMargin, hi_x = max.x() + kFrameMargin;
  const double lo_y = min.y() - kFrameMargin, hi_y = max.y() + kFrameMargin;
  const double graph_w = std::max(hi_x - lo_x, 1.0), graph_h = std::max(hi_y - lo_y, 1.0);
  // View width w, height h = w / aspect: the graph gets (1 - legend) of the
  // width and (1 - caption) of the height.
  const double w = std::max(graph_w / (1.0 - kLegendRoom), graph_h / (1.0 - kCaptionRoom) * aspect);
  const double h = w / aspect;
  // The graph centred in the part of the view right of the legend's column.
  const double cx = (lo_x + hi_x) * 0.5 - w * kLegendRoom * 0.5;
  const double cy = (lo_y + hi_y) * 0.5 + kCaptionRoom * h * 0.5;  // centred below the caption strip
  cam.focal_point = Eigen::Vector3d(cx, cy, 0);
  cam.position = Eigen::Vector3d(cx, cy, 10.0 + graph_w + graph_h);
  cam.view_up = Eigen::Vector3d(0, 1, 0);
  cam.parallel_scale = h * 0.5;
  cam.view_angle_deg = 30;
  return cam;
}

}  // namespace cutpoint::scene
