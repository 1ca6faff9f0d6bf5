// buildScene: the raw cloud under the stage, the overlays, the stage's own
// layer and the selection. The per-stage layers live in scene_layers.cpp.
#include "cutpoint/scene/scene_builder.h"

#include "cutpoint/pipeline/trace.h"
#include "cutpoint/scene/scene_layers.h"

namespace cutpoint::scene {

SceneOptions::SceneOptions() {
  // The raw cloud is faint under the voxel stages so their colours read, and
  // fully visible where the figure is "the cloud plus something" (sparse
  // voxels over the cloud, the cutting points on the cloud).
  raw_under_opacity.fill(0.3f);
  raw_under_opacity[stageIndex(Stage::Raw)] = 1.f;
  raw_under_opacity[stageIndex(Stage::Sparse)] = 1.f;
  raw_under_opacity[stageIndex(Stage::Cut)] = 1.f;
  layers[stageIndex(Stage::Sparse)].opacity = 0.35f;
}

int shownDirection(const Trace& trace, int target, const SceneOptions& options) {
  if (target < 0 || target >= static_cast<int>(trace.targets.size())) return -1;
  const TargetTrace& t = trace.targets[target];
  const int n = static_cast<int>(t.directions.size());
  if (options.direction >= 0) return options.direction < n ? options.direction : -1;
  if (t.chosen_direction >= 0 && t.chosen_direction < n) return t.chosen_direction;
  for (int d = 0; d < n; ++d)
    if (!t.directions[d].paths.paths.empty()) return d;
  return n > 0 ? 0 : -1;
}

namespace {

// A target as the `target` camera frames it: its fruit (the cluster's sparse
// voxels) and the kept path from the fruit to the stem with the cutting
// point. Everything expansion reached is often most of the plant, so it only
// stands in when there is no kept path.
std::vector<Bounds> targetBounds(const Trace& trace) {
  std::vector<Bounds> out;
  const float half_dense = trace.dense.voxelSize() * 0.5f;
  const float half_sparse = trace.sparse.voxelSize() * 0.5f;
  for (const TargetTrace& t : trace.targets) {
    Bounds b;
    const int d = t.chosen_direction;
    const DirectionTrace* kept = d >= 0 && d < static_cast<int>(t.directions.size()) ? &t.directions[d] : nullptr;
    if (kept && kept->choice.path >= 0 && kept->choice.path < static_cast<int>(kept->paths.paths.size())) {
      for (int n : kept->paths.paths[kept->choice.path])
        if (n >= 0 && n < static_cast<int>(kept->graph.nodes.size())) {
          b.extend(kept->graph.nodes[n].center - Eigen::Vector3f::Constant(half_dense));
          b.extend(kept->graph.nodes[n].center + Eigen::Vector3f::Constant(half_dense));
        }
    } else {
      for (int v : t.expanded_voxels) {
        if (v < 0 || v >= trace.dense.size()) continue;
        b.extend(trace.dense.center(v) - Eigen::Vector3f::Constant(half_dense));
        b.extend(trace.dense.center(v) + Eigen::Vector3f::Constant(half_dense));
      }
    }
    if (t.cluster >= 0 && t.cluster < static_cast<int>(trace.clusters.size()))
      for (int v : trace.clusters[t.cluster].sparse_voxels) {
        if (v < 0 || v >= trace.sparse.size()) continue;
        b.extend(trace.sparse.center(v) - Eigen::Vector3f::Constant(half_sparse));
        b.extend(trace.sparse.center(v) + Eigen::Vector3f::Constant(half_sparse));
      }
    b.extend(t.fruit_top);
    if (t.accepted) b.extend(t.cutting_point);
    out.push_back(b);
  }
  return out;
}

}  // namespace

Scene buildScene(const Trace& trace, Stage stage, const SceneOptions& options) {
  Scene scene;
  scene.background = options.background;
  scene.up = trace.up;
  scene.target_bounds = targetBounds(trace);
  for (int t = 0; t < static_cast<int>(trace.targets.size()) && scene.preferred_target < 0; ++t)
    if (trace.targets[t].accepted) scene.preferred_target = t;
  if (options.caption) scene.caption = stageTitle(stage);

  // At the svm stage the labelled points are the cloud itself.
  const bool svm_points = stage == Stage::Svm && !options.svm_as_voxels;
  if (stage != Stage::Raw && options.raw_under && !svm_points) {
    Structure& raw = scene.add(layers::rawCloud(trace, options));
    raw.opacity = options.raw_under_opacity[stageIndex(stage)];
    raw.layer = Stage::Raw;
  }
  for (Stage overlay : options.overlays)
    if (overlay != stage && !(overlay == Stage::Raw && stage != Stage::Raw))
      appendLayer(scene, trace, overlay, options);
  appendLayer(scene, trace, stage, options);
  if (options.selected && options.selected->valid()) appendSelection(scene, trace, *options.selected, options);
  return scene;
}

void appendLayer(Scene& scene, const Trace& trace, Stage stage, const SceneOptions& options) {
  std::vector<Structure> added;
  switch (stage) {
    case Stage::Raw:
      added.push_back(layers::rawCloud(trace, options));
      break;
    case Stage::Svm:
      added = layers::svm(trace, options);
      break;
    case Stage::Sparse:
      added = layers::sparse(trace, options);
      break;
    case Stage::Clusters:
      added = layers::clusters(trace, options);
      break;
    case Stage::Expanded:
      added = layers::expanded(trace, options);
      break;
    case Stage::Slices:
      added = layers::slices(trace, options);
      break;
    case Stage::Dag:
      added = layers::dag(trace, options);
      break;
    case Stage::Paths:
      added = layers::paths(trace, options);
      break;
    case Stage::Cut:
      added = layers::cut(trace, options);
      break;
  }
  const LayerStyle& style = options.layers[stageIndex(stage)];
  for (Structure& s : added) {
    s.layer = stage;
    s.visible = s.visible && style.visible;
    s.opacity *= style.opacity;
    scene.add(std::move(s));
  }
  if (options.legend && style.visible) mergeLegend(scene, stageLegend(trace, stage, options));
}

}  // namespace cutpoint::scene
