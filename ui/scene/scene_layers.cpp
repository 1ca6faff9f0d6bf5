// Layers of the first stages: the cloud, SVM labels, sparse voxels, clusters
// and the expanded dense voxels.
#include "cutpoint/scene/scene_layers.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>
#include <set>

#include "cutpoint/pipeline/geometry.h"
#include "cutpoint/pipeline/trace.h"

namespace cutpoint::scene::layers {

namespace {
// Picking prefers the stage's elements over the faint raw cloud under them.
constexpr int kRawPriority = 0;
constexpr int kVoxelPriority = 1;
constexpr float kFruitTopMarkerScale = 0.5f;  // of SceneOptions::marker_size
constexpr float kFittedStemWidth = 2.f;       // pixels

Color fromRgb(const Rgb& c) { return rgb8(c[0], c[1], c[2]); }

void push(Structure& s, const Eigen::Vector3f& p, const Color& c, const PickId& id) {
  s.positions.push_back(p);
  s.colors.push_back(c);
  s.picks.push_back(id);
}

bool validCluster(const Trace& trace, int cluster) {
  return cluster >= 0 && cluster < static_cast<int>(trace.clusters.size());
}
}  // namespace

std::vector<int> shownTargets(const Trace& trace, const SceneOptions& options) {
  std::vector<int> out;
  const int n = static_cast<int>(trace.targets.size());
  if (options.target >= 0) {
    if (options.target < n) out.push_back(options.target);
    return out;
  }
  for (int i = 0; i < n; ++i) out.push_back(i);
  return out;
}

Structure rawCloud(const Trace& trace, const SceneOptions& options) {
  Structure s = makeStructure("raw", StructureKind::Points, options.point_size, kRawPriority);
  if (!trace.cloud) return s;
  const Cloud& cloud = *trace.cloud;
  s.positions.reserve(cloud.size());
  s.colors.reserve(cloud.size());
  s.picks.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!isFinitePoint(cloud.points[i])) continue;
    push(s, cloud.points[i], fromRgb(cloud.colors[i]), {PickKind::Point, static_cast<int>(i)});
  }
  return s;
}

std::vector<Structure> svm(const Trace& trace, const SceneOptions& options) {
  const VoxelGrid& grid = trace.sparse;
  const auto labelColor = [&](int v) {
    const bool tomato = v >= 0 && v < static_cast<int>(trace.sparse_is_tomato.size()) && trace.sparse_is_tomato[v];
    return tomato ? palette::tomato() : palette::notTomato();
  };
  if (options.svm_as_voxels) {
    Structure s = makeStructure("svm", StructureKind::Cubes, grid.voxelSize() * options.voxel_scale, kVoxelPriority);
    for (int v = 0; v < grid.size(); ++v) push(s, grid.center(v), labelColor(v), {PickKind::SparseVoxel, v});
    return {s};
  }
  // Every finite point in the label of the sparse voxel holding it; points
  // whose voxel was dropped (too few points) keep a pale "unlabelled" grey.
  Structure s = makeStructure("svm", StructureKind::Points, options.point_size, kVoxelPriority);
  if (!trace.cloud) return {s};
  const Cloud& cloud = *trace.cloud;
  std::vector<int> voxel_of(cloud.size(), -1);
  for (int v = 0; v < grid.size(); ++v)
    for (const int* p = grid.pointsBegin(v); p != grid.pointsEnd(v); ++p)
      if (*p >= 0 && *p < static_cast<int>(cloud.size())) voxel_of[*p] = v;
  const Color unlabelled = rgb8(225, 225, 225);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!isFinitePoint(cloud.points[i])) continue;
    const int v = voxel_of[i];
    push(s, cloud.points[i], v >= 0 ? labelColor(v) : unlabelled, {PickKind::Point, static_cast<int>(i)});
  }
  return {s};
}

std::vector<Structure> sparse(const Trace& trace, const SceneOptions& options) {
  const VoxelGrid& grid = trace.sparse;
  Structure s = makeStructure("sparse", StructureKind::Cubes, grid.voxelSize() * options.voxel_scale, kVoxelPriority);
  for (int v = 0; v < grid.size(); ++v) push(s, grid.center(v), fromRgb(grid.meanColor(v)), {PickKind::SparseVoxel, v});
  return {s};
}

