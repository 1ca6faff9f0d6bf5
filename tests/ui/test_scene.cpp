// The scene builder per stage, from a hand-built Trace: which structures,
// how many elements, which colours and pick ids; plus cameras, projection,
// picking and the curve data. No GL needed.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <filesystem>
#include <set>

#include "cutpoint/io/errors.h"
#include "cutpoint/io/ground_truth.h"
#include "cutpoint/pipeline/color_model.h"
#include "cutpoint/scene/camera.h"
#include "cutpoint/scene/curve.h"
#include "cutpoint/scene/image_overlay.h"
#include "cutpoint/scene/picking.h"
#include "cutpoint/scene/scene_builder.h"
#include "trace_fixture.h"

using namespace cutpoint;
using namespace cutpoint::scene;

namespace {

class SceneTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { trace_ = new Trace(fixture::makeFixtureTrace()); }
  static void TearDownTestSuite() { delete trace_; }
  static const Trace& trace() { return *trace_; }
  static Trace* trace_;
};
Trace* SceneTest::trace_ = nullptr;

const Structure& get(const Scene& s, const std::string& name) {
  const Structure* p = s.find(name);
  if (!p) throw std::runtime_error("no structure " + name);
  return *p;
}

Color colorOf(const Rgb& c) { return rgb8(c[0], c[1], c[2]); }

}  // namespace

TEST_F(SceneTest, FixtureHasWhatTheTestsNeed) {
  ASSERT_EQ(trace().targets.size(), 2u);
  EXPECT_TRUE(trace().targets[0].accepted);
  EXPECT_FALSE(trace().targets[1].accepted);
  const auto& d = trace().targets[0].directions[0];
  EXPECT_GT(d.graph.nodes.size(), 10u);
  EXPECT_FALSE(d.paths.paths.empty());
  int stems = 0, peduncles = 0;
  for (NodeRole r : d.node_roles) stems += r == NodeRole::Stem, peduncles += r == NodeRole::Peduncle;
  EXPECT_GT(stems, 0);
  EXPECT_GT(peduncles, 0);
}

TEST_F(SceneTest, StageNamesRoundTrip) {
  for (Stage s : kAllStages) EXPECT_EQ(stageFromName(stageName(s)), s);
  EXPECT_FALSE(stageFromName("Raw").has_value());
  EXPECT_FALSE(stageFromName("curve").has_value());
  EXPECT_EQ(stageNameList(), "raw, svm, sparse, clusters, expanded, slices, dag, paths, cut");
}

TEST_F(SceneTest, RawIsTheFiniteCloudInItsOwnColors) {
  const Scene s = buildScene(trace(), Stage::Raw);
  ASSERT_EQ(s.structures.size(), 1u);
  const Structure& raw = get(s, "raw");
  EXPECT_EQ(raw.kind, StructureKind::Points);
  EXPECT_EQ(static_cast<std::size_t>(raw.elementCount()), trace().cloud->countFinite());
  EXPECT_FLOAT_EQ(raw.opacity, 1.f);
  for (int e = 0; e < raw.elementCount(); e += 97) {
    const PickId id = raw.pickOf(e);
    ASSERT_EQ(id.kind, PickKind::Point);
    EXPECT_EQ(raw.positions[e], trace().cloud->points[id.index]);
    EXPECT_EQ(raw.colorOf(e), colorOf(trace().cloud->colors[id.index]));
  }
}

