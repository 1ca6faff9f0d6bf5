// The legible-picture parts of the scene model, without VTK or a display:
// the DAG drawn as a graph (rows = slices, the kept path marked), label
// placement that never overlaps, the cut marker sized to the peduncle, the
// scissors' plane outline, legends and capture titles.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>
#include <set>

#include "cutpoint/scene/camera.h"
#include "cutpoint/scene/dag_layout.h"
#include "cutpoint/scene/label_placement.h"
#include "cutpoint/scene/scene_builder.h"
#include "trace_fixture.h"

using namespace cutpoint;
using namespace cutpoint::scene;

namespace {

class PicturesTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { trace_ = new Trace(fixture::makeFixtureTrace()); }
  static void TearDownTestSuite() { delete trace_; }
  static const Trace& trace() { return *trace_; }
  static const DirectionTrace& direction0() { return trace_->targets[0].directions[0]; }
  static Trace* trace_;
};
Trace* PicturesTest::trace_ = nullptr;

const Structure& get(const Scene& s, const std::string& name) {
  const Structure* p = s.find(name);
  if (!p) throw std::runtime_error("no structure " + name);
  return *p;
}

bool hasLegend(const Scene& s, const std::string& part) {
  return std::any_of(s.legend.begin(), s.legend.end(),
                     [&](const LegendEntry& e) { return e.label.find(part) != std::string::npos; });
}

}  // namespace

TEST_F(PicturesTest, DagLayoutRowsAreSlicesAndRowsKeepTheCrossAxisOrder) {
  const DirectionTrace& d = direction0();
  const DagLayoutOptions o;
  const DagLayout l = layoutDag(trace(), 0, 0, o);
  ASSERT_EQ(l.nodes.size(), d.graph.nodes.size());
  EXPECT_EQ(l.target, 0);
  EXPECT_EQ(l.direction, 0);
  int lo = d.graph.nodes[0].slice, hi = lo;
  for (const SliceNode& n : d.graph.nodes) lo = std::min(lo, n.slice), hi = std::max(hi, n.slice);
  EXPECT_EQ(l.rows, hi - lo + 1);
  std::map<int, std::vector<const DagNodeLayout*>> rows;
  for (int i = 0; i < static_cast<int>(l.nodes.size()); ++i) {
    const DagNodeLayout& n = l.nodes[i];
    EXPECT_EQ(n.node, i);
    EXPECT_EQ(n.slice, d.graph.nodes[i].slice);
    EXPECT_EQ(n.row, n.slice - lo);
    EXPECT_DOUBLE_EQ(n.position.y(), n.row * o.row_spacing);  // slice 0 at the bottom, one row per slice
    EXPECT_EQ(n.role, static_cast<int>(d.node_roles[i]));
    EXPECT_FLOAT_EQ(n.width, d.graph.nodes[i].width);
    EXPECT_DOUBLE_EQ(n.mahalanobis, d.graph.nodes[i].mahalanobis);
    rows[n.row].push_back(&n);
  }
  bool some_row_has_two = false;
  for (auto& [row, nodes] : rows) {
    std::sort(nodes.begin(), nodes.end(), [](auto* a, auto* b) { return a->position.x() < b->position.x(); });
    for (std::size_t k = 1; k < nodes.size(); ++k) {
      some_row_has_two = true;
      EXPECT_GE(nodes[k]->position.x() - nodes[k - 1]->position.x(), o.column_spacing - 1e-9);
      // Left to right as the nodes lie across the search axis.
      EXPECT_LE(d.graph.nodes[nodes[k - 1]->node].center.dot(d.graph.width_axis),
                d.graph.nodes[nodes[k]->node].center.dot(d.graph.width_axis));
    }
  }
  EXPECT_TRUE(some_row_has_two) << "the fixture's graph should branch";
}

