// The studio's labelling tools driven headless: a width
// measurement placed by two synthetic clicks across a generated peduncle is
// read back from the labels document and seen in the captured frame; Ctrl+Z
// and Ctrl+Shift+Z undo and redo it; a handle is dragged; the brush adds
// colour samples; Ctrl+S saves a file that loads back identical.
#include <GLFW/glfw3.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cfloat>
#include <filesystem>

#include "cutpoint/io/cloud_io.h"
#include "cutpoint/io/ground_truth.h"
#include "cutpoint/labels/annotation.h"
#include "cutpoint/render/display.h"
#include "cutpoint/studio/label_tools.h"
#include "cutpoint/studio/studio_app.h"
#include "cutpoint/synth/synth.h"

namespace cutpoint::studio {
namespace {
namespace fs = std::filesystem;

bool isWidthColor(const std::array<std::uint8_t, 3>& p) {  // the overlay's width line, (60, 220, 255)
  return std::abs(p[0] - 60) < 40 && std::abs(p[1] - 220) < 40 && std::abs(p[2] - 255) < 40;
}

class StudioLabelsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    scene::ensureDisplay();
    dir_ = fs::temp_directory_path() / ("cutpoint_studio_labels_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    synth::PlanRequest request;
    request.count = 1;
    request.seed = 11;
    request.format = "ply-binary";
    request.kind = "vertical";
    const synth::ScenePlan plan = synth::planScenes(request).front();
    const synth::GeneratedScene scene = synth::generateScene(plan);
    for (const std::string& f : synth::writeScene(scene, plan, dir_.string()))
      if (isCaptureFile(f)) capture_ = f;
    gt_ = scene.gt;
    ASSERT_FALSE(capture_.empty());
    ASSERT_FALSE(gt_.targets.empty());

    StudioOptions o;
    o.persist = false;
    o.vsync = false;
    o.width = 1280;
    o.height = 720;
    app_ = std::make_unique<StudioApp>(o);
    app_->init();
    app_->open(capture_);
    ASSERT_TRUE(app_->waitForDetection()) << app_->lastError();
    ASSERT_NE(app_->labels().document(), nullptr) << app_->labels().openError();
    // Frame the first target's peduncle so it spans many pixels.
    const auto& centerline = gt_.targets[0].peduncle_centerline;
    scene::Bounds b;
    for (const auto& p : centerline) b.extend(p.cast<float>());
    const float r = static_cast<float>(gt_.targets[0].peduncle_radius_m) * 4;
    b.extend(b.min - Eigen::Vector3f::Constant(r));
    b.extend(b.max + Eigen::Vector3f::Constant(r));
    app_->view().setCamera(scene::frameBounds(b, Eigen::Vector3d(0, 0, 1), -gt_.up, 16.0 / 9.0));
    frames(3);
  }
  void TearDown() override {
    app_.reset();
    fs::remove_all(dir_);
  }