TEST_F(SceneTest, SvmColorsPointsByTheirVoxelLabel) {
  const Scene s = buildScene(trace(), Stage::Svm);
  EXPECT_EQ(s.find("raw"), nullptr) << "the labelled points replace the raw cloud";
  const Structure& svm = get(s, "svm");
  int red = 0;
  for (int e = 0; e < svm.elementCount(); ++e) {
    const int point = svm.pickOf(e).index;
    const int v = trace().sparse.findPoint(trace().cloud->points[point]);
    ASSERT_GE(v, 0);
    const Color expected = trace().sparse_is_tomato[v] ? palette::tomato() : palette::notTomato();
    EXPECT_EQ(svm.colorOf(e), expected);
    red += svm.colorOf(e) == palette::tomato();
  }
  EXPECT_GT(red, 0);
  EXPECT_LT(red, svm.elementCount());

  SceneOptions voxels;
  voxels.svm_as_voxels = true;
  const Scene v = buildScene(trace(), Stage::Svm, voxels);
  EXPECT_EQ(get(v, "svm").kind, StructureKind::Cubes);
  EXPECT_EQ(get(v, "svm").elementCount(), trace().sparse.size());
  EXPECT_NE(v.find("raw"), nullptr);
}

TEST_F(SceneTest, SparseVoxelsAreTranslucentCubesOverTheCloud) {
  const Scene s = buildScene(trace(), Stage::Sparse);
  const Structure& sparse = get(s, "sparse");
  EXPECT_EQ(sparse.kind, StructureKind::Cubes);
  EXPECT_EQ(sparse.elementCount(), trace().sparse.size());
  EXPECT_LT(sparse.opacity, 1.f);
  EXPECT_FLOAT_EQ(get(s, "raw").opacity, 1.f);
  EXPECT_NEAR(sparse.size, trace().sparse.voxelSize() * SceneOptions().voxel_scale, 1e-7);
  for (int e = 0; e < sparse.elementCount(); ++e)
    EXPECT_EQ(sparse.colorOf(e), colorOf(trace().sparse.meanColor(sparse.pickOf(e).index)));
}

TEST_F(SceneTest, ClustersHaveOneColorEach) {
  const Scene s = buildScene(trace(), Stage::Clusters);
  const Structure& c = get(s, "clusters");
  std::size_t expected = 0;
  for (const auto& cl : trace().clusters) expected += cl.sparse_voxels.size();
  EXPECT_EQ(static_cast<std::size_t>(c.elementCount()), expected);
  std::map<int, std::set<std::tuple<float, float, float>>> colors;  // cluster -> colours
  for (int e = 0; e < c.elementCount(); ++e) {
    const Color col = c.colorOf(e);
    colors[trace().sparse_cluster[c.pickOf(e).index]].insert({col.r, col.g, col.b});
  }
  ASSERT_EQ(colors.size(), 2u);
  EXPECT_EQ(colors[0].size(), 1u);
  EXPECT_EQ(colors[1].size(), 1u);
  EXPECT_NE(*colors[0].begin(), *colors[1].begin());
  EXPECT_EQ(get(s, "fruit_tops").elementCount(), 2);
  EXPECT_LT(get(s, "raw").opacity, 1.f);
}

TEST_F(SceneTest, ExpandedShadesOwnAndGrownVoxelsDifferently) {
  const Scene s = buildScene(trace(), Stage::Expanded);
  const Structure& x = get(s, "expanded");
  std::size_t total = 0;
  for (const auto& t : trace().targets) total += t.expanded_voxels.size();
  EXPECT_EQ(static_cast<std::size_t>(x.elementCount()), total);
  const TargetTrace& t0 = trace().targets[0];
  ASSERT_LT(t0.expanded_cluster_count, static_cast<int>(t0.expanded_voxels.size()));
  const Color own = palette::cluster(t0.cluster), grown = palette::grown(own);
  EXPECT_NE(own, grown);
  int own_count = 0, grown_count = 0;
  for (int e = 0; e < x.elementCount(); ++e) {
    if (x.pickOf(e).target != 0) continue;
    own_count += x.colorOf(e) == own;
    grown_count += x.colorOf(e) == grown;
  }
  EXPECT_EQ(own_count, t0.expanded_cluster_count);
  EXPECT_EQ(grown_count, static_cast<int>(t0.expanded_voxels.size()) - t0.expanded_cluster_count);
}

