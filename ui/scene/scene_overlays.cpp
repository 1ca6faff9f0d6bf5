// Overlays that are not a pipeline stage: the selection highlight, the
// ground truth, and the RGB scatter of the SVM (paper Fig. 5).
#include <algorithm>

#include "cutpoint/io/ground_truth.h"
#include "cutpoint/pipeline/color_model.h"
#include "cutpoint/pipeline/trace.h"
#include "cutpoint/scene/scene_builder.h"

namespace cutpoint::scene {

namespace {
constexpr int kOverlayPriority = 10;
constexpr float kSelectionVoxelScale = 1.25f;
constexpr float kSelectionOpacity = 0.6f;
constexpr float kSelectionLineWidth = 7.f;
constexpr float kGtLineWidth = 3.f, kGtMarkerSize = 10.f;

Structure make(const char* name, StructureKind kind, float size) {
  Structure s;
  s.name = name;
  s.kind = kind;
  s.size = size;
  s.pick_priority = kOverlayPriority;
  return s;
}

const DirectionTrace* directionOf(const Trace& trace, const PickId& id) {
  if (id.target < 0 || id.target >= static_cast<int>(trace.targets.size())) return nullptr;
  const auto& dirs = trace.targets[id.target].directions;
  if (id.direction < 0 || id.direction >= static_cast<int>(dirs.size())) return nullptr;
  return &dirs[id.direction];
}
}  // namespace

void appendSelection(Scene& scene, const Trace& trace, const PickId& id, const SceneOptions& options) {
  Structure marker = make("selection", StructureKind::Markers, options.marker_size);
  marker.color = palette::selection();
  marker.pickable = false;
  Structure cubes = make("selection_voxels", StructureKind::Cubes, 0.f);
  cubes.color = palette::selection();
  cubes.opacity = kSelectionOpacity;
  cubes.pickable = false;
  Structure line = make("selection_path", StructureKind::Lines, kSelectionLineWidth);
  line.color = palette::selection();
  line.pickable = false;

  const auto addVoxel = [&](const VoxelGrid& grid, int v) {
    if (v < 0 || v >= grid.size()) return;
    cubes.positions.push_back(grid.center(v));
    cubes.size = grid.voxelSize() * kSelectionVoxelScale;
  };
  const DirectionTrace* dir = directionOf(trace, id);
  switch (id.kind) {
    case PickKind::Point:
      if (trace.cloud && id.index >= 0 && id.index < static_cast<int>(trace.cloud->size()))
        marker.positions.push_back(trace.cloud->points[id.index]);
      break;
    case PickKind::SparseVoxel:
      addVoxel(trace.sparse, id.index);
      break;
    case PickKind::DenseVoxel:
      addVoxel(trace.dense, id.index);
      break;
    case PickKind::Node:
      if (dir && id.index >= 0 && id.index < static_cast<int>(dir->graph.nodes.size())) {
        marker.positions.push_back(dir->graph.nodes[id.index].center);
        for (int v : dir->graph.nodes[id.index].voxels) addVoxel(trace.dense, v);
      }
      break;
    case PickKind::Path:
      if (dir && id.index >= 0 && id.index < static_cast<int>(dir->paths.paths.size())) {
        std::vector<int> poly;
        for (int n : dir->paths.paths[id.index])
          if (n >= 0 && n < static_cast<int>(dir->graph.nodes.size())) {
            poly.push_back(static_cast<int>(line.positions.size()));
            line.positions.push_back(dir->graph.nodes[n].center);
          }
        if (poly.size() >= 2) line.polylines.push_back(poly);
      }
      break;
    case PickKind::CuttingPoint:
      if (id.target >= 0 && id.target < static_cast<int>(trace.targets.size()))
        marker.positions.push_back(trace.targets[id.target].cutting_point);
      break;
    case PickKind::GroundTruth:
    case PickKind::None:
      break;
  }
  for (Structure* s : {&cubes, &line, &marker})
    if (s->elementCount() > 0) scene.add(std::move(*s));
}

void addGroundTruth(Scene& scene, const GroundTruth& gt) {
  Structure lines = make("gt_centerlines", StructureKind::Lines, kGtLineWidth);
  Structure cuts = make("gt_cuts", StructureKind::Markers, kGtMarkerSize);
  Structure stems = make("gt_stems", StructureKind::Lines, kGtLineWidth);
  stems.pickable = false;
  for (const GroundTruthTarget& t : gt.targets) {
    const PickId id{PickKind::GroundTruth, t.id};
    std::vector<int> poly;
    for (const auto& p : t.peduncle_centerline) {
      poly.push_back(static_cast<int>(lines.positions.size()));
      lines.positions.push_back(p.cast<float>());
    }
    if (poly.size() >= 2) {
      lines.polylines.push_back(std::move(poly));
      lines.colors.push_back(palette::groundTruth());
      lines.picks.push_back(id);
    }
    cuts.positions.push_back(t.cutting_point.cast<float>());
    cuts.colors.push_back(palette::groundTruth());
    cuts.picks.push_back(id);
    if ((t.stem_axis.first - t.stem_axis.second).norm() > 0) {
      const int first = static_cast<int>(stems.positions.size());
      stems.positions.push_back(t.stem_axis.first.cast<float>());
      stems.positions.push_back(t.stem_axis.second.cast<float>());
      stems.polylines.push_back({first, first + 1});
      stems.colors.push_back(rgb8(120, 70, 20));
    }
  }
  for (Structure* s : {&stems, &lines, &cuts}) {
    s->layer = Stage::Cut;
    scene.add(std::move(*s));
  }
  if (!gt.targets.empty())
    mergeLegend(scene, {{"ground truth cut and centreline", palette::groundTruth(), LegendSwatch::Dot}});
}

Scene buildSvmScatterScene(const Trace& trace, const ColorModel* model, const ScatterOptions& options) {
  Scene scene;
  scene.background = options.background;
  scene.caption = "RGB of the sparse voxels: tomato (SVM) vs other";
  // x = R, y = G, z = B in 0..1; B up, looking from the (1, 1, 1) side.
  scene.up = Eigen::Vector3f(0, 0, 1);
  scene.front_direction = Eigen::Vector3f(-1.f, -0.8f, -0.6f).normalized();

  Structure points = make("scatter", StructureKind::Points, options.point_size);
  points.layer = Stage::Svm;
  const VoxelGrid& grid = trace.sparse;
  const int n = grid.size();
  const int step = std::max(1, (n + std::max(1, options.max_samples) - 1) / std::max(1, options.max_samples));
  for (int v = 0; v < n; v += step) {
    const Rgb& c = grid.meanColor(v);
    const bool tomato = v < static_cast<int>(trace.sparse_is_tomato.size()) && trace.sparse_is_tomato[v];
    points.positions.emplace_back(c[0] / 255.f, c[1] / 255.f, c[2] / 255.f);
    points.colors.push_back(options.color_by_rgb ? rgb8(c[0], c[1], c[2])
                                                 : (tomato ? palette::tomato() : palette::notTomato()));
    points.picks.push_back({PickKind::SparseVoxel, v});
  }
  scene.add(std::move(points));

  if (model && model->valid() && options.boundary_grid > 1) {
    // Midpoints between grid neighbours the SVM labels differently.
    const int g = options.boundary_grid;
    const auto value = [&](int i) { return static_cast<std::uint8_t>((i + 0.5) * 255.0 / g); };
    std::vector<std::uint8_t> label(static_cast<std::size_t>(g) * g * g);
    for (int r = 0; r < g; ++r)
      for (int gg = 0; gg < g; ++gg)
        for (int b = 0; b < g; ++b) label[(r * g + gg) * g + b] = model->predictExact({value(r), value(gg), value(b)});
    Structure boundary = make("svm_boundary", StructureKind::Points, options.point_size * 0.75f);
    boundary.layer = Stage::Svm;
    boundary.color = rgb8(60, 120, 230);
    boundary.opacity = 0.35f;
    boundary.pickable = false;
    const float cell = 1.f / static_cast<float>(g);
    for (int r = 0; r < g; ++r)
      for (int gg = 0; gg < g; ++gg)
        for (int b = 0; b < g; ++b) {
          const int here = label[(r * g + gg) * g + b];
          const Eigen::Vector3f p((static_cast<float>(r) + 0.5f) * cell, (static_cast<float>(gg) + 0.5f) * cell,
                                  (static_cast<float>(b) + 0.5f) * cell);
          if (r + 1 < g && label[((r + 1) * g + gg) * g + b] != here)
            boundary.positions.push_back(p + Eigen::Vector3f(cell * 0.5f, 0, 0));
          if (gg + 1 < g && label[(r * g + gg + 1) * g + b] != here)
            boundary.positions.push_back(p + Eigen::Vector3f(0, cell * 0.5f, 0));
          if (b + 1 < g && label[(r * g + gg) * g + b + 1] != here)
            boundary.positions.push_back(p + Eigen::Vector3f(0, 0, cell * 0.5f));
        }
    scene.add(std::move(boundary));
  }

  // The RGB cube's edges and axis names.
  Structure frame = make("rgb_frame", StructureKind::Lines, 1.f);
  frame.pickable = false;
  frame.color = palette::contrast(options.background);
  for (int c = 0; c < 8; ++c) frame.positions.emplace_back(float(c & 1), float((c >> 1) & 1), float((c >> 2) & 1));
  for (int c = 0; c < 8; ++c)
    for (int bit : {1, 2, 4})
      if (!(c & bit)) frame.polylines.push_back({c, c | bit});
  scene.add(std::move(frame));
  Structure names = make("rgb_axes", StructureKind::Text, 16.f);
  names.pickable = false;
  names.color = palette::contrast(options.background);
  names.positions = {{1.08f, 0, 0}, {0, 1.08f, 0}, {0, 0, 1.08f}, {-0.04f, -0.04f, -0.04f}};
  names.texts = {"R 255", "G 255", "B 255", "0"};
  scene.add(std::move(names));
  return scene;
}

}  // namespace cutpoint::scene