TEST_F(PicturesTest, DagLayoutMarksTheKeptPathLongestPathsAndTheChosenNode) {
  const DirectionTrace& d = direction0();
  const DagLayout l = layoutDag(trace(), 0, 0);
  ASSERT_GE(d.choice.path, 0);
  EXPECT_EQ(l.kept_path, d.paths.paths[d.choice.path]);
  EXPECT_EQ(l.chosen_node, d.choice.node);
  std::set<int> on_paths;
  for (const auto& p : d.paths.paths) on_paths.insert(p.begin(), p.end());
  const std::set<int> kept(l.kept_path.begin(), l.kept_path.end());
  for (const DagNodeLayout& n : l.nodes) {
    EXPECT_EQ(n.on_kept_path, kept.count(n.node) > 0) << n.node;
    EXPECT_EQ(n.on_longest_path, on_paths.count(n.node) > 0) << n.node;
    EXPECT_EQ(n.chosen, n.node == d.choice.node);
  }
  ASSERT_EQ(l.edges.size(), d.graph.edges.size());
  int kept_edges = 0;
  for (const DagEdgeLayout& e : l.edges) {
    const auto it = std::find(l.kept_path.begin(), l.kept_path.end(), e.from);
    const bool consecutive = it != l.kept_path.end() && it + 1 != l.kept_path.end() && *(it + 1) == e.to;
    EXPECT_EQ(e.on_kept_path, consecutive);
    if (e.on_kept_path) {
      EXPECT_TRUE(e.on_longest_path);
    }
    kept_edges += e.on_kept_path;
  }
  EXPECT_EQ(kept_edges, static_cast<int>(l.kept_path.size()) - 1);
  // Hit testing and the hover text.
  const DagNodeLayout& chosen = l.nodes[d.choice.node];
  EXPECT_EQ(l.nodeAt(chosen.position), d.choice.node);
  EXPECT_EQ(l.nodeAt(l.max + Eigen::Vector2d(5, 5)), -1);
  const std::string summary = dagNodeSummary(l, d.choice.node);
  EXPECT_NE(summary.find("w "), std::string::npos) << summary;
  EXPECT_NE(summary.find("D "), std::string::npos) << summary;
  EXPECT_NE(summary.find("chosen"), std::string::npos) << summary;
  // Targets or directions that do not exist give an empty layout.
  EXPECT_TRUE(layoutDag(trace(), 7, 0).empty());
  EXPECT_TRUE(layoutDag(trace(), 0, 9).empty());
}

TEST_F(PicturesTest, DagGraphSceneDrawsNodesPathsLegendAndFitsItsCamera) {
  const DagLayout l = layoutDag(trace(), 0, 0);
  const Scene s = dagGraphScene(l);
  const Structure& nodes = get(s, "graph_nodes");
  ASSERT_EQ(nodes.elementCount(), static_cast<int>(l.nodes.size()));
  for (int e = 0; e < nodes.elementCount(); ++e) {
    EXPECT_EQ(nodes.pickOf(e), (PickId{PickKind::Node, e, 0, 0}));
    EXPECT_EQ(nodes.colorOf(e), palette::role(l.nodes[e].role));
  }
  EXPECT_EQ(get(s, "graph_kept").elementCount(), static_cast<int>(l.kept_path.size()) - 1);
  EXPECT_GT(get(s, "graph_kept").size, get(s, "graph_paths").size);
  EXPECT_GT(get(s, "graph_paths").size, get(s, "graph_edges").size);
  EXPECT_EQ(
      get(s, "graph_edges").elementCount() + get(s, "graph_paths").elementCount() + get(s, "graph_kept").elementCount(),
      static_cast<int>(l.edges.size()));
  EXPECT_EQ(get(s, "graph_chosen").elementCount(), 1);
  EXPECT_TRUE(hasLegend(s, "kept path"));
  EXPECT_TRUE(hasLegend(s, "peduncle"));
  EXPECT_NE(s.caption.find("T0"), std::string::npos);
  for (const double aspect : {16.0 / 9.0, 0.6}) {
    const int w = aspect > 1 ? 960 : 540, h = aspect > 1 ? 540 : 900;
    const Camera cam = dagGraphCamera(l, double(w) / h);
    for (const DagNodeLayout& n : l.nodes) {
      const auto p = projectToPixel(cam, Eigen::Vector3d(n.position.x(), n.position.y(), 0), w, h);
      ASSERT_TRUE(p);
      EXPECT_GT(p->pixel.x(), 0.25 * w) << "left of the legend's column";
      EXPECT_LT(p->pixel.x(), w);
      EXPECT_GT(p->pixel.y(), 0.05 * h) << "under the caption";
      EXPECT_LT(p->pixel.y(), h);
    }
  }
}