TEST_F(SceneTest, ExpandedDrawsTheFittedStemAxisAndOutlinesWhereAStemWasFound) {
  Trace t = trace();
  EXPECT_EQ(get(buildScene(t, Stage::Expanded), "fitted_stems").elementCount(), 0);
  StemModel& stem = t.targets[0].stem;
  stem.found = true;
  stem.point = {0.01f, -0.02f, 0.5f};
  stem.direction = Eigen::Vector3f(0.1f, -1.f, 0.05f).normalized();
  stem.radius = 0.006f;
  stem.length = 0.08f;
  const Scene s = buildScene(t, Stage::Expanded);
  const Structure& lines = get(s, "fitted_stems");
  ASSERT_EQ(lines.polylines.size(), 3u);  // only target 0 has a stem
  const Color brown = palette::role(static_cast<int>(NodeRole::Stem));
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(lines.colors[k], brown);
    const Eigen::Vector3f a = lines.positions[lines.polylines[k][0]], b = lines.positions[lines.polylines[k][1]];
    EXPECT_NEAR((b - a).norm(), stem.length, 1e-6f);
    EXPECT_NEAR((b - a).normalized().dot(stem.direction), 1.f, 1e-6f);
    // The axis through the point, the outlines one radius off it, across the
    // line of sight (no depth offset).
    const Eigen::Vector3f off = 0.5f * (a + b) - stem.point;
    EXPECT_NEAR(off.norm(), k == 0 ? 0.f : stem.radius, 1e-6f);
    EXPECT_NEAR(off.dot(stem.direction), 0.f, 1e-6f);
    EXPECT_NEAR(off.dot(stem.direction.cross(Eigen::Vector3f::UnitZ()).normalized()),
                k == 0 ? 0.f : (k == 1 ? 1 : -1) * stem.radius, 1e-6f);
  }
  bool legend = false;
  for (const auto& e : s.legend) legend = legend || e.label.find("fitted stem") != std::string::npos;
  EXPECT_TRUE(legend);
  SceneOptions only_second;
  only_second.target = 1;
  const Scene second = buildScene(t, Stage::Expanded, only_second);
  EXPECT_EQ(get(second, "fitted_stems").elementCount(), 0);
  // The legend's swatch is the shown target's cluster colour.
  ASSERT_NE(t.targets[1].cluster, 0);
  bool own_swatch = false;
  for (const auto& e : second.legend)
    if (e.label == "cluster's own voxels") own_swatch = e.color == palette::cluster(t.targets[1].cluster);
  EXPECT_TRUE(own_swatch);
}

TEST_F(SceneTest, SlicesColorVoxelsBySliceIndexWithPlanesAndAxis) {
  const Scene s = buildScene(trace(), Stage::Slices);
  const Structure& x = get(s, "slices");
  std::size_t voxels = 0;
  for (const auto& t : trace().targets)
    for (const auto& n : t.directions[0].graph.nodes) voxels += n.voxels.size();
  EXPECT_EQ(static_cast<std::size_t>(x.elementCount()), voxels);
  const SliceGraph& g = trace().targets[0].directions[0].graph;
  std::map<int, int> slice_of;
  for (const auto& n : g.nodes)
    for (int v : n.voxels) slice_of[v] = n.slice;
  for (int e = 0; e < x.elementCount(); ++e) {
    const PickId id = x.pickOf(e);
    if (id.target != 0) continue;
    EXPECT_EQ(id.kind, PickKind::DenseVoxel);
    EXPECT_EQ(id.direction, 0);
    EXPECT_EQ(x.colorOf(e), palette::slice(slice_of.at(id.index)));
  }
  for (int k = 0; k < 16; ++k) EXPECT_NE(palette::slice(k), palette::slice(k + 1));
  const Structure& planes = get(s, "slice_planes");
  EXPECT_GT(planes.elementCount(), 1);
  EXPECT_LE(planes.elementCount(), 2 * SceneOptions().max_slice_planes);
  for (const auto& n : planes.normals) EXPECT_NEAR(n.dot(trace().up), 1.f, 1e-5);
  const Structure& axis = get(s, "search_axis");
  ASSERT_EQ(axis.elementCount(), 2);
  const Eigen::Vector3f dir = axis.positions[axis.polylines[0][1]] - axis.positions[axis.polylines[0][0]];
  EXPECT_NEAR(dir.normalized().dot(trace().up), 1.f, 1e-5);
  EXPECT_EQ(axis.positions[axis.polylines[0][0]], trace().targets[0].fruit_top);
}

