// Layers of the graph stages: slices, the DAG, the longest paths and the cut.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "cutpoint/pipeline/trace.h"
#include "cutpoint/scene/scene_layers.h"

namespace cutpoint::scene::layers {

namespace {
constexpr int kGraphPriority = 2;
constexpr int kCutPriority = 3;
constexpr float kKeptNodeScale = 1.3f;    // kept-path spheres vs DAG node spheres
constexpr float kChosenNodeScale = 2.0f;  // the chosen node among them
constexpr float kPlaneOpacity = 0.18f;
constexpr float kMinPlaneHalfSize = 0.01f;  // metres
// Translucent enough that the peduncle shows through; the rim outlines it.
constexpr float kCutPlaneOpacity = 0.4f;
constexpr float kSearchAxisWidth = 3.f, kEdgeWidth = 2.5f, kPathWidth = 2.f, kKeptWidth = 5.f;
constexpr float kCutRingWidth = 3.f, kCutRimWidth = 2.f;
constexpr int kCutRingSides = 40;
constexpr float kPi = 3.14159265358979f;
constexpr float kLabelFontSize = 14.f;

struct Shown {
  int target;
  int direction;
  const DirectionTrace* trace;
};
std::vector<Shown> shownDirections(const Trace& trace, const SceneOptions& options) {
  std::vector<Shown> out;
  for (int t : shownTargets(trace, options)) {
    const int d = shownDirection(trace, t, options);
    if (d >= 0) out.push_back({t, d, &trace.targets[t].directions[d]});
  }
  return out;
}

// One voxel across (the paper draws nodes no bigger than the voxels they
// stand for), so the edges between them stay visible.
float nodeGlyphSize(const Trace& trace, const SliceGraph& g, const SceneOptions& options) {
  return std::max(g.thickness, trace.dense.voxelSize()) * options.dag_node_scale;
}

// A closed polyline around `centre` in the plane normal to `normal`.
void addRing(Structure& s, const Eigen::Vector3f& center, const Eigen::Vector3f& normal, float radius, int sides,
             const Color& c, const PickId& id) {
  const Eigen::Vector3f n = normal.normalized();
  const Eigen::Vector3f u = n.unitOrthogonal(), v = n.cross(u);
  std::vector<int> line;
  for (int k = 0; k <= sides; ++k) {
    const float a = 2.f * kPi * static_cast<float>(k) / static_cast<float>(sides);
    line.push_back(static_cast<int>(s.positions.size()));
    s.positions.push_back(center + radius * (std::cos(a) * u + std::sin(a) * v));
  }
  s.polylines.push_back(std::move(line));
  s.colors.push_back(c);
  s.picks.push_back(id);
}

int roleOf(const DirectionTrace& d, int node) {
  return node < static_cast<int>(d.node_roles.size()) ? static_cast<int>(d.node_roles[node]) : 0;
}

// A polyline of node centres in `s`, with the given colour and pick.
void addPolyline(Structure& s, const SliceGraph& g, const std::vector<int>& nodes, const Color& c, const PickId& id) {
  std::vector<int> line;
  for (int n : nodes) {
    if (n < 0 || n >= static_cast<int>(g.nodes.size())) continue;
    line.push_back(static_cast<int>(s.positions.size()));
    s.positions.push_back(g.nodes[n].center);
  }
  if (line.size() < 2) return;
  s.polylines.push_back(std::move(line));
  s.colors.push_back(c);
  s.picks.push_back(id);
}
}  // namespace

std::vector<Structure> slices(const Trace& trace, const SceneOptions& options) {
  const VoxelGrid& grid = trace.dense;
  Structure voxels =
      makeStructure("slices", StructureKind::Cubes, grid.voxelSize() * options.voxel_scale, kGraphPriority);
  Structure planes = makeStructure("slice_planes", StructureKind::Discs, 0.f, kGraphPriority - 1);
  planes.disc_sides = 4;
  planes.opacity = kPlaneOpacity;
  planes.pickable = false;
  planes.sizes.clear();
  Structure axis = makeStructure("search_axis", StructureKind::Lines, kSearchAxisWidth, kGraphPriority);
  axis.pickable = false;

  for (const Shown& shown : shownDirections(trace, options)) {
    const SliceGraph& g = shown.trace->graph;
    const Eigen::Vector3f a = g.axis.normalized();
    if (!a.allFinite()) continue;
    // Voxels by slice; per slice the mean position along the axis (for planes).
    std::map<int, std::pair<double, int>> along;  // slice -> (sum of a.p, count)
    Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
    int count = 0;
    for (int n = 0; n < static_cast<int>(g.nodes.size()); ++n)
      for (int v : g.nodes[n].voxels) {
        if (v < 0 || v >= grid.size()) continue;
        const Eigen::Vector3f p = grid.center(v);
        voxels.positions.push_back(p);
        voxels.colors.push_back(palette::slice(g.nodes[n].slice));
        voxels.picks.push_back({PickKind::DenseVoxel, v, shown.target, shown.direction});
        auto& acc = along[g.nodes[n].slice];
        acc.first += a.dot(p);
        acc.second += 1;
        centroid += p;
        ++count;
      }
    if (count == 0) continue;
    centroid /= static_cast<float>(count);
    float half = kMinPlaneHalfSize;
    for (int i = voxels.elementCount() - count; i < voxels.elementCount(); ++i) {
      const Eigen::Vector3f off = voxels.positions[i] - centroid;
      half = std::max(half, (off - a * a.dot(off)).norm());
    }
    const int every = std::max(1, static_cast<int>(std::ceil(static_cast<double>(along.size()) /
                                                             double(std::max(1, options.max_slice_planes)))));
    int k = 0;
    for (const auto& [slice, acc] : along) {
      if (k++ % every) continue;
      const float offset = static_cast<float>(acc.first / acc.second) - a.dot(centroid);
      planes.positions.push_back(centroid + a * offset);
      planes.normals.push_back(a);
      planes.colors.push_back(palette::slice(slice));
      planes.sizes.push_back(half);
    }
    // The search direction, from the fruit top over the sliced extent.
    const TargetTrace& target = trace.targets[shown.target];
    const float length = std::max(static_cast<float>(g.slice_count) * g.thickness, 2.f * half);
    const int first = static_cast<int>(axis.positions.size());
    axis.positions.push_back(target.fruit_top);
    axis.positions.push_back(target.fruit_top + a * length);
    axis.polylines.push_back({first, first + 1});
    axis.colors.push_back(rgb8(0, 0, 0));
  }
  return {voxels, planes, axis};
}

std::vector<Structure> dag(const Trace& trace, const SceneOptions& options) {
  const VoxelGrid& grid = trace.dense;
  Structure voxels =
      makeStructure("dag_voxels", StructureKind::Cubes, grid.voxelSize() * options.voxel_scale, kGraphPriority - 1);
  voxels.opacity = options.dag_voxel_opacity;
  voxels.visible = options.dag_voxel_opacity > 0.f;
  Structure nodes = makeStructure("dag_nodes", StructureKind::Spheres, 0.f, kGraphPriority + 1);
  Structure edges = makeStructure("dag_edges", StructureKind::Lines, kEdgeWidth, kGraphPriority);
  edges.pickable = false;
  const double max_d = trace.config.peduncle_max_mahalanobis;

  for (const Shown& shown : shownDirections(trace, options)) {
    const SliceGraph& g = shown.trace->graph;
    const float glyph = nodeGlyphSize(trace, g, options);
    const int base = static_cast<int>(edges.positions.size());
    for (int n = 0; n < static_cast<int>(g.nodes.size()); ++n) {
      const SliceNode& node = g.nodes[n];
      const Color c = options.dag_coloring == DagColoring::Role ? palette::role(roleOf(*shown.trace, n))
                                                                : palette::mahalanobis(node.mahalanobis, max_d);
      nodes.positions.push_back(node.center);
      nodes.colors.push_back(c);
      nodes.sizes.push_back(glyph);
      nodes.picks.push_back({PickKind::Node, n, shown.target, shown.direction});
      edges.positions.push_back(node.center);
      if (voxels.visible)
        for (int v : node.voxels)
          if (v >= 0 && v < grid.size()) {
            voxels.positions.push_back(grid.center(v));
            voxels.colors.push_back(c);
            voxels.picks.push_back({PickKind::Node, n, shown.target, shown.direction});
          }
    }
    const int node_count = static_cast<int>(g.nodes.size());
    for (const auto& [from, to] : g.edges) {
      if (from < 0 || to < 0 || from >= node_count || to >= node_count) continue;
      edges.polylines.push_back({base + from, base + to});
      edges.colors.push_back(palette::edge());
      edges.picks.push_back({});
    }
  }
  return {voxels, nodes, edges};
}

std::vector<Structure> paths(const Trace& trace, const SceneOptions& options) {
  Structure all = makeStructure("paths", StructureKind::Lines, kPathWidth, kGraphPriority);
  Structure kept = makeStructure("kept_path", StructureKind::Lines, kKeptWidth, kGraphPriority + 1);
  Structure kept_nodes = makeStructure("kept_nodes", StructureKind::Spheres, 0.f, kGraphPriority + 2);
  for (const Shown& shown : shownDirections(trace, options)) {
    const DirectionTrace& d = *shown.trace;
    const int drawn = std::min<int>(static_cast<int>(d.paths.paths.size()), std::max(0, options.max_paths_drawn));
    for (int p = 0; p < drawn; ++p)
      addPolyline(all, d.graph, d.paths.paths[p], palette::path(), {PickKind::Path, p, shown.target, shown.direction});
    const int kp = d.choice.path;
    if (kp < 0 || kp >= static_cast<int>(d.paths.paths.size())) continue;
    addPolyline(kept, d.graph, d.paths.paths[kp], palette::keptPath(),
                {PickKind::Path, kp, shown.target, shown.direction});
    const float glyph = nodeGlyphSize(trace, d.graph, options) * kKeptNodeScale;
    for (int n : d.paths.paths[kp]) {
      if (n < 0 || n >= static_cast<int>(d.graph.nodes.size())) continue;
      kept_nodes.positions.push_back(d.graph.nodes[n].center);
      kept_nodes.colors.push_back(palette::role(roleOf(d, n)));
      kept_nodes.sizes.push_back(n == d.choice.node ? glyph * kChosenNodeScale : glyph);
      kept_nodes.picks.push_back({PickKind::Node, n, shown.target, shown.direction});
    }
  }
  return {all, kept, kept_nodes};
}

std::vector<Structure> cut(const Trace& trace, const SceneOptions& options) {
  Structure planes = makeStructure("cut_planes", StructureKind::Discs, options.cut_disc_radius, kCutPriority);
  planes.opacity = kCutPlaneOpacity;
  Structure rims = makeStructure("cut_plane_outlines", StructureKind::Lines, kCutRimWidth, kCutPriority);
  rims.pickable = false;
  rims.on_top = true;  // the plane's rim and the ring show through leaves in front
  Structure rings = makeStructure("cut_rings", StructureKind::Lines, kCutRingWidth, kCutPriority + 1);
  rings.on_top = true;
  Structure markers = makeStructure("cut_markers", StructureKind::Markers, options.cut_marker_size, kCutPriority + 1);
  Structure labels = makeStructure("target_labels", StructureKind::Text, kLabelFontSize, kCutPriority);
  labels.visible = options.target_labels;
  labels.pickable = false;
  labels.place_labels = true;
  char text[96];
  int rejected = 0;
  for (int t : shownTargets(trace, options)) rejected += !trace.targets[t].accepted;
  const bool label_rejected = rejected <= options.max_rejected_labels;
  // Accepted targets first: they get the label spots nearest their anchors.
  std::vector<int> order = shownTargets(trace, options);
  std::stable_partition(order.begin(), order.end(), [&](int t) { return trace.targets[t].accepted; });
  for (int t : order) {
    const TargetTrace& target = trace.targets[t];
    const int d = target.chosen_direction;
    if (target.accepted && d >= 0 && d < static_cast<int>(target.directions.size())) {
      const PickId id{PickKind::CuttingPoint, t, t, d};
      const Eigen::Vector3f normal = target.directions[d].graph.axis.normalized();
      const float peduncle_radius = std::max(0.f, target.width) * 0.5f;
      const float plane_radius = std::max(options.cut_disc_radius, options.cut_plane_scale * peduncle_radius);
      planes.positions.push_back(target.cutting_point);
      planes.normals.push_back(normal);
      planes.colors.push_back(palette::cutPlane());
      planes.sizes.push_back(plane_radius);
      planes.picks.push_back(id);
      addRing(rims, target.cutting_point, normal, plane_radius, planes.disc_sides, palette::cutPlaneOutline(), {});
      addRing(rings, target.cutting_point, normal,
              std::max(options.min_cut_ring_radius, options.cut_ring_scale * peduncle_radius), kCutRingSides,
              palette::cutMarker(), id);
      markers.positions.push_back(target.cutting_point);
      markers.colors.push_back(palette::cutMarker());
      markers.picks.push_back(id);
      std::snprintf(text, sizeof text, "T%d D=%.2f", t, target.mahalanobis);
      labels.positions.push_back(target.cutting_point);
    } else {
      if (!label_rejected) continue;  // a field frame has dozens: labels would hide the cloud
      std::snprintf(text, sizeof text, "T%d rejected", t);
      labels.positions.push_back(target.fruit_top);
    }
    labels.texts.emplace_back(text);
    labels.colors.push_back(palette::contrast(options.background));
  }
  return {planes, rims, rings, markers, labels};
}

}  // namespace cutpoint::scene::layers
