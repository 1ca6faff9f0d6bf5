// The studio's DAG panel linked to the 3D view (a click on a node circle
// selects the node in 3D; a node picked in 3D is ringed in the panel), and
// the Targets list's filter and sort. Driven headless with synthetic input;
// checks read the pixels of captured frames.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>

#include "cutpoint/render/display.h"
#include "cutpoint/scene/scene_builder.h"
#include "cutpoint/studio/studio_app.h"
#include "cutpoint/studio/target_list.h"
#include "trace_fixture.h"

namespace cutpoint::studio {
namespace {
using scene::PickId;
using scene::PickKind;
using scene::Stage;

bool near(const std::array<std::uint8_t, 3>& px, const scene::Color& c, int tolerance) {
  return std::abs(px[0] - std::lround(c.r * 255)) <= tolerance &&
         std::abs(px[1] - std::lround(c.g * 255)) <= tolerance && std::abs(px[2] - std::lround(c.b * 255)) <= tolerance;
}

int countAround(const RgbImage& image, float x, float y, int radius, const scene::Color& c, int tolerance) {
  int count = 0;
  for (int dy = -radius; dy <= radius; ++dy)
    for (int dx = -radius; dx <= radius; ++dx) {
      const int px = static_cast<int>(std::lround(x)) + dx, py = static_cast<int>(std::lround(y)) + dy;
      if (dx * dx + dy * dy > radius * radius || px < 0 || py < 0 || px >= image.width || py >= image.height) continue;
      count += near(image.at(px, py), c, tolerance);
    }
  return count;
}

class StudioPictures : public ::testing::Test {
 protected:
  void SetUp() override {
    scene::ensureDisplay();
    StudioOptions o;
    o.persist = false;
    o.vsync = false;
    o.width = 1280;
    o.height = 720;
    o.stage = "dag";
    app_ = std::make_unique<StudioApp>(o);
    app_->init();
    trace_ = std::make_shared<const Trace>(fixture::makeFixtureTrace());
    app_->showTrace(trace_, "fixture");
    frames(3);
  }
  void frames(int n, const SyntheticInput* input = nullptr) {
    for (int i = 0; i < n; ++i) app_->frame(input);
  }
  RgbImage capture() {
    RgbImage image;
    app_->frame(nullptr, &image);
    return image;
  }
  void moveTo(float x, float y) {
    SyntheticInput in;
    in.has_mouse = true;
    in.x = x;
    in.y = y;
    app_->frame(&in);
    app_->frame(&in);
  }
  void click(float x, float y) {
    SyntheticInput in;
    in.has_mouse = true;
    in.x = x;
    in.y = y;
    app_->frame(&in);
    in.buttons[0] = true;
    app_->frame(&in);
    in.buttons[0] = false;
    app_->frame(&in);
    in.x = in.y = -FLT_MAX;
    app_->frame(&in);
  }
  std::unique_ptr<StudioApp> app_;
  std::shared_ptr<const Trace> trace_;
};

}  // namespace

TEST_F(StudioPictures, ClickingANodeInTheDagPanelSelectsItInThe3DView) {
  const DirectionTrace& d = trace_->targets[0].directions[0];
  ASSERT_EQ(app_->dagLayout().target, 0);
  ASSERT_EQ(app_->dagLayout().nodes.size(), d.graph.nodes.size());
  const int node = d.choice.node;
  const auto in_panel = app_->dagPixelOf(node);
  ASSERT_TRUE(in_panel.has_value()) << "the chosen node is not drawn in the DAG panel";
  EXPECT_TRUE(app_->dagRect().contains(in_panel->x(), in_panel->y()));
  // Hovering it shows it in 3D (the hover highlight) before any click.
  moveTo(in_panel->x(), in_panel->y());
  ASSERT_TRUE(app_->hovered().has_value());
  EXPECT_EQ(*app_->hovered(), (PickId{PickKind::Node, node, 0, 0}));
  click(in_panel->x(), in_panel->y());
  EXPECT_EQ(app_->selection(), (PickId{PickKind::Node, node, 0, 0}));
  EXPECT_EQ(app_->dagSelectedNode(), node);
  // The 3D view draws the selection highlight where the node is.
  const RgbImage image = capture();
  const auto in_view = app_->windowPixelOf(d.graph.nodes[node].center);
  ASSERT_TRUE(in_view.has_value());
  EXPECT_GT(countAround(image, in_view->x(), in_view->y(), 10, scene::palette::selection(), 30), 10);
  // And the panel rings the node in the selection colour.
  const auto again = app_->dagPixelOf(node);
  ASSERT_TRUE(again.has_value());
  EXPECT_GT(countAround(image, again->x(), again->y(), 16, scene::palette::selection(), 30), 8);
}

TEST_F(StudioPictures, ANodePickedInThe3DViewIsRingedInTheDagPanel) {
  const DirectionTrace& d = trace_->targets[0].directions[0];
  // Another node than the chosen one, whose centre the 3D view shows.
  const auto& kept = d.paths.paths[d.choice.path];
  const int node = kept.size() > 2 && kept[1] != d.choice.node ? kept[1] : d.choice.node;
  const auto in_view = app_->windowPixelOf(d.graph.nodes[node].center);
  ASSERT_TRUE(in_view.has_value());
  click(in_view->x(), in_view->y());
  ASSERT_EQ(app_->selection().kind, PickKind::Node);
  const int picked = app_->selection().index;
  EXPECT_EQ(app_->dagSelectedNode(), picked);
  const RgbImage image = capture();
  const auto in_panel = app_->dagPixelOf(picked);
  ASSERT_TRUE(in_panel.has_value());
  EXPECT_GT(countAround(image, in_panel->x(), in_panel->y(), 16, scene::palette::selection(), 30), 8);
}

TEST_F(StudioPictures, TargetsListFiltersAndSortsAcceptedFirst) {
  // A frame of five targets: 1 and 3 accepted, 3 with the lower D and nearer.
  Trace t = *trace_;
  t.targets.resize(5, t.targets[1]);  // copies of the rejected one
  for (int i = 0; i < 5; ++i) {
    t.targets[i].accepted = false;
    t.targets[i].fruit_top = Eigen::Vector3f(0, 0, 0.3f + 0.1f * static_cast<float>(4 - i));  // 4 nearest
  }
  t.targets[1].accepted = t.targets[3].accepted = true;
  t.targets[1].mahalanobis = 2.5;
  t.targets[3].mahalanobis = 0.7;
  t.targets[1].cutting_point = Eigen::Vector3f(0, 0, 0.9f);
  t.targets[3].cutting_point = Eigen::Vector3f(0, 0, 0.5f);
  EXPECT_EQ(orderTargets(t, TargetFilter::All, TargetSort::ByD), (std::vector<int>{3, 1, 0, 2, 4}));
  EXPECT_EQ(orderTargets(t, TargetFilter::All, TargetSort::ById), (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_EQ(orderTargets(t, TargetFilter::All, TargetSort::ByDistance), (std::vector<int>{3, 1, 4, 2, 0}));
  EXPECT_EQ(orderTargets(t, TargetFilter::Accepted, TargetSort::ByD), (std::vector<int>{3, 1}));
  EXPECT_EQ(orderTargets(t, TargetFilter::Rejected, TargetSort::ByDistance), (std::vector<int>{4, 2, 0}));
  // The app lists what the panel shows: by default every target, accepted first by D.
  app_->showTrace(std::make_shared<const Trace>(t), "five");
  frames(2);
  EXPECT_EQ(app_->targetFilter(), TargetFilter::All);
  EXPECT_EQ(app_->targetSort(), TargetSort::ByD);
  EXPECT_EQ(app_->listedTargets(), (std::vector<int>{3, 1, 0, 2, 4}));
  app_->setTargetOrder(TargetFilter::Accepted, TargetSort::ByDistance);
  frames(1);
  EXPECT_EQ(app_->listedTargets(), (std::vector<int>{3, 1}));
}

}  // namespace cutpoint::studio