TEST_F(SceneTest, DagNodesAreGlyphsAtTheirCentersColoredByRole) {
  const Scene s = buildScene(trace(), Stage::Dag);
  const Structure& nodes = get(s, "dag_nodes");
  const DirectionTrace& d = trace().targets[0].directions[0];
  int count0 = 0;
  for (int e = 0; e < nodes.elementCount(); ++e) {
    const PickId id = nodes.pickOf(e);
    ASSERT_EQ(id.kind, PickKind::Node);
    if (id.target != 0) continue;
    ++count0;
    EXPECT_EQ(nodes.positions[e], d.graph.nodes[id.index].center);
    EXPECT_EQ(nodes.colorOf(e), palette::role(static_cast<int>(d.node_roles[id.index])));
  }
  EXPECT_EQ(count0, static_cast<int>(d.graph.nodes.size()));
  std::size_t edges = 0;
  for (const auto& t : trace().targets) edges += t.directions[0].graph.edges.size();
  EXPECT_EQ(static_cast<std::size_t>(get(s, "dag_edges").elementCount()), edges);

  SceneOptions by_d;
  by_d.dag_coloring = DagColoring::Mahalanobis;
  const Scene by_d_scene = buildScene(trace(), Stage::Dag, by_d);
  const Structure& n2 = get(by_d_scene, "dag_nodes");
  const double max_d = trace().config.peduncle_max_mahalanobis;
  for (int e = 0; e < n2.elementCount(); ++e) {
    const PickId id = n2.pickOf(e);
    const auto& node = trace().targets[id.target].directions[id.direction].graph.nodes[id.index];
    EXPECT_EQ(n2.colorOf(e), palette::mahalanobis(node.mahalanobis, max_d));
  }
}

TEST_F(SceneTest, PathsHighlightTheKeptOne) {
  const Scene s = buildScene(trace(), Stage::Paths);
  std::size_t paths = 0;
  for (const auto& t : trace().targets) paths += t.directions[0].paths.paths.size();
  EXPECT_EQ(static_cast<std::size_t>(get(s, "paths").elementCount()), paths);
  const Structure& kept = get(s, "kept_path");
  const DirectionTrace& d = trace().targets[0].directions[0];
  ASSERT_GE(kept.elementCount(), 1);
  EXPECT_EQ(kept.pickOf(0).index, d.choice.path);
  EXPECT_EQ(kept.polylines[0].size(), d.paths.paths[d.choice.path].size());
  EXPECT_GT(kept.size, get(s, "paths").size);
  const Structure& kn = get(s, "kept_nodes");
  float biggest = 0;
  int biggest_node = -1;
  for (int e = 0; e < kn.elementCount(); ++e)
    if (kn.pickOf(e).target == 0 && kn.sizeOf(e) > biggest) biggest = kn.sizeOf(e), biggest_node = kn.pickOf(e).index;
  EXPECT_EQ(biggest_node, d.choice.node);
}