TEST(LabelPlacement, NoTwoLabelsOverlapOnABusyScene) {
  // 60 labels whose anchors crowd a small part of the picture, as the
  // targets of a field frame seen whole.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> x(300, 520), y(200, 330);
  std::vector<Eigen::Vector2d> anchors, sizes;
  const LabelPlacementOptions o;
  for (int i = 0; i < 60; ++i) {
    anchors.emplace_back(x(rng), y(rng));
    sizes.push_back(labelSize("T" + std::to_string(i) + (i % 3 ? " rejected" : " D=1.94"), 14, o));
  }
  const int w = 960, h = 540;
  const std::vector<PlacedLabel> placed = placeLabels(anchors, sizes, w, h, o);
  ASSERT_EQ(placed.size(), anchors.size());
  int shown = 0, leaders = 0;
  for (std::size_t i = 0; i < placed.size(); ++i) {
    if (!placed[i].shown) continue;
    ++shown;
    leaders += placed[i].leader;
    const LabelBox& b = placed[i].box;
    EXPECT_GE(b.x, 0);
    EXPECT_GE(b.y, 0);
    EXPECT_LE(b.x + b.w, w);
    EXPECT_LE(b.y + b.h, h);
    EXPECT_NEAR(b.w, sizes[i].x(), 1e-9);
    for (std::size_t j = 0; j < placed.size(); ++j) {
      if (j != i && placed[j].shown) {
        EXPECT_FALSE(b.intersects(placed[j].box)) << i << " overlaps " << j;
      }
      // No label covers a marker.
      const Eigen::Vector2d c = anchors[j];
      const double dx = std::max({b.x - c.x(), 0.0, c.x() - (b.x + b.w)});
      const double dy = std::max({b.y - c.y(), 0.0, c.y() - (b.y + b.h)});
      EXPECT_GE(dx * dx + dy * dy, o.keep_out * o.keep_out - 1e-6) << i << " covers anchor " << j;
    }
  }
  EXPECT_EQ(shown, 60) << "a 960x540 picture has room for all of them";
  EXPECT_GT(leaders, 10) << "crowded labels move out and get leader lines";
  // A label with room sits right of its anchor, with no leader line.
  const auto lone = placeLabels({{100, 100}}, {sizes[0]}, w, h, o);
  ASSERT_TRUE(lone[0].shown);
  EXPECT_FALSE(lone[0].leader);
  EXPECT_NEAR(lone[0].box.x, 100 + o.keep_out, 1e-9);
  EXPECT_NEAR(lone[0].box.center().y(), 100, 1e-9);
}

TEST(LabelPlacement, SizesFollowTheTextAndAnchorsOutsideAreLeftOut) {
  const LabelPlacementOptions o;
  EXPECT_GT(labelSize("T10 D=1.94", 14, o).x(), labelSize("T1", 14, o).x());
  EXPECT_GT(labelSize("T1", 20, o).y(), labelSize("T1", 14, o).y());
  const auto placed = placeLabels({{-50, 10}, {100, 100}}, {{40, 20}, {40, 20}}, 200, 200, o);
  EXPECT_FALSE(placed[0].shown);
  EXPECT_TRUE(placed[1].shown);
}

TEST_F(PicturesTest, CutLabelsArePlacedClearOfTheLegendAndCaption) {
  Scene s = buildScene(trace(), Stage::Cut);
  ASSERT_TRUE(get(s, "target_labels").place_labels);
  ASSERT_FALSE(s.legend.empty());
  const int w = 640, h = 360;
  const Camera cam = frontCamera(s, double(w) / h);
  const auto groups = placeSceneLabels(s, cam, w, h);
  ASSERT_EQ(groups.size(), 1u);
  const LegendLayout legend = layoutLegend(s, w, h);
  ASSERT_EQ(groups[0].labels.size(), 2u);
  for (const PlacedLabel& l : groups[0].labels) {
    ASSERT_TRUE(l.shown);
    EXPECT_FALSE(l.box.intersects(legend.box));
  }
  EXPECT_FALSE(groups[0].labels[0].box.intersects(groups[0].labels[1].box));
  // A label clears the marker by where it is placed, not by leading spaces.
  EXPECT_EQ(get(s, "target_labels").texts[0].rfind("T0", 0), 0u);
}

TEST_F(PicturesTest, CutMarkerRingIsSizedToThePeduncleAndThePlaneHasARim) {
  const SceneOptions o;
  const Scene s = buildScene(trace(), Stage::Cut, o);
  const TargetTrace& t0 = trace().targets[0];
  const Structure& rings = get(s, "cut_rings");
  ASSERT_EQ(rings.elementCount(), 1);
  EXPECT_EQ(rings.pickOf(0), (PickId{PickKind::CuttingPoint, 0, 0, 0}));
  const float expected = std::max(o.min_cut_ring_radius, o.cut_ring_scale * t0.width * 0.5f);
  const Eigen::Vector3f axis = t0.directions[0].graph.axis.normalized();
  for (int i : rings.polylines[0]) {
    const Eigen::Vector3f off = rings.positions[i] - t0.cutting_point;
    EXPECT_NEAR(off.norm(), expected, 1e-5);
    EXPECT_NEAR(off.dot(axis), 0.f, 1e-5) << "the ring lies in the scissors' plane";
  }
  EXPECT_GT(expected, t0.width * 0.5f) << "the ring is outside the peduncle, so it does not hide it";
  // A wider peduncle gets a wider ring.
  Trace wide = trace();
  wide.targets[0].width *= 4;
  const Scene wide_scene = buildScene(wide, Stage::Cut, o);
  const Structure& wide_rings = get(wide_scene, "cut_rings");
  EXPECT_GT((wide_rings.positions[wide_rings.polylines[0][0]] - t0.cutting_point).norm(), expected);
  // The dot at the cut is small; the plane is translucent and outlined.
  EXPECT_LT(get(s, "cut_markers").size, o.marker_size);
  const Structure& planes = get(s, "cut_planes");
  EXPECT_LT(planes.opacity, 0.5f);
  const Structure& rim = get(s, "cut_plane_outlines");
  ASSERT_EQ(rim.elementCount(), 1);
  for (int i : rim.polylines[0]) EXPECT_NEAR((rim.positions[i] - t0.cutting_point).norm(), planes.sizeOf(0), 1e-5);
  EXPECT_TRUE(hasLegend(s, "cutting point"));
  EXPECT_TRUE(hasLegend(s, "scissors"));
}