  void frames(int n) {
    for (int i = 0; i < n; ++i) app_->frame(&input_);
  }
  void moveTo(float x, float y) {
    input_.has_mouse = true;
    input_.x = x;
    input_.y = y;
    frames(1);
  }
  void click(float x, float y) {
    moveTo(x, y);
    input_.buttons[0] = true;
    frames(1);
    input_.buttons[0] = false;
    frames(1);
  }
  void drag(float x0, float y0, float x1, float y1, int steps) {
    moveTo(x0, y0);
    input_.buttons[0] = true;
    frames(1);
    for (int i = 1; i <= steps; ++i)
      moveTo(x0 + (x1 - x0) * static_cast<float>(i) / static_cast<float>(steps),
             y0 + (y1 - y0) * static_cast<float>(i) / static_cast<float>(steps));
    input_.buttons[0] = false;
    frames(1);
  }
  void key(int code, bool ctrl, bool shift = false) {
    input_.keys_pressed = {code};
    input_.ctrl = ctrl;
    input_.shift = shift;
    app_->frame(&input_);
    input_.keys_pressed.clear();
    input_.ctrl = input_.shift = false;
    frames(1);
  }
  void park() {
    input_.x = input_.y = -FLT_MAX;
    frames(1);
  }
  // Where a click at window pixel (x, y) snaps to, computed independently of
  // the app with the same camera.
  std::optional<LabelPoint> snapAt(float x, float y) {
    const Rect v = app_->viewRect();
    const ViewGeometry g{app_->view().camera(), app_->view().width(), app_->view().height()};
    return snapToCloud(*app_->trace()->cloud, g, x - v.x, y - v.y);
  }
  // Two window pixels just inside the peduncle's silhouette, across it at
  // the middle of its centreline.
  std::pair<Eigen::Vector2f, Eigen::Vector2f> acrossPeduncle() {
    const auto& t = gt_.targets[0];
    const auto& c = t.peduncle_centerline;
    const Eigen::Vector3d mid = c[c.size() / 2];
    const Eigen::Vector3d tangent = (c.back() - c.front()).normalized();
    const Eigen::Vector3d across = tangent.cross(mid.normalized()).normalized();
    const auto a = app_->windowPixelOf((mid + across * t.peduncle_radius_m * 0.7).cast<float>());
    const auto b = app_->windowPixelOf((mid - across * t.peduncle_radius_m * 0.7).cast<float>());
    EXPECT_TRUE(a && b);
    // ImGui floors the mouse position, so the clicks land on whole pixels.
    return {floorPixel(a.value_or(Eigen::Vector2f::Zero())), floorPixel(b.value_or(Eigen::Vector2f::Zero()))};
  }
  static Eigen::Vector2f floorPixel(const Eigen::Vector2f& p) {
    return Eigen::Vector2f(std::floor(p.x()), std::floor(p.y()));
  }
  int widthPixelsNear(const Eigen::Vector2f& p) {
    RgbImage image;
    app_->frame(&input_, &image);
    int n = 0;
    for (int dy = -4; dy <= 4; ++dy)
      for (int dx = -4; dx <= 4; ++dx)
        n += isWidthColor(image.at(static_cast<int>(p.x()) + dx, static_cast<int>(p.y()) + dy));
    return n;
  }
  const CaptureLabels& labels() { return app_->labels().document()->labels(); }

