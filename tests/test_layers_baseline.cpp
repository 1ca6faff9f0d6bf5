// The layers baseline (core/pipeline/layers_baseline.h) on hand-built voxels: a
// peduncle rising from a fruit top with a stem beside it (the case the paper
// says broke the previous method), and a peduncle alone under a branch.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>

#include "cutpoint/eval/evaluation.h"
#include "cutpoint/pipeline/cut_selection.h"
#include "cutpoint/pipeline/layers_baseline.h"
#include "cutpoint/pipeline/slice_graph.h"
#include "cutpoint/pipeline/trace.h"
#include "cutpoint/pipeline/voxel_grid.h"

using namespace cutpoint;
using Eigen::Vector3f;

namespace {

constexpr float kVoxel = 0.003f;  // dense voxel = slice thickness
constexpr float kStep = 0.0005f;  // point spacing, so no point lies on a voxel face
constexpr float kDepth = 0.4f;    // every point faces the camera at z = 0.4 m

const Rgb kGreen{40, 140, 40}, kRed{220, 30, 20};

// Points on the z = kDepth plane every kStep over [x0, x1] x [y_high, y_low]
// (camera frame: up is -y, so y_low > y_high is the lower edge).
void addSheet(Cloud& cloud, float x0, float x1, float y_low, float y_high, const Rgb& color) {
  const int nx = static_cast<int>(std::lround((x1 - x0) / kStep)),
            ny = static_cast<int>(std::lround((y_low - y_high) / kStep));
  for (int i = 0; i <= nx; ++i)
    for (int j = 0; j <= ny; ++j) {
      cloud.points.emplace_back(x0 + static_cast<float>(i) * kStep, y_low - static_cast<float>(j) * kStep, kDepth);
      cloud.colors.push_back(color);
    }
}

// A red fruit whose top is at y = 0.25 mm on x = 0 (it spans x -7.75..7.75 mm
// and 20 mm down). The green peduncle is 3.5 mm wide (x -1.75..1.75 mm) and
// rises 27 mm from the top; a 3 mm bridge joins it to what is above.
// `stem_beside`: a 10.5 mm stem (x 9.25..19.75 mm, two empty voxels from the
// peduncle) runs past it from below the top to 60 mm up. Otherwise only the
// bridge is there, as a branch reaching sideways.
struct Scene {
  std::shared_ptr<Cloud> cloud = std::make_shared<Cloud>();
  Vector3f fruit_top = Vector3f(0, 0.00025f, kDepth);
  VoxelGrid dense;
  std::vector<std::uint8_t> is_tomato;  // per dense voxel: its points are red
  std::vector<int> voxels;              // what the proposed graph gets: from 3 mm under the top up
};

Scene makeScene(bool stem_beside) {
  Scene s;
  addSheet(*s.cloud, -0.00775f, 0.00775f, 0.01975f, 0.00025f, kRed);                     // fruit
  addSheet(*s.cloud, -0.00175f, 0.00175f, -0.00025f, -0.02675f, kGreen);                 // peduncle, 0-27 mm up
  addSheet(*s.cloud, -0.00175f, 0.01975f, -0.02725f, -0.02975f, kGreen);                 // bridge, 27-30 mm
  if (stem_beside) addSheet(*s.cloud, 0.00925f, 0.01975f, 0.01975f, -0.05975f, kGreen);  // stem, -20..60 mm
  s.cloud->width = static_cast<int>(s.cloud->points.size());
  s.dense = VoxelGrid::build(*s.cloud, kVoxel, 1);
  for (int v = 0; v < s.dense.size(); ++v) {
    s.is_tomato.push_back(s.dense.meanColor(v)[0] > 128 ? 1 : 0);
    if ((s.dense.center(v) - s.fruit_top).dot(Vector3f(0, -1, 0)) >= -kVoxel) s.voxels.push_back(v);
  }
  return s;
}

DetectorConfig testConfig() {
  DetectorConfig c;
  c.dense_voxel_size = kVoxel;
  c.growth_floor_below_top = kVoxel;
  return c;
}

float heightOf(const SliceNode& n, const Vector3f& top) { return (n.center - top).dot(Vector3f(0, -1, 0)); }

// Height of layer k >= 1 (the peduncle's rows) above the fruit top: rows of
// 3 mm starting 0.25 mm above it, measured at their points' mean.
float layerHeight(int k) { return 0.003f * static_cast<float>(k - 1) + 0.00175f; }

}  // namespace