std::vector<Structure> clusters(const Trace& trace, const SceneOptions& options) {
  const VoxelGrid& grid = trace.sparse;
  Structure s = makeStructure("clusters", StructureKind::Cubes, grid.voxelSize() * options.voxel_scale, kVoxelPriority);
  Structure tops = makeStructure("fruit_tops", StructureKind::Markers, options.marker_size * kFruitTopMarkerScale,
                                 kVoxelPriority + 1);
  std::vector<char> drawn(trace.clusters.size(), 0);
  for (int t : shownTargets(trace, options)) {
    const int c = trace.targets[t].cluster;
    if (!validCluster(trace, c)) continue;
    const Color color = palette::cluster(c);
    // A cluster with further tops has several targets: its voxels once.
    if (!drawn[c])
      for (int v : trace.clusters[c].sparse_voxels)
        if (v >= 0 && v < grid.size()) push(s, grid.center(v), color, {PickKind::SparseVoxel, v, t});
    drawn[c] = 1;
    // A cluster's further tops are targets of their own (second_top_min_distance).
    const TargetTrace& target = trace.targets[t];
    const bool own_top = target.fruit_top_point >= 0;
    push(tops, own_top ? target.fruit_top : trace.clusters[c].fruit_top, color,
         {PickKind::Point, own_top ? target.fruit_top_point : trace.clusters[c].fruit_top_point, t});
  }
  return {s, tops};
}

std::vector<Structure> expanded(const Trace& trace, const SceneOptions& options) {
  const VoxelGrid& grid = trace.dense;
  Structure s = makeStructure("expanded", StructureKind::Cubes, grid.voxelSize() * options.voxel_scale, kVoxelPriority);
  for (int t : shownTargets(trace, options)) {
    const TargetTrace& target = trace.targets[t];
    const Color own = palette::cluster(target.cluster);
    const Color grown = palette::grown(own);
    for (std::size_t i = 0; i < target.expanded_voxels.size(); ++i) {
      const int v = target.expanded_voxels[i];
      if (v < 0 || v >= grid.size()) continue;
      const bool is_own = static_cast<int>(i) < target.expanded_cluster_count;
      push(s, grid.center(v), is_own ? own : grown, {PickKind::DenseVoxel, v, t});
    }
  }
  return {s, fittedStems(trace, options)};
}

Structure fittedStems(const Trace& trace, const SceneOptions& options) {
  Structure s = makeStructure("fitted_stems", StructureKind::Lines, kFittedStemWidth, kVoxelPriority);
  s.pickable = false;
  for (int t : shownTargets(trace, options)) {
    const StemModel& stem = trace.targets[t].stem;
    if (!stem.found) continue;
    // The axis over the inliers' extent, and the two outlines the camera
    // sees, a radius to either side across the line of sight.
    const Eigen::Vector3f half = stem.direction * (0.5f * stem.length);
    const Eigen::Vector3f across = stem.direction.cross(kViewAxis).normalized() * stem.radius;
    for (const Eigen::Vector3f& offset : {Eigen::Vector3f::Zero().eval(), across, (-across).eval()}) {
      const int first = static_cast<int>(s.positions.size());
      s.positions.push_back(stem.point + offset - half);
      s.positions.push_back(stem.point + offset + half);
      s.polylines.push_back({first, first + 1});
      s.colors.push_back(palette::role(static_cast<int>(NodeRole::Stem)));
    }
  }
  return s;
}

}  // namespace cutpoint::scene::layers