  fs::path dir_;
  std::string capture_;
  GroundTruth gt_;
  std::unique_ptr<StudioApp> app_;
  SyntheticInput input_;
};

TEST_F(StudioLabelsTest, WidthByTwoClicksReadsBackAndUndoRedoRestoreIt) {
  app_->labels().setTool(LabelTool::Width);
  frames(2);  // the Labels tab opens
  const auto [pa, pb] = acrossPeduncle();
  const auto sa = snapAt(pa.x(), pa.y()), sb = snapAt(pb.x(), pb.y());
  ASSERT_TRUE(sa && sb) << "no cloud point under the peduncle's projection";
  ASSERT_NE(sa->index, sb->index);
  click(pa.x(), pa.y());
  ASSERT_EQ(labels().targets.size(), 1u);           // the first click started a target
  EXPECT_TRUE(labels().targets[0].widths.empty());  // half a measurement is not an edit
  click(pb.x(), pb.y());
  park();
  ASSERT_EQ(labels().targets[0].widths.size(), 1u);
  const WidthMeasurement w = labels().targets[0].widths[0];
  EXPECT_EQ(w.a.index, sa->index);
  EXPECT_EQ(w.b.index, sb->index);
  EXPECT_NEAR(w.width(), (sa->position - sb->position).norm(), 1e-9);
  // Across a peduncle of this radius: millimetres, not centimetres.
  EXPECT_GT(w.width(), 0.2 * gt_.targets[0].peduncle_radius_m);
  EXPECT_LT(w.width(), 4.0 * gt_.targets[0].peduncle_radius_m + 0.004);
  const Eigen::Vector2f mid = (pa + pb) / 2;
  EXPECT_GT(widthPixelsNear(mid), 3) << "the width line is not drawn";

  key(GLFW_KEY_Z, true);  // Ctrl+Z
  EXPECT_TRUE(labels().targets[0].widths.empty());
  EXPECT_EQ(widthPixelsNear(mid), 0);
  key(GLFW_KEY_Z, true, true);  // Ctrl+Shift+Z
  ASSERT_EQ(labels().targets[0].widths.size(), 1u);
  EXPECT_EQ(labels().targets[0].widths[0], w);
  EXPECT_GT(widthPixelsNear(mid), 3);

  key(GLFW_KEY_S, true);  // Ctrl+S
  EXPECT_FALSE(app_->labels().document()->dirty());
  const CaptureLabels saved = loadLabels(labelsPathForCapture(capture_));
  EXPECT_EQ(saved, labels());
}

TEST_F(StudioLabelsTest, DraggingAWidthEndMovesItAndUndoPutsItBack) {
  app_->labels().setTool(LabelTool::Width);
  frames(2);
  const auto [pa, pb] = acrossPeduncle();
  click(pa.x(), pa.y());
  click(pb.x(), pb.y());
  park();
  ASSERT_EQ(labels().targets[0].widths.size(), 1u);
  const WidthMeasurement before = labels().targets[0].widths[0];
  // Drag end b onto the peduncle a quarter of the way up from the fruit.
  const auto& c = gt_.targets[0].peduncle_centerline;
  const auto onto = app_->windowPixelOf(c[c.size() / 4].cast<float>());
  ASSERT_TRUE(onto.has_value());
  const Eigen::Vector2f to = floorPixel(*onto);
  const auto target = snapAt(to.x(), to.y());
  ASSERT_TRUE(target.has_value());
  ASSERT_NE(target->index, before.b.index);
  const auto grab = app_->windowPixelOf(before.b.position.cast<float>());
  ASSERT_TRUE(grab.has_value());
  drag(grab->x(), grab->y(), to.x(), to.y(), 6);
  park();
  const WidthMeasurement after = labels().targets[0].widths[0];
  EXPECT_EQ(after.a, before.a);
  EXPECT_EQ(after.b.index, target->index);
  key(GLFW_KEY_Z, true);
  EXPECT_EQ(labels().targets[0].widths[0], before);
}

TEST_F(StudioLabelsTest, BrushAddsColorSamplesAsOneUndoStep) {
  app_->labels().setTool(LabelTool::Brush);
  frames(2);
  // The fruit's point nearest the sensor: red skin, no calyx.
  const auto& t = gt_.targets[0];
  const Eigen::Vector3d pole = t.fruit_center - t.fruit_center.normalized() * t.fruit_radius_m;
  scene::Bounds b;
  b.extend((t.fruit_center - Eigen::Vector3d::Constant(3 * t.fruit_radius_m)).cast<float>());
  b.extend((t.fruit_center + Eigen::Vector3d::Constant(3 * t.fruit_radius_m)).cast<float>());
  app_->view().setCamera(scene::frameBounds(b, Eigen::Vector3d(0, 0, 1), -gt_.up, 16.0 / 9.0));
  frames(2);
  const auto fruit = app_->windowPixelOf(pole.cast<float>());
  ASSERT_TRUE(fruit.has_value());
  ASSERT_TRUE(app_->viewRect().contains(fruit->x(), fruit->y()));
  drag(fruit->x() - 4, fruit->y(), fruit->x() + 4, fruit->y(), 4);
  park();
  const std::size_t tomato = labels().countSamples(SampleClass::Tomato);
  EXPECT_GT(tomato, 10u);
  EXPECT_EQ(labels().countSamples(SampleClass::Background), 0u);
  // The brushed points are the red fruit's.
  int red = 0;
  for (const auto& [index, cls] : labels().color_samples) {
    const Rgb c = app_->trace()->cloud->colors[index];
    red += c[0] > c[1] && c[0] > c[2];
  }
  EXPECT_GT(red, static_cast<int>(tomato * 7 / 10)) << red << " of " << tomato << " brushed points are red";
  key(GLFW_KEY_Z, true);
  EXPECT_EQ(labels().countSamples(SampleClass::Tomato), 0u);
}

TEST_F(StudioLabelsTest, LabelStartedFromADetectionCarriesItsPoints) {
  ASSERT_FALSE(app_->trace()->targets.empty());
  const LabelledTarget from = labelFromDetection(*app_->trace(), 0);
  ASSERT_TRUE(from.fruit_top.has_value());
  EXPECT_GE(from.fruit_top->index, 0);
  ASSERT_TRUE(app_->labels().apply(edits::AddTarget{from, -1}));
  EXPECT_EQ(labels().targets.size(), 1u);
  if (app_->trace()->targets[0].accepted) {
    EXPECT_TRUE(labels().targets[0].cutting_point.has_value());
    EXPECT_GE(labels().targets[0].centerline.size(), 2u);
    EXPECT_EQ(labels().targets[0].widths.size(), 1u);
  }
}

}  // namespace
}  // namespace cutpoint::studio