// Layers (and the proposed slices) of thickness = voxel size along a grid
// axis must hold one voxel row each; a slice index rounded down from
// (t - t_min) / thickness in floats can put two rows into one slice
// (e.g. 5.9999995 -> 5) and leave the next slice empty.
TEST(LayersBaseline, EveryVoxelRowAlongUpIsItsOwnLayer) {
  const Scene s = makeScene(true);
  const LayersTarget t = layersForTarget(s.dense, *s.cloud, s.is_tomato, s.voxels, s.fruit_top, Vector3f(0, -1, 0),
                                         PeduncleStats{}, testConfig(), 1);
  for (std::size_t k = 0; k < t.layers.nodes.size(); ++k) {
    const auto& voxels = t.layers.nodes[k].voxels;
    for (int v : voxels)
      EXPECT_EQ(s.dense.coord(v).y(), s.dense.coord(voxels.front()).y())
          << "layer " << k << " (slice " << t.layers.nodes[k].slice << ") mixes voxel rows";
    EXPECT_EQ(t.layers.nodes[k].slice, static_cast<int>(k)) << "a slice was left empty";
  }
  EXPECT_EQ(t.layers.nodes.size(), 21u);
}

TEST(LayersBaseline, StemBesideThePeduncleWidensEveryLayerAndTheBaselineMissesIt) {
  const Scene s = makeScene(true);
  const PeduncleStats stats;  // mu_w 4.5 mm, sigma_w 1 mm, mu_d 13 mm, sigma_d 4 mm
  const DetectorConfig config = testConfig();
  const LayersTarget t =
      layersForTarget(s.dense, *s.cloud, s.is_tomato, s.voxels, s.fruit_top, Vector3f(0, -1, 0), stats, config, 1);

  // Layer 0 is the fruit's top row (with the stem beside it), layers 1-9 the
  // peduncle with the stem, 10 the bridge, 11-20 the stem alone; one node
  // each, chained.
  ASSERT_EQ(t.layers.nodes.size(), 21u);
  EXPECT_EQ(t.layers.edges.size(), 20u);
  EXPECT_NEAR(std::abs(t.layers.width_axis.x()), 1.f, 1e-5f);  // across the view, perpendicular to up
  EXPECT_EQ(t.layer_roles[0], NodeRole::Fruit);
  EXPECT_NEAR(t.layers.nodes[0].width, 0.0275f, 1e-5f);  // fruit -7.75 .. stem 19.75 mm
  EXPECT_EQ(t.layers.nodes[0].voxels.size(), 10u);
  for (int k = 1; k <= 20; ++k) {
    const SliceNode& n = t.layers.nodes[k];
    EXPECT_NEAR(heightOf(n, s.fruit_top), layerHeight(k), 1e-5f) << "layer " << k;
    // Layers 1-10 hold peduncle (or bridge) and stem: -1.75..19.75 mm; above, the stem alone.
    EXPECT_NEAR(n.width, k <= 10 ? 0.0215f : 0.0105f, 1e-5f) << "layer " << k;
    EXPECT_EQ(n.voxels.size(), k <= 9 ? 6u : (k == 10 ? 8u : 4u)) << "layer " << k;
    EXPECT_NEAR(n.mahalanobis, mahalanobis(stats, n.width, n.distance), 1e-6);
    // Wider than mu_w + 3 sigma_w: calyx up to calyx_height above the fruit
    // top (it anchors the fruit's side), stem above.
    const bool low = heightOf(n, s.fruit_top) <= DetectorConfig{}.calyx_height;
    EXPECT_EQ(t.layer_roles[k], low ? NodeRole::Calyx : NodeRole::Stem) << "layer " << k;
  }
  // No layer between the fruit and the stem: nothing to cut.
  EXPECT_FALSE(t.accepted);
  EXPECT_EQ(t.choice.node, -1);
  EXPECT_EQ(t.reason, "path does not pass from the fruit through a peduncle to a stem node");

  // Even taking the first local minimum of D regardless of the layer's role,
  // as [20] did: the layer centre sits between peduncle and stem (mean x =
  // 14.5 mm * 132 / 180 stem points), so d(n) includes that offset and the
  // minimum is layer 3 (7.75 mm up), D = 289 + 0.001, and the cut is on the stem.
  std::vector<double> d;
  for (const auto& n : t.layers.nodes) d.push_back(n.mahalanobis);
  ASSERT_EQ(firstLocalMinimum(d), 3);
  const SliceNode& layer3 = t.layers.nodes[3];
  EXPECT_NEAR(layer3.center.x(), 0.0145f * 132.f / 180.f, 1e-5f);
  EXPECT_NEAR(layer3.mahalanobis, 289.0, 0.01);
  GroundTruth gt;
  GroundTruthTarget g;
  g.bin = "long";
  g.peduncle_radius_m = 0.00175;
  g.peduncle_centerline = {{0, 0.00025, kDepth}, {0, -0.0285, kDepth}};
  g.stem_axis = {{0.0145, 0.02, kDepth}, {0.0145, -0.06, kDepth}};
  g.stem_radius_m = 0.00525;
  gt.targets = {g};
  EXPECT_EQ(scoreScene(gt, {layer3.center.cast<double>()}).points[0].outcome, PointOutcome::StemCut);

  // The proposed graph on the same voxels splits each of those layers into
  // the peduncle (3.5 mm wide) and the stem, and cuts the peduncle.
  SliceGraph graph = buildSliceGraph(s.dense, s.voxels, Vector3f(0, -1, 0), Vector3f::UnitZ(), kVoxel);
  measureNodes(graph, s.dense, *s.cloud, s.fruit_top, Vector3f(0, -1, 0), stats);
  std::vector<std::uint8_t> node_is_fruit(graph.nodes.size(), 0);
  for (std::size_t n = 0; n < graph.nodes.size(); ++n)
    for (int v : graph.nodes[n].voxels) node_is_fruit[n] |= s.is_tomato[v];
  const auto roles = classifyNodes(graph, node_is_fruit, stats, config);
  int peduncle_nodes = 0;
  for (std::size_t n = 0; n < graph.nodes.size(); ++n) {
    const float h = heightOf(graph.nodes[n], s.fruit_top);
    if (h > 0 && h < 0.027f && std::abs(graph.nodes[n].center.x()) < 0.001f) {
      ++peduncle_nodes;
      EXPECT_NEAR(graph.nodes[n].width, 0.0035f, 1e-5f);
      // D <= 9.21 up to 22.75 mm; the top row (25.75 mm, D = 11.2) is too far.
      EXPECT_EQ(roles[n], h < 0.024f ? NodeRole::Peduncle : NodeRole::Other) << "height " << h;
    }
  }
  EXPECT_EQ(peduncle_nodes, 9);
  const PathSet paths = enumerateLongestPaths(graph, config.max_paths);
  const PathChoice proposed = choosePathNode(graph, paths, roles, config, 1);
  ASSERT_TRUE(proposed.accepted) << proposed.reason;
  const SliceNode& cut = graph.nodes[proposed.node];
  EXPECT_NEAR(cut.width, 0.0035f, 1e-5f);
  EXPECT_NEAR(heightOf(cut, s.fruit_top), layerHeight(5), 1e-5f);
  EXPECT_EQ(scoreScene(gt, {cut.center.cast<double>()}).points[0].outcome, PointOutcome::Hit);
}