namespace cutpoint::scene {

namespace {
constexpr int kMaxClusterEntries = 6;  // more clusters than this share one "..." row
constexpr int kRoleCount = 5;          // NodeRole values
const char* const kRoleLabels[kRoleCount] = {"other node", "peduncle node", "stem node", "fruit node", "calyx node"};

std::set<int> shownRoles(const Trace& trace, const SceneOptions& options) {
  std::set<int> roles;
  for (int t : layers::shownTargets(trace, options)) {
    const int d = shownDirection(trace, t, options);
    if (d < 0) continue;
    for (NodeRole r : trace.targets[t].directions[d].node_roles) roles.insert(static_cast<int>(r));
  }
  return roles;
}
}  // namespace

void mergeLegend(Scene& scene, const std::vector<LegendEntry>& entries) {
  for (const LegendEntry& e : entries)
    if (std::none_of(scene.legend.begin(), scene.legend.end(),
                     [&](const LegendEntry& have) { return have.label == e.label; }))
      scene.legend.push_back(e);
}

std::vector<LegendEntry> stageLegend(const Trace& trace, Stage stage, const SceneOptions& options) {
  std::vector<LegendEntry> out;
  char buf[96];
  switch (stage) {
    case Stage::Raw:
    case Stage::Sparse:  // the cloud's own colours: nothing to explain
      break;
    case Stage::Svm:
      out.push_back({"tomato (SVM)", palette::tomato()});
      out.push_back({"other (SVM)", palette::notTomato()});
      if (!options.svm_as_voxels) out.push_back({"too few points to label", rgb8(225, 225, 225)});
      break;
    case Stage::Clusters: {
      int shown = 0;
      for (int t : layers::shownTargets(trace, options)) {
        const int c = trace.targets[t].cluster;
        if (c < 0) continue;
        if (++shown > kMaxClusterEntries) {
          out.push_back({"... one colour per cluster", palette::cluster(c)});
          break;
        }
        std::snprintf(buf, sizeof buf, "cluster %d (T%d)", c, t);
        out.push_back({buf, palette::cluster(c)});
      }
      out.push_back({"fruit top", palette::contrast(options.background), LegendSwatch::Dot});
      break;
    }
    case Stage::Expanded: {
      // In the first shown target's colour, so a figure of one target has
      // its own swatch.
      const std::vector<int> shown = layers::shownTargets(trace, options);
      const Color own = palette::cluster(shown.empty() ? 0 : std::max(trace.targets[shown.front()].cluster, 0));
      out.push_back({"cluster's own voxels", own});
      out.push_back({"grown voxels (lighter)", palette::grown(own)});
      if (std::any_of(shown.begin(), shown.end(), [&](int t) { return trace.targets[t].stem.found; }))
        out.push_back(
            {"fitted stem: axis and outline", palette::role(static_cast<int>(NodeRole::Stem)), LegendSwatch::Line});
      break;
    }
    case Stage::Slices:
      out.push_back({"a slice (colours cycle every 8)", palette::slice(0)});
      out.push_back({"the next slice", palette::slice(1)});
      out.push_back({"search direction", rgb8(0, 0, 0), LegendSwatch::Line});
      break;
    case Stage::Dag:
      if (options.dag_coloring == DagColoring::Role) {
        for (int r : shownRoles(trace, options))
          if (r >= 0 && r < kRoleCount) out.push_back({kRoleLabels[r], palette::role(r), LegendSwatch::Dot});
      } else {
        const double max_d = trace.config.peduncle_max_mahalanobis;
        out.push_back({"D = 0", palette::mahalanobis(0, max_d), LegendSwatch::Dot});
        std::snprintf(buf, sizeof buf, "D = %.1f", max_d * 0.5);
        out.push_back({buf, palette::mahalanobis(max_d * 0.5, max_d), LegendSwatch::Dot});
        std::snprintf(buf, sizeof buf, "D >= %.1f (peduncle limit)", max_d);
        out.push_back({buf, palette::mahalanobis(max_d, max_d), LegendSwatch::Dot});
      }
      out.push_back({"edge", palette::edge(), LegendSwatch::Line});
      break;
    case Stage::Paths:
      out.push_back({"longest paths", palette::path(), LegendSwatch::Line});
      out.push_back({"kept path (nodes by role)", palette::keptPath(), LegendSwatch::Line});
      break;
    case Stage::Cut:
      out.push_back({"cutting point (ring ~ peduncle width)", palette::cutMarker(), LegendSwatch::Ring});
      out.push_back({"scissors' plane", palette::cutPlane()});
      break;
  }
  return out;
}

}  // namespace cutpoint::scene