TEST_F(SceneTest, CutShowsTheScissorsPlaneAndMarkerAtTheCuttingPoint) {
  const Scene s = buildScene(trace(), Stage::Cut);
  const Structure& planes = get(s, "cut_planes");
  const Structure& markers = get(s, "cut_markers");
  const TargetTrace& t0 = trace().targets[0];
  ASSERT_EQ(planes.elementCount(), 1);  // target 1 was rejected
  EXPECT_EQ(planes.positions[0], t0.cutting_point);
  EXPECT_NEAR(planes.normals[0].dot(t0.directions[0].graph.axis.normalized()), 1.f, 1e-6);
  EXPECT_FLOAT_EQ(planes.size, SceneOptions().cut_disc_radius);
  ASSERT_EQ(markers.elementCount(), 1);
  EXPECT_EQ(markers.positions[0], t0.cutting_point);
  EXPECT_EQ(markers.pickOf(0), (PickId{PickKind::CuttingPoint, 0, 0, 0}));
  const Structure& labels = get(s, "target_labels");
  ASSERT_EQ(labels.texts.size(), 2u);
  EXPECT_NE(labels.texts[1].find("rejected"), std::string::npos);
  EXPECT_FLOAT_EQ(get(s, "raw").opacity, 1.f);
}

TEST_F(SceneTest, OptionsFilterToggleAndOverlay) {
  SceneOptions one;
  one.target = 1;
  const Scene s = buildScene(trace(), Stage::Expanded, one);
  const Structure& x = get(s, "expanded");
  EXPECT_EQ(static_cast<std::size_t>(x.elementCount()), trace().targets[1].expanded_voxels.size());
  for (const PickId& id : x.picks) EXPECT_EQ(id.target, 1);

  SceneOptions hidden;
  hidden.layers[stageIndex(Stage::Dag)] = {false, 0.5f};
  hidden.raw_under_opacity[stageIndex(Stage::Dag)] = 0.1f;
  hidden.overlays = {Stage::Expanded};
  const Scene h = buildScene(trace(), Stage::Dag, hidden);
  EXPECT_FALSE(get(h, "dag_nodes").visible);
  EXPECT_FLOAT_EQ(get(h, "dag_nodes").opacity, 0.5f);
  EXPECT_FLOAT_EQ(get(h, "raw").opacity, 0.1f);
  EXPECT_TRUE(get(h, "expanded").visible);
  EXPECT_EQ(get(h, "expanded").layer, Stage::Expanded);
  EXPECT_EQ(get(h, "dag_nodes").layer, Stage::Dag);

  SceneOptions no_raw;
  no_raw.raw_under = false;
  EXPECT_EQ(buildScene(trace(), Stage::Clusters, no_raw).find("raw"), nullptr);
}

TEST_F(SceneTest, SelectionHighlightsThePickedNode) {
  SceneOptions o;
  const DirectionTrace& d = trace().targets[0].directions[0];
  o.selected = PickId{PickKind::Node, d.choice.node, 0, 0};
  const Scene s = buildScene(trace(), Stage::Dag, o);
  const Structure& sel = get(s, "selection");
  ASSERT_EQ(sel.elementCount(), 1);
  EXPECT_EQ(sel.positions[0], d.graph.nodes[d.choice.node].center);
  EXPECT_EQ(static_cast<std::size_t>(get(s, "selection_voxels").elementCount()),
            d.graph.nodes[d.choice.node].voxels.size());
}

TEST_F(SceneTest, GroundTruthOverlay) {
  GroundTruth gt;
  GroundTruthTarget t;
  t.id = 7;
  t.peduncle_centerline = {{0, 0, 0.4}, {0, -0.01, 0.4}, {0, -0.02, 0.4}};
  t.cutting_point = {0, -0.01, 0.4};
  gt.targets.push_back(t);
  Scene s = buildScene(trace(), Stage::Cut);
  addGroundTruth(s, gt);
  EXPECT_EQ(get(s, "gt_centerlines").elementCount(), 1);
  EXPECT_EQ(get(s, "gt_centerlines").polylines[0].size(), 3u);
  EXPECT_EQ(get(s, "gt_cuts").pickOf(0), (PickId{PickKind::GroundTruth, 7}));
  EXPECT_EQ(s.find("gt_stems")->elementCount(), 0);  // zero-length stem axis: not drawn
}