TEST(LayersBaseline, PeduncleAloneBelowABranchIsFound) {
  const Scene s = makeScene(false);
  const PeduncleStats stats;
  const LayersTarget t = layersForTarget(s.dense, *s.cloud, s.is_tomato, s.voxels, s.fruit_top, Vector3f(0, -1, 0),
                                         stats, testConfig(), 1);
  ASSERT_EQ(t.layers.nodes.size(), 11u);
  EXPECT_EQ(t.layer_roles[0], NodeRole::Fruit);
  for (int k = 1; k <= 9; ++k) {
    EXPECT_NEAR(t.layers.nodes[k].width, 0.0035f, 1e-5f) << "layer " << k;
    EXPECT_EQ(t.layer_roles[k], k <= 8 ? NodeRole::Peduncle : NodeRole::Other) << "layer " << k;  // D(9) = 11.2
  }
  EXPECT_NEAR(t.layers.nodes[10].width, 0.0215f, 1e-5f);
  EXPECT_EQ(t.layer_roles[10], NodeRole::Stem);
  // D on layers 1..: 1 + ((h - 13 mm) / 4 mm)^2 with h = 1.75, 4.75, ... mm:
  // 8.91, 5.25, 2.72, 1.32, 1.04, 1.88, ...: the first minimum is layer 5.
  EXPECT_EQ(t.choice.node, 5);
  EXPECT_TRUE(t.accepted) << t.reason;
  EXPECT_NEAR(t.mahalanobis, 1.0 + std::pow(0.75 / 4.0, 2), 1e-3);
  EXPECT_NEAR(t.width, 0.0035f, 1e-5f);
  EXPECT_NEAR(t.cutting_point.x(), 0.f, 1e-5f);
  EXPECT_NEAR(t.cutting_point.y(), -0.0135f, 1e-5f);
  EXPECT_NEAR(t.distance, 0.01375f, 1e-5f);
}