TEST_F(PicturesTest, EveryColorCodeHasALegend) {
  EXPECT_TRUE(buildScene(trace(), Stage::Raw).legend.empty()) << "the cloud's own colours need no key";
  const Scene svm = buildScene(trace(), Stage::Svm);
  EXPECT_TRUE(hasLegend(svm, "tomato"));
  EXPECT_TRUE(hasLegend(svm, "other"));
  const Scene dag = buildScene(trace(), Stage::Dag);
  std::set<int> roles;
  for (const auto& t : trace().targets)
    for (NodeRole r : t.directions[0].node_roles) roles.insert(static_cast<int>(r));
  for (int r : roles) {
    const auto it = std::find_if(dag.legend.begin(), dag.legend.end(),
                                 [&](const LegendEntry& e) { return e.color == palette::role(r); });
    EXPECT_NE(it, dag.legend.end()) << "no legend row for role " << r;
  }
  SceneOptions by_d;
  by_d.dag_coloring = DagColoring::Mahalanobis;
  EXPECT_TRUE(hasLegend(buildScene(trace(), Stage::Dag, by_d), "D = 0"));
  EXPECT_TRUE(hasLegend(buildScene(trace(), Stage::Clusters), "cluster"));
  EXPECT_TRUE(hasLegend(buildScene(trace(), Stage::Paths), "kept path"));
  EXPECT_TRUE(hasLegend(buildScene(trace(), Stage::Slices), "search direction"));
  SceneOptions none;
  none.legend = false;
  EXPECT_TRUE(buildScene(trace(), Stage::Svm, none).legend.empty());
  // Overlays merge their keys without repeating rows.
  SceneOptions both;
  both.overlays = {Stage::Paths};
  const Scene cut = buildScene(trace(), Stage::Cut, both);
  EXPECT_TRUE(hasLegend(cut, "kept path"));
  EXPECT_TRUE(hasLegend(cut, "cutting point"));
  std::set<std::string> labels;
  for (const LegendEntry& e : cut.legend) EXPECT_TRUE(labels.insert(e.label).second) << e.label;
}

TEST_F(PicturesTest, DagNodeGlyphsAreVoxelSized) {
  const Scene s = buildScene(trace(), Stage::Dag);
  const Structure& nodes = get(s, "dag_nodes");
  const float voxel = std::max(trace().dense.voxelSize(), direction0().graph.thickness);
  for (int e = 0; e < nodes.elementCount(); ++e) EXPECT_FLOAT_EQ(nodes.sizeOf(e), voxel);
}

TEST(CaptureTitle, NamesTheFolderAndTheFile) {
  EXPECT_EQ(captureTitle("../shared/real/20230628_p5/capture.rgbd.json"), "20230628_p5/capture.rgbd.json");
  EXPECT_EQ(captureTitle("/data/20230315_p2/capture.rgbd.json"), "20230315_p2/capture.rgbd.json");
  EXPECT_EQ(captureTitle("capture.pcd"), "capture.pcd");
  EXPECT_EQ(captureTitle("./capture.pcd"), "capture.pcd");
}

TEST_F(PicturesTest, CutLabelsKeepClearOfTheCutRingAndThePlaneRim) {
  const Scene s = buildScene(trace(), Stage::Cut);
  const int w = 640, h = 480;
  for (const char* preset : {"front", "side", "target 0"}) {
    SCOPED_TRACE(preset);
    const Camera cam = presetCamera(parseCameraSpec(preset), s, double(w) / h);
    const auto groups = placeSceneLabels(s, cam, w, h);
    ASSERT_EQ(groups.size(), 1u);
    for (const char* outline : {"cut_rings", "cut_plane_outlines"}) {
      const Structure& o = get(s, outline);
      ASSERT_TRUE(o.on_top);
      for (const PlacedLabel& l : groups[0].labels)
        for (const Eigen::Vector3f& p : o.positions) {
          const auto px = projectToPixel(cam, p.cast<double>(), w, h);
          ASSERT_TRUE(px);
          EXPECT_FALSE(l.box.intersects({px->pixel.x(), px->pixel.y(), 0.01, 0.01})) << outline;
        }
    }
  }
}