TEST_F(SceneTest, ProjectionMatchesTheCameraAndPickingFindsElements) {
  const int w = 640, h = 480;
  const Scene s = buildScene(trace(), Stage::Dag);
  const Camera cam = frontCamera(s, double(w) / h);
  EXPECT_EQ(cam.position, Eigen::Vector3d::Zero());
  const auto center = projectToPixel(cam, cam.focal_point, w, h);
  ASSERT_TRUE(center);
  EXPECT_NEAR(center->pixel.x(), w / 2.0, 1e-9);
  EXPECT_NEAR(center->pixel.y(), h / 2.0, 1e-9);
  // Up in the world is up in the image (y decreases).
  const auto a = projectToPixel(cam, {0, 0, 0.4}, w, h), b = projectToPixel(cam, {0, -0.01, 0.4}, w, h);
  EXPECT_LT(b->pixel.y(), a->pixel.y());
  // Every raw point lands in the image (the front camera fits them).
  int outside = 0;
  for (const auto& p : get(s, "raw").positions) {
    const auto pr = projectToPixel(cam, p.cast<double>(), w, h);
    outside += !pr || pr->pixel.x() < 0 || pr->pixel.x() >= w || pr->pixel.y() < 0 || pr->pixel.y() >= h;
  }
  EXPECT_LE(outside, get(s, "raw").elementCount() * 0.01);
  // A click on the chosen node's projection picks it (nodes outrank the cloud).
  const DirectionTrace& d = trace().targets[0].directions[0];
  const auto np = projectToPixel(cam, d.graph.nodes[d.choice.node].center.cast<double>(), w, h);
  const PickResult r = pickScene(s, cam, w, h, np->pixel.x(), np->pixel.y());
  EXPECT_EQ(r.structure, "dag_nodes");
  EXPECT_EQ(r.id, (PickId{PickKind::Node, d.choice.node, 0, 0}));
  // A click on empty background picks nothing.
  EXPECT_FALSE(pickScene(s, cam, w, h, 2, 2).hit());
  // The ray through a projected pixel passes through the point.
  Eigen::Vector3d o, dir;
  const Eigen::Vector3d p(0.01, -0.005, 0.39);
  const auto pp = projectToPixel(cam, p, w, h);
  pixelRay(cam, pp->pixel.x(), pp->pixel.y(), w, h, &o, &dir);
  EXPECT_LT(((p - o) - dir * dir.dot(p - o)).norm(), 1e-9);
}