TEST(LayersBaseline, RunsOnATraceAndWritesDetectJson) {
  // A trace as the detector leaves it: a target whose graph voxels come
  // from its direction traces, the same target with only its expansion (the
  // baseline then applies the detector's floor under the fruit top), and one
  // whose expansion has nothing above its fruit top.
  const Scene s = makeScene(false);
  Trace trace;
  trace.cloud = s.cloud;
  trace.config = testConfig();
  trace.dense = s.dense;
  trace.dense_is_tomato = s.is_tomato;
  trace.clusters.resize(3);
  trace.clusters[0].sparse_voxels = {0, 1, 2};
  TargetTrace from_graph;
  from_graph.cluster = 0;
  from_graph.fruit_top = s.fruit_top;
  from_graph.directions.resize(1);
  from_graph.directions[0].graph.voxels = s.voxels;
  TargetTrace from_expansion = from_graph;
  from_expansion.cluster = 1;
  from_expansion.directions.clear();
  for (int v = 0; v < s.dense.size(); ++v) from_expansion.expanded_voxels.push_back(v);  // the whole fruit too
  TargetTrace empty;
  empty.cluster = 2;
  empty.fruit_top = Vector3f(0, -0.1f, kDepth);  // above every voxel
  empty.expanded_voxels = {0};
  trace.targets = {from_graph, from_expansion, empty};
  const LayersResult r = runLayersBaseline(trace);
  ASSERT_EQ(r.targets.size(), 3u);
  for (int i : {0, 1}) {
    EXPECT_TRUE(r.targets[i].accepted) << r.targets[i].reason;
    EXPECT_EQ(r.targets[i].cluster, i);
    EXPECT_EQ(r.targets[i].layers.nodes.size(), 11u);
    EXPECT_EQ(r.targets[i].choice.node, 5);
  }
  EXPECT_FALSE(r.targets[2].accepted);
  EXPECT_EQ(r.targets[2].reason, "no expanded voxels above the fruit top");

  const auto j = nlohmann::json::parse(layersDetectionJson(trace, r, "scene.pcd"));
  EXPECT_EQ(j["input"], "scene.pcd");
  EXPECT_EQ(j["method"], "layers");
  ASSERT_EQ(j["targets"].size(), 2u);
  EXPECT_EQ(j["targets"][0]["direction"], "vertical");
  EXPECT_NEAR(j["targets"][0]["cutting_point"][1].get<double>(), -0.0135, 1e-5);
  EXPECT_EQ(j["targets"][0]["cluster_voxels"], 3);
  EXPECT_EQ(j["targets"][0]["layer"], 5);
  EXPECT_EQ(j["targets"][0]["layers"], 11);
  ASSERT_EQ(j["rejected"].size(), 1u);
  EXPECT_EQ(j["rejected"][0]["reason"], "no expanded voxels above the fruit top");
  EXPECT_TRUE(j["timings_ms"].contains("layers"));
  // The detect output shape (docs/format.md "Detect output") is what `eval` reads back.
  EXPECT_EQ(j["targets"][0]["cutting_point"].size(), 3u);
}
