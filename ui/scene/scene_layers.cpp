// Layers of the first stages: the cloud, SVM labels, sparse voxels, clusters
// and the expanded dense voxels.
#include "cutpoint/scene/scene_layers.h"

#include "cutpoint/pipeline/trace.h"

namespace cutpoint::scene::layers {

namespace {
// Picking prefers the stage's elements over the faint raw cloud under them.
constexpr int kRawPriority = 0;
constexpr int kVoxelPriority = 1;
constexpr float kFruitTopMarkerScale = 0.5f;  // of SceneOptions::marker_size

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
  for (int t : shownTargets(trace, options)) {
    const int c = trace.targets[t].cluster;
    if (!validCluster(trace, c)) continue;
    const Color colour = palette::cluster(c);
    for (int v : trace.clusters[c].sparse_voxels)
      if (v >= 0 && v < grid.size()) push(s, grid.center(v), colour, {PickKind::SparseVoxel, v, t});
    push(tops, trace.clusters[c].fruit_top, colour, {PickKind::Point, trace.clusters[c].fruit_top_point, t});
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
  return {s};
}

}  // namespace cutpoint::scene::layers