TEST_F(SceneTest, CameraPresetsAndFiles) {
  const Scene s = buildScene(trace(), Stage::Cut);
  const double aspect = 16.0 / 9.0;
  const Camera side = sideCamera(s, aspect), top = topCamera(s, aspect);
  Eigen::Vector3d r, u, f;
  cameraFrame(side, &r, &u, &f);
  EXPECT_NEAR(std::abs(f.x()), 1.0, 1e-9);  // looks along the in-image horizontal
  EXPECT_NEAR(u.dot(Eigen::Vector3d(0, -1, 0)), 1.0, 1e-9);
  cameraFrame(top, &r, &u, &f);
  EXPECT_NEAR(f.dot(Eigen::Vector3d(0, 1, 0)), 1.0, 1e-9);  // looks down (against up)
  // target N frames that target: its bounds project inside the image.
  const Camera t1 = targetCamera(s, 1, aspect);
  const Bounds& b = s.target_bounds[1];
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d c((k & 1) ? b.max.x() : b.min.x(), (k & 2) ? b.max.y() : b.min.y(),
                            (k & 4) ? b.max.z() : b.min.z());
    const auto p = projectToPixel(t1, c, 1600, 900);
    ASSERT_TRUE(p);
    EXPECT_GE(p->pixel.x(), 0);
    EXPECT_LE(p->pixel.x(), 1600);
    EXPECT_GE(p->pixel.y(), 0);
    EXPECT_LE(p->pixel.y(), 900);
  }
  EXPECT_THROW(targetCamera(s, 5, aspect), InputError);
  // `target` alone frames the first accepted target.
  EXPECT_EQ(s.preferred_target, 0);
  const CameraSpec preferred = parseCameraSpec("target");
  EXPECT_EQ(preferred.target, -1);
  EXPECT_TRUE(presetCamera(preferred, s, aspect).position.isApprox(targetCamera(s, 0, aspect).position));
  EXPECT_EQ(parseCameraSpec("target 1").preset, CameraPreset::Target);
  EXPECT_EQ(parseCameraSpec("target:1").target, 1);
  EXPECT_EQ(parseCameraSpec("side").preset, CameraPreset::Side);
  EXPECT_THROW(parseCameraSpec("target x"), InputError);
  EXPECT_THROW(parseCameraSpec("/no/such/camera.json"), InputError);
  const std::string file = (std::filesystem::temp_directory_path() / "cutpoint_test_camera.json").string();
  saveCamera(t1, file);
  const Camera back = presetCamera(parseCameraSpec(file), s, aspect);
  EXPECT_TRUE(back.position.isApprox(t1.position));
  EXPECT_TRUE(back.focal_point.isApprox(t1.focal_point));
  EXPECT_DOUBLE_EQ(back.view_angle_deg, t1.view_angle_deg);
  std::filesystem::remove(file);
  EXPECT_THROW(cameraFromJson("{\"position\":[0,0,0],\"focal_point\":[0,0,0]}", "cam"), InputError);
  EXPECT_THROW(cameraFromJson("{\"position\":[0,0,0],\"focal_point\":[0,0,1],\"zoom\":2}", "cam"), InputError);
  EXPECT_THROW(cameraFromJson("[1,2", "cam"), InputError);
}

TEST_F(SceneTest, CurveFollowsTheKeptPath) {
  const CurveData c = curveFor(trace(), 0);
  const DirectionTrace& d = trace().targets[0].directions[0];
  ASSERT_EQ(c.nodes, d.paths.paths[d.choice.path]);
  for (std::size_t i = 0; i < c.nodes.size(); ++i) {
    const auto& n = d.graph.nodes[c.nodes[i]];
    EXPECT_DOUBLE_EQ(c.mahalanobis[i], n.mahalanobis);
    EXPECT_NEAR(c.width_mm[i], n.width * 1000.0, 1e-3);
    EXPECT_NEAR(c.distance_mm[i], n.distance * 1000.0, 1e-3);
  }
  EXPECT_EQ(c.chosen, d.choice.position);
  EXPECT_EQ(c.local_minima, d.choice.local_minima);
  EXPECT_NEAR(c.mu_w_mm, trace().stats.mu_w * 1000, 1e-9);
  EXPECT_EQ(defaultCurveTarget(trace()), 0);
  EXPECT_EQ(curvesFor(trace(), 1).size(), 1u);
  EXPECT_EQ(curveFor(trace(), 1).chosen, -1);
  EXPECT_THROW(curveFor(trace(), 9), std::out_of_range);
}