namespace cutpoint::studio {
namespace {

TEST(LabelTools, SnappingUsesTheViewsProjectionAndPrefersTheFrontPoint) {
  Cloud cloud;
  ViewGeometry view;
  view.width = 640;
  view.height = 480;
  view.camera.position = Eigen::Vector3d(0.02, -0.01, 0.0);
  const Eigen::Vector3f eye = view.camera.position.cast<float>(), front(0.01f, 0.02f, 0.5f);
  // Point 1 lies behind point 0 on the same viewing ray.
  cloud.points = {front, eye + (front - eye) * 1.6f, {NAN, NAN, NAN}, {-0.05f, 0.0f, 0.6f}};
  cloud.colors.assign(cloud.points.size(), Rgb{200, 30, 30});
  view.camera.focal_point = Eigen::Vector3d(0.0, 0.0, 0.6);
  view.camera.view_up = Eigen::Vector3d(0.1, -1, 0);
  view.camera.view_angle_deg = 40;
  for (int i : {0, 3}) {
    const auto p = scene::projectToPixel(view.camera, cloud.points[i].cast<double>(), view.width, view.height);
    ASSERT_TRUE(p.has_value());
    const auto snapped = snapToCloud(cloud, view, p->pixel.x() + 2, p->pixel.y() - 1);
    ASSERT_TRUE(snapped.has_value());
    EXPECT_EQ(snapped->index, i);  // for point 0, the front one of the two on its ray
    EXPECT_FALSE(snapToCloud(cloud, view, p->pixel.x() + 40, p->pixel.y()).has_value() &&
                 snapToCloud(cloud, view, p->pixel.x() + 40, p->pixel.y())->index == i);
    const auto box =
        pointsInRectangle(cloud, view, p->pixel.x() - 1, p->pixel.y() - 1, p->pixel.x() + 1, p->pixel.y() + 1);
    EXPECT_NE(std::find(box.begin(), box.end(), static_cast<std::uint32_t>(i)), box.end());
  }
  // The hidden point 1 is not selected by a brush over both.
  const auto p0 = scene::projectToPixel(view.camera, cloud.points[0].cast<double>(), view.width, view.height);
  const auto brushed = pointsInCircle(cloud, view, p0->pixel.x(), p0->pixel.y(), 10);
  EXPECT_NE(std::find(brushed.begin(), brushed.end(), 0u), brushed.end());
  EXPECT_EQ(std::find(brushed.begin(), brushed.end(), 1u), brushed.end());
}

}  // namespace
}  // namespace cutpoint::studio
