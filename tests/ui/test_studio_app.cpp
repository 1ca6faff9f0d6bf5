// The studio driven headless through its application object: a hand-built
// Trace (tests/ui/trace_fixture.h) is shown, the stages are stepped with
// synthetic key presses, nodes are selected by synthetic clicks at their
// projected positions, and every check reads the pixels of a captured frame
// of the whole window, not only internal state.
#include <GLFW/glfw3.h>
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "cutpoint/io/errors.h"
#include "cutpoint/pipeline/config.h"
#include "cutpoint/render/display.h"
#include "cutpoint/scene/scene_builder.h"
#include "cutpoint/studio/inspect.h"
#include "cutpoint/studio/studio_app.h"
#include "trace_fixture.h"

namespace cutpoint::studio {
namespace {
using scene::PickId;
using scene::PickKind;
using scene::Stage;

constexpr int kWidth = 1280, kHeight = 720;

StudioOptions headlessOptions() {
  StudioOptions o;
  o.persist = false;
  o.vsync = false;
  o.width = kWidth;
  o.height = kHeight;
  o.stage = "raw";
  return o;
}

bool near(const std::array<std::uint8_t, 3>& px, const scene::Color& c, int tolerance) {
  return std::abs(px[0] - std::lround(c.r * 255)) <= tolerance &&
         std::abs(px[1] - std::lround(c.g * 255)) <= tolerance && std::abs(px[2] - std::lround(c.b * 255)) <= tolerance;
}

// Pixels within `radius` of (x, y) satisfying `pred`.
template <class Pred>
int countAround(const RgbImage& image, float x, float y, int radius, Pred pred) {
  int count = 0;
  for (int dy = -radius; dy <= radius; ++dy)
    for (int dx = -radius; dx <= radius; ++dx) {
      const int px = static_cast<int>(std::lround(x)) + dx, py = static_cast<int>(std::lround(y)) + dy;
      if (dx * dx + dy * dy > radius * radius || px < 0 || py < 0 || px >= image.width || py >= image.height) continue;
      if (pred(image.at(px, py))) ++count;
    }
  return count;
}

bool isRedPixel(const std::array<std::uint8_t, 3>& p) { return p[0] > 120 && p[0] > 2 * p[1] && p[0] > 2 * p[2]; }

class StudioAppTest : public ::testing::Test {
 protected:
  void SetUp() override {
    scene::ensureDisplay();
    app_ = std::make_unique<StudioApp>(headlessOptions());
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
  // A real click: the cursor arrives, the button goes down, then up.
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
  void pressKey(int key) {
    SyntheticInput in;
    in.has_mouse = true;
    in.x = in.y = -FLT_MAX;
    in.keys_pressed = {key};
    app_->frame(&in);
    in.keys_pressed.clear();
    app_->frame(&in);
  }
  Eigen::Vector2f pixelOf(const Eigen::Vector3f& world) {
    const auto p = app_->windowPixelOf(world);
    EXPECT_TRUE(p.has_value());
    return p ? *p : Eigen::Vector2f(-1, -1);
  }
  const DirectionTrace& direction0() { return trace_->targets[0].directions[0]; }

  std::unique_ptr<StudioApp> app_;
  std::shared_ptr<const Trace> trace_;
};

TEST_F(StudioAppTest, RawStageShowsRedFruitPixelsWhereTheFruitIs) {
  const RgbImage image = capture();
  ASSERT_EQ(image.width, kWidth);
  ASSERT_EQ(image.height, kHeight);
  const fixture::FixtureGeometry g;
  for (const Eigen::Vector3f& c : g.fruit_center) {
    const Eigen::Vector2f p = pixelOf(c - Eigen::Vector3f(0, 0, g.fruit_radius));  // the sensor-facing pole
    ASSERT_TRUE(app_->viewRect().contains(p.x(), p.y()));
    // 29 pixels within 3 px; the 2 px points of the fruit's surface cover about half.
    EXPECT_GT(countAround(image, p.x(), p.y(), 3, isRedPixel), 8) << "no red fruit at " << p.transpose();
  }
  // Outside the view (the panels) there is no fruit red.
  const Rect v = app_->viewRect();
  EXPECT_EQ(countAround(image, v.x * 0.5f, v.y + v.h * 0.5f, 5, isRedPixel), 0);
}

TEST_F(StudioAppTest, RightArrowStepsThroughEveryStageAndEachLooksDifferent) {
  std::set<std::vector<std::uint8_t>> views;
  for (int i = 0; i < scene::kStageCount; ++i) {
    EXPECT_EQ(scene::stageIndex(app_->stage()), i);
    frames(1);  // the full picture after the first, thinned frame of a step
    const RgbImage image = capture();
    // The 3D view's pixels only (the stage bar changes too, and must not count).
    const Rect v = app_->viewRect();
    std::vector<std::uint8_t> view;
    for (int y = static_cast<int>(v.y) + 30; y < static_cast<int>(v.y + v.h); ++y)
      for (int x = static_cast<int>(v.x); x < static_cast<int>(v.x + v.w); ++x) {
        const auto p = image.at(x, y);
        view.insert(view.end(), p.begin(), p.end());
      }
    views.insert(view);
    pressKey(GLFW_KEY_RIGHT);
  }
  EXPECT_EQ(app_->stage(), Stage::Cut);  // the last stage stays put
  EXPECT_EQ(views.size(), static_cast<std::size_t>(scene::kStageCount)) << "some stages draw the same picture";
  pressKey(GLFW_KEY_LEFT);
  EXPECT_EQ(app_->stage(), Stage::Paths);
}

TEST_F(StudioAppTest, DagStageDrawsNodeGlyphsInTheirRoleColors) {
  app_->setStage(Stage::Dag);
  app_->layers().raw_under = false;  // the sensor-facing raw points would veil the glyphs
  app_->layersChanged();
  frames(2);
  const RgbImage image = capture();
  const DirectionTrace& d = direction0();
  int checked = 0;
  std::set<int> roles;
  for (int n = 0; n < static_cast<int>(d.graph.nodes.size()); ++n) {
    const Eigen::Vector2f p = pixelOf(d.graph.nodes[n].center);
    const scene::Color expected = scene::palette::role(static_cast<int>(d.node_roles[n]));
    // Lit spheres facing the sensor's headlight keep their colour at the centre.
    if (countAround(image, p.x(), p.y(), 2, [&](const auto& px) { return near(px, expected, 45); }) > 0) ++checked;
    roles.insert(static_cast<int>(d.node_roles[n]));
  }
  EXPECT_GE(roles.size(), 2u);
  EXPECT_GE(checked, static_cast<int>(d.graph.nodes.size() * 3 / 4)) << checked << " of " << d.graph.nodes.size();
}

TEST_F(StudioAppTest, ClickOnAProjectedNodeSelectsItAndDrawsTheHighlight) {
  app_->setStage(Stage::Dag);
  frames(2);
  const DirectionTrace& d = direction0();
  const int node = d.choice.node;
  ASSERT_GE(node, 0);
  const Eigen::Vector2f p = pixelOf(d.graph.nodes[node].center);
  EXPECT_FALSE(app_->selection().valid());
  click(p.x(), p.y());
  const PickId& s = app_->selection();
  EXPECT_EQ(s.kind, PickKind::Node);
  EXPECT_EQ(s.target, 0);
  EXPECT_EQ(s.direction, 0);
  EXPECT_EQ(s.index, node);
  const RgbImage image = capture();
  EXPECT_GT(
      countAround(image, p.x(), p.y(), 10, [](const auto& px) { return near(px, scene::palette::selection(), 30); }),
      10);
  // The inspector explains the chosen node.
  const SelectionInfo info = describeSelection(*trace_, s);
  ASSERT_FALSE(info.why.empty());
  EXPECT_NE(info.why.front().find("Chosen"), std::string::npos) << info.why.front();
  // Escape clears it, and the highlight goes.
  pressKey(GLFW_KEY_ESCAPE);
  EXPECT_FALSE(app_->selection().valid());
  const RgbImage cleared = capture();
  EXPECT_EQ(
      countAround(cleared, p.x(), p.y(), 10, [](const auto& px) { return near(px, scene::palette::selection(), 30); }),
      0);
}

TEST_F(StudioAppTest, CutStageDrawsTheMarkerAtTheTracesCuttingPoint) {
  app_->setStage(Stage::Cut);
  frames(2);
  const RgbImage image = capture();
  ASSERT_TRUE(trace_->targets[0].accepted);
  const Eigen::Vector2f cut = pixelOf(trace_->targets[0].cutting_point);
  auto magenta = [](const auto& px) { return near(px, scene::palette::cutMarker(), 40); };
  EXPECT_GT(countAround(image, cut.x(), cut.y(), 7, magenta), 15) << "no cut marker at " << cut.transpose();
  // Nowhere near the rejected second fruit.
  ASSERT_FALSE(trace_->targets[1].accepted);
  const Eigen::Vector2f other = pixelOf(trace_->targets[1].fruit_top);
  EXPECT_EQ(countAround(image, other.x(), other.y(), 7, magenta), 0);
}

TEST_F(StudioAppTest, HoveringTheCurveHighlightsThatNodeInTheViewAndClickSelectsIt) {
  app_->setStage(Stage::Paths);
  frames(2);
  const Rect c = app_->curvesRect();
  // Sweep the middle of the curves panel's first column until a node is hovered.
  SyntheticInput in;
  in.has_mouse = true;
  std::optional<PickId> hovered;
  for (float x = c.x + 70; x < c.x + c.w / 3 && !hovered; x += 4) {
    in.x = x;
    in.y = c.y + c.h * 0.5f;
    app_->frame(&in);
    hovered = app_->hovered();
  }
  ASSERT_TRUE(hovered.has_value()) << "no curve point under the cursor";
  EXPECT_EQ(hovered->kind, PickKind::Node);
  EXPECT_EQ(hovered->target, 0);
  RgbImage image;
  app_->frame(&in, &image);
  const Eigen::Vector2f p = pixelOf(direction0().graph.nodes[hovered->index].center);
  EXPECT_GT(
      countAround(image, p.x(), p.y(), 10, [](const auto& px) { return near(px, scene::palette::selection(), 30); }), 5)
      << "hovered node " << hovered->index << " not highlighted at " << p.transpose();
  in.buttons[0] = true;
  app_->frame(&in);
  in.buttons[0] = false;
  app_->frame(&in);
  EXPECT_EQ(app_->selection(), *hovered);
}

TEST_F(StudioAppTest, SelectingATargetFramesIt) {
  app_->setStage(Stage::Cut);
  frames(1);
  const scene::Camera before = app_->view().camera();
  app_->selectTarget(1);
  frames(2);
  EXPECT_EQ(app_->selection().kind, PickKind::CuttingPoint);
  EXPECT_EQ(app_->selection().target, 1);
  const scene::Camera after = app_->view().camera();
  EXPECT_GT((after.position - before.position).norm(), 1e-3);
  // The framed target sits in the middle of the view.
  const Eigen::Vector2f p = pixelOf(trace_->targets[1].fruit_top);
  const Rect v = app_->viewRect();
  EXPECT_NEAR(p.x(), v.x + v.w / 2, v.w * 0.3f);
  EXPECT_NEAR(p.y(), v.y + v.h / 2, v.h * 0.3f);
}

TEST_F(StudioAppTest, OrbitingMovesThePictureAndKeepsTheFruitInView) {
  const RgbImage before = capture();
  app_->orbit(25, 10);
  frames(1);
  const RgbImage after = capture();
  long diff = 0;
  for (std::size_t i = 0; i < before.pixels.size(); ++i) diff += std::abs(before.pixels[i] - after.pixels[i]);
  EXPECT_GT(diff, 1000);
  const Rect v = app_->viewRect();
  int red = 0;
  for (int y = static_cast<int>(v.y); y < static_cast<int>(v.y + v.h); y += 2)
    for (int x = static_cast<int>(v.x); x < static_cast<int>(v.x + v.w); x += 2) red += isRedPixel(after.at(x, y));
  EXPECT_GT(red, 100);
}

}  // namespace
}  // namespace cutpoint::studio

namespace cutpoint::studio {
namespace {

// Every DetectorConfig knob (as the core writes a config file) has a row in
// the Parameters panel, and no row names a key the core does not know.
TEST(StudioParameters, PanelCoversEveryConfigKey) {
  const nlohmann::json config = nlohmann::json::parse(configToJsonText(DetectorConfig{}));
  std::set<std::string> config_keys, panel_keys;
  for (auto it = config.begin(); it != config.end(); ++it) config_keys.insert(it.key());
  for (const std::string& k : parameterKeys()) EXPECT_TRUE(panel_keys.insert(k).second) << "twice: " << k;
  EXPECT_EQ(panel_keys, config_keys);
}

TEST_F(StudioAppTest, ConfigSavedFromTheAppLoadsBackWithTheChangedKnob) {
  const std::string file =
      (std::filesystem::temp_directory_path() / ("cutpoint_studio_config_" + std::to_string(::getpid()) + ".json"))
          .string();
  DetectorConfig changed = app_->config();
  changed.hill_climb_restarts = 33;
  changed.calyx_height = 0.012f;
  app_->setConfig(changed);  // a shown trace has no file behind it: nothing re-runs
  EXPECT_FALSE(app_->detectionBusy());
  app_->saveConfigFile(file);
  const DetectorConfig loaded = loadConfig(file);
  EXPECT_EQ(loaded.hill_climb_restarts, 33);
  EXPECT_FLOAT_EQ(loaded.calyx_height, 0.012f);
  app_->setConfig(DetectorConfig{});
  app_->loadConfigFile(file);
  EXPECT_EQ(app_->config().hill_climb_restarts, 33);
  std::filesystem::remove(file);
  EXPECT_THROW(app_->loadConfigFile(file), InputError);
}

}  // namespace
}  // namespace cutpoint::studio