TEST_F(SceneTest, SvmScatterPlacesVoxelsInTheRgbCubeWithTheBoundary) {
  // A tiny SVM: red vs green/grey.
  std::vector<ColorSample> samples;
  for (int k = 0; k < 20; ++k) {
    samples.push_back({{static_cast<std::uint8_t>(180 + k * 3), 30, 30}, true});
    samples.push_back({{60, static_cast<std::uint8_t>(120 + k * 4), 40}, false});
    samples.push_back({{static_cast<std::uint8_t>(100 + k), static_cast<std::uint8_t>(100 + k), 100}, false});
  }
  SvmTrainParams params;
  const ColorModel model = ColorModel::train(samples, params, 0);
  ASSERT_TRUE(model.valid());
  ScatterOptions o;
  o.boundary_grid = 12;
  const Scene s = buildSvmScatterScene(trace(), &model, o);
  const Structure& pts = get(s, "scatter");
  EXPECT_EQ(pts.elementCount(), trace().sparse.size());
  for (int e = 0; e < pts.elementCount(); ++e) {
    const Rgb& c = trace().sparse.meanColor(pts.pickOf(e).index);
    EXPECT_NEAR(pts.positions[e].x(), c[0] / 255.f, 1e-6);
    EXPECT_NEAR(pts.positions[e].y(), c[1] / 255.f, 1e-6);
    EXPECT_NEAR(pts.positions[e].z(), c[2] / 255.f, 1e-6);
  }
  const Structure& boundary = get(s, "svm_boundary");
  ASSERT_GT(boundary.elementCount(), 0);
  // Each boundary sample sits between two grid cells the SVM labels differently.
  const float half = 0.5f / static_cast<float>(o.boundary_grid);
  const auto label = [&](const Eigen::Vector3f& p) {
    return model.predictExact({static_cast<std::uint8_t>(std::clamp(p.x(), 0.f, 1.f) * 255),
                               static_cast<std::uint8_t>(std::clamp(p.y(), 0.f, 1.f) * 255),
                               static_cast<std::uint8_t>(std::clamp(p.z(), 0.f, 1.f) * 255)});
  };
  int straddles = 0;
  for (const auto& p : boundary.positions) {
    bool differs = false;
    for (int a = 0; a < 3; ++a) {
      Eigen::Vector3f step = Eigen::Vector3f::Zero();
      step[a] = half;
      differs = differs || label(p - step) != label(p + step);
    }
    straddles += differs;
  }
  EXPECT_GE(straddles, boundary.elementCount() * 0.9);
  EXPECT_EQ(buildSvmScatterScene(trace(), nullptr).find("svm_boundary"), nullptr);
  ASSERT_TRUE(s.front_direction.has_value());
}

TEST(ImageOverlay, StretchMapsEachChannelsLevelsToTheFullRange) {
  // A dull 20x10 image: red 100..139, green 60..79, blue a flat 50.
  auto cloud = std::make_shared<Cloud>();
  CaptureImage image;
  image.width = 20;
  image.height = 10;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      cloud->points.push_back(Eigen::Vector3f(0.01f * static_cast<float>(x), 0.01f * static_cast<float>(y), 0.5f));
      cloud->colors.push_back(
          Rgb{static_cast<std::uint8_t>(100 + 2 * x), static_cast<std::uint8_t>(60 + 2 * y), std::uint8_t{50}});
    }
  cloud->width = image.width;
  cloud->height = image.height;
  image.cloud = cloud;
  ImageLayerSettings layers;
  for (int i = 0; i < kImageLayerCount; ++i) layers.on[i] = static_cast<ImageLayer>(i) == ImageLayer::Color;
  const RgbBuffer plain = composeImage(image, nullptr, layers);
  EXPECT_EQ(plain.at(0, 0), (std::array<std::uint8_t, 3>{100, 60, 50}));  // off: the capture's own colours
  EXPECT_EQ(plain.at(19, 9), (std::array<std::uint8_t, 3>{138, 78, 50}));

  const ColorLevels levels = colorLevelsOf(image);
  EXPECT_EQ(levels.low[0], 100);
  EXPECT_EQ(levels.high[0], 138);
  EXPECT_EQ(levels.low[1], 60);
  EXPECT_EQ(levels.high[1], 78);
  EXPECT_EQ(levels.low[2], 50);
  EXPECT_EQ(levels.high[2], 51);  // a flat channel keeps a range of one level
  layers.stretch_color = true;
  const RgbBuffer stretched = composeImage(image, nullptr, layers);
  EXPECT_EQ(stretched.at(0, 0)[0], 0);
  EXPECT_EQ(stretched.at(19, 0)[0], 255);
  EXPECT_EQ(stretched.at(0, 9)[1], 255);
  EXPECT_NEAR(stretched.at(10, 0)[0], 255 * 20 / 38, 1);  // linear in between
}
