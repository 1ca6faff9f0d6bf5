// The studio's image panel driven headless on a generated RGB-D
// capture: a click on a pixel of the image selects that pixel's cloud point,
// which the 3D view then shows selected; a click in the 3D view marks the
// same point on the image; a width pair placed on the image by two clicks
// reads back in mm as the peduncle's diameter; a click where the pixel has
// no depth gives an estimated point; a labelled point dragged on the image
// (by a script, through the panel) moves and undo puts it back; the image
// model's own arithmetic (fitted intrinsics, foreground depth) on a hand-made
// organized cloud.
#include <GLFW/glfw3.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cfloat>
#include <filesystem>

#include "cutpoint/io/cloud_io.h"
#include "cutpoint/io/ground_truth.h"
#include "cutpoint/labels/annotation.h"
#include "cutpoint/render/display.h"
#include "cutpoint/scene/image_overlay.h"
#include "cutpoint/studio/inspect.h"
#include "cutpoint/studio/script.h"
#include "cutpoint/studio/script_runner.h"
#include "cutpoint/studio/studio_app.h"
#include "cutpoint/synth/synth.h"

namespace cutpoint::studio {
namespace {
namespace fs = std::filesystem;
using scene::PickKind;

// --- The model, without a window -------------------------------------------------

// A 40x30 organized cloud through known intrinsics: a wall at 1 m with a thin
// bar at 0.5 m in front of it (columns 18..21), and a hole without depth.
std::shared_ptr<Cloud> barCloud() {
  auto cloud = std::make_shared<Cloud>();
  cloud->width = 40;
  cloud->height = 30;
  const double fx = 50, fy = 52, cx = 19.5, cy = 14.5;
  for (int v = 0; v < 30; ++v)
    for (int u = 0; u < 40; ++u) {
      const bool hole = u >= 5 && u <= 8 && v >= 5 && v <= 8;
      const double z = (u >= 18 && u <= 21) ? 0.5 : 1.0;
      const float nan = std::numeric_limits<float>::quiet_NaN();
      cloud->points.push_back(hole ? Eigen::Vector3f(nan, nan, nan)
                                   : Eigen::Vector3f(static_cast<float>((u - cx) * z / fx),
                                                     static_cast<float>((v - cy) * z / fy), static_cast<float>(z)));
      cloud->colors.push_back({static_cast<std::uint8_t>(u * 6), static_cast<std::uint8_t>(v * 8), 100});
    }
  return cloud;
}

TEST(ImageModel, FitsTheIntrinsicsTheCloudWasMadeWith) {
  const auto image = scene::captureImageOf(barCloud());
  ASSERT_TRUE(image);
  EXPECT_NEAR(image->k.fx, 50, 1e-3);
  EXPECT_NEAR(image->k.fy, 52, 1e-3);
  EXPECT_NEAR(image->k.cx, 19.5, 1e-3);
  EXPECT_NEAR(image->k.cy, 14.5, 1e-3);
  const auto px = image->project(image->cloud->points[image->index(30, 7)].cast<double>());
  ASSERT_TRUE(px);
  EXPECT_NEAR(px->x(), 30, 1e-3);
  EXPECT_NEAR(px->y(), 7, 1e-3);
  Cloud flat = *barCloud();
  flat.width = static_cast<int>(flat.size());
  flat.height = 1;
  EXPECT_FALSE(scene::captureImageOf(std::make_shared<const Cloud>(flat))) << "an unorganized cloud has no image";
}

TEST(ImageModel, APixelWithoutDepthTakesItsNeighboursDepthMarkedEstimated) {
  const auto image = scene::captureImageOf(barCloud());
  ASSERT_TRUE(image);
  const auto measured = scene::pointAtPixel(*image, 30, 20);
  ASSERT_TRUE(measured);
  EXPECT_FALSE(measured->estimated);
  EXPECT_EQ(measured->index, static_cast<std::int64_t>(image->index(30, 20)));
  const auto estimated = scene::pointAtPixel(*image, 6, 6);
  ASSERT_TRUE(estimated);
  EXPECT_TRUE(estimated->estimated);
  EXPECT_EQ(estimated->index, -1);
  EXPECT_NEAR(estimated->position.z(), 1.0, 1e-6);
  const auto again = image->project(estimated->position);
  EXPECT_NEAR(again->x(), 6, 1e-6);
  EXPECT_NEAR(again->y(), 6, 1e-6);
  scene::ImageDepthSettings tight;
  tight.search_radius_px = 1;
  EXPECT_FALSE(scene::pointAtPixel(*image, 6, 6, tight)) << "no depth within one pixel of the hole's middle";
}

TEST(ImageModel, AWidthAcrossAThinBarTakesTheBarsDepthNotTheWallBehind) {
  const auto image = scene::captureImageOf(barCloud());
  ASSERT_TRUE(image);
  // The clicks land on the wall just beside the bar (columns 17 and 22).
  const auto ends = scene::widthOnImage(*image, Eigen::Vector2d(17, 10), Eigen::Vector2d(22, 10));
  ASSERT_TRUE(ends);
  EXPECT_NEAR(ends->first.position.z(), 0.5, 1e-6);
  EXPECT_NEAR(ends->second.position.z(), 0.5, 1e-6);
  EXPECT_TRUE(ends->first.estimated) << "its own pixel saw the wall at 1 m";
  EXPECT_NEAR((ends->first.position - ends->second.position).norm(), 5 * 0.5 / 50, 1e-6);
  // Drawn inside the hole, where no pixel on the line has depth: the wall's, estimated.
  const auto inside = scene::widthOnImage(*image, Eigen::Vector2d(6, 6), Eigen::Vector2d(7, 7));
  ASSERT_TRUE(inside);
  EXPECT_TRUE(inside->first.estimated && inside->second.estimated);
  EXPECT_NEAR(inside->first.position.z(), 1.0, 1e-6);
}

// --- The studio -----------------------------------------------------------------------

class StudioImageTest : public ::testing::Test {
 protected:
  void SetUp() override {
    scene::ensureDisplay();
    dir_ = fs::temp_directory_path() / ("cutpoint_studio_image_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    synth::PlanRequest request;
    request.count = 1;
    request.seed = 5;
    request.format = "rgbd";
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
    o.width = 1600;
    o.height = 900;
    app_ = std::make_unique<StudioApp>(o);
    app_->init();
    app_->setImageSideBySide(true);
    app_->open(capture_);
    ASSERT_TRUE(app_->waitForDetection()) << app_->lastError();
    frames(3);
    ASSERT_TRUE(app_->imageView().available()) << app_->imageView().error();
  }
  void TearDown() override {
    app_.reset();
    fs::remove_all(dir_);
  }
  void frames(int n) {
    for (int i = 0; i < n; ++i) app_->frame(&input_);
  }
  void click(const Eigen::Vector2f& w) {
    input_.has_mouse = true;
    input_.x = w.x();
    input_.y = w.y();
    frames(1);
    input_.buttons[0] = true;
    frames(1);
    input_.buttons[0] = false;
    frames(1);
    input_.x = input_.y = -FLT_MAX;
    frames(1);
  }
  Eigen::Vector2f windowOfImage(const Eigen::Vector2d& p) {
    const auto w = app_->windowPixelOfImage(p);
    EXPECT_TRUE(w);
    EXPECT_TRUE(app_->imageRect().contains(w->x(), w->y())) << "image pixel " << p.transpose() << " not shown";
    return *w;
  }
  const scene::CaptureImage& image() { return *app_->imageView().image(); }

  fs::path dir_;
  std::string capture_;
  GroundTruth gt_;
  std::unique_ptr<StudioApp> app_;
  SyntheticInput input_;
};

TEST_F(StudioImageTest, ClickingAPixelSelectsItsPointWhichThe3dViewShows) {
  // A pixel on the first fruit (it has depth), away from every marker.
  const auto fruit = image().project(gt_.targets[0].fruit_center - gt_.up * gt_.targets[0].fruit_radius_m * -0.3);
  ASSERT_TRUE(fruit);
  const Eigen::Vector2i px = fruit->array().round().cast<int>();
  ASSERT_TRUE(image().hasDepth(px.x(), px.y()));
  app_->imageView().setZoom(6, px.cast<double>());
  frames(1);
  click(windowOfImage(px.cast<double>()));
  ASSERT_EQ(app_->selection().kind, PickKind::Point) << "selection kind " << static_cast<int>(app_->selection().kind);
  EXPECT_EQ(app_->selection().index, static_cast<int>(image().index(px.x(), px.y())));
  // The 3D view has the same selection, at its own projection of that point.
  const Eigen::Vector3f world = image().cloud->points[image().index(px.x(), px.y())];
  const auto in3d = app_->windowPixelOf(world);
  ASSERT_TRUE(in3d);
  EXPECT_TRUE(app_->viewRect().contains(in3d->x(), in3d->y()));
  const auto marked = app_->imageSelectionPixel();
  ASSERT_TRUE(marked);
  EXPECT_NEAR((*marked - px.cast<double>()).norm(), 0, 1e-9);
}

TEST_F(StudioImageTest, ClickingInThe3dViewMarksTheSamePointOnTheImage) {
  app_->cameraPreset("front");
  frames(2);
  const Eigen::Vector3f world = gt_.targets[0].fruit_center.cast<float>() -
                                Eigen::Vector3f(0, 0, static_cast<float>(gt_.targets[0].fruit_radius_m));
  const auto in3d = app_->windowPixelOf(world);
  ASSERT_TRUE(in3d);
  click(*in3d);
  ASSERT_EQ(app_->selection().kind, PickKind::Point) << "the 3D click picked no point";
  const int index = app_->selection().index;
  const auto marked = app_->imageSelectionPixel();
  ASSERT_TRUE(marked);
  EXPECT_EQ(marked->cast<int>(), image().pixelOf(static_cast<std::size_t>(index)));
  // And the ring is drawn there: white or cyan pixels around it in the window.
  const RgbImage shot = app_->captureWindow();
  const Eigen::Vector2f c = windowOfImage(*marked);
  const float r = std::max(6.f, static_cast<float>(app_->imageView().viewport().zoom) * 0.75f);
  int ring = 0;
  for (int k = 0; k < 32; ++k) {
    const double a = k * 2 * M_PI / 32;
    const int x = static_cast<int>(std::lround(c.x() + (r + 1) * std::cos(a)));
    const int y = static_cast<int>(std::lround(c.y() + (r + 1) * std::sin(a)));
    const auto p = shot.at(x, y);
    if ((p[0] > 200 && p[1] > 200 && p[2] > 200) || (p[0] < 80 && p[1] > 180 && p[2] > 200)) ++ring;
  }
  EXPECT_GE(ring, 16) << "no selection ring on the image around " << c.transpose();
}

TEST_F(StudioImageTest, AWidthPairPlacedOnTheImageReadsBackInMillimetres) {
  const GroundTruthTarget& g = gt_.targets[0];
  const auto& cl = g.peduncle_centerline;
  const Eigen::Vector3d mid = cl[cl.size() / 2];
  const auto a = image().project(cl[cl.size() / 2 - 2]), b = image().project(cl[cl.size() / 2 + 2]);
  const auto m = image().project(mid);
  ASSERT_TRUE(a && b && m);
  const Eigen::Vector2d along = (*b - *a).normalized(), across(-along.y(), along.x());
  const double radius_px = g.peduncle_radius_m * image().k.fx / mid.z();
  ASSERT_GT(radius_px, 1.0) << "the generated peduncle is too thin on the image to measure";
  app_->imageView().setZoom(12, *m);
  app_->labels().setTool(LabelTool::Width);
  frames(3);  // the Labels tab opens
  const Eigen::Vector2d p0 = *m - across * radius_px, p1 = *m + across * radius_px;
  click(windowOfImage(p0));
  click(windowOfImage(p1));
  const AnnotationDocument* doc = app_->labels().document();
  ASSERT_NE(doc, nullptr);
  ASSERT_EQ(doc->labels().targets.size(), 1u) << app_->status();
  ASSERT_EQ(doc->labels().targets[0].widths.size(), 1u) << app_->status();
  const double width_mm = doc->labels().targets[0].widths[0].width() * 1e3;
  // What two clicks 2r apart on the image are at the peduncle's depth,
  // within the half pixel each click may round by.
  const double pixel_mm = mid.z() / image().k.fx * 1e3;
  EXPECT_NEAR(width_mm, g.peduncle_radius_m * 2e3, 2 * pixel_mm + 0.3) << "status: " << app_->status();
  EXPECT_NE(app_->status().find("mm"), std::string::npos) << app_->status();
  // Undo takes it away again, as for 3D labels.
  input_.keys_pressed = {GLFW_KEY_Z};
  input_.ctrl = true;
  frames(1);
  input_.keys_pressed.clear();
  input_.ctrl = false;
  frames(1);
  EXPECT_TRUE(app_->labels().document()->labels().targets[0].widths.empty());
}

TEST_F(StudioImageTest, ACuttingPointClickedWhereThePixelHasNoDepthIsEstimated) {
  // The nearest pixel without depth to the ground-truth cutting point's.
  const auto cut = image().project(gt_.targets[0].cutting_point);
  ASSERT_TRUE(cut);
  const Eigen::Vector2i c = cut->array().round().cast<int>();
  std::optional<Eigen::Vector2i> hole;
  for (int r = 1; r < 400 && !hole; ++r)
    for (int dy = -r; dy <= r && !hole; ++dy)
      for (int dx = -r; dx <= r && !hole; ++dx) {
        const Eigen::Vector2i q = c + Eigen::Vector2i(dx, dy);
        if (image().contains(q.x(), q.y()) && !image().hasDepth(q.x(), q.y()) &&
            scene::pointAtPixel(image(), q.x(), q.y()))
          hole = q;
      }
  ASSERT_TRUE(hole) << "no pixel without depth near the cut";
  app_->imageView().setZoom(12, hole->cast<double>());
  app_->labels().setTool(LabelTool::CuttingPoint);
  frames(3);
  click(windowOfImage(hole->cast<double>()));
  const AnnotationDocument* doc = app_->labels().document();
  ASSERT_NE(doc, nullptr);
  ASSERT_EQ(doc->labels().targets.size(), 1u) << app_->status();
  ASSERT_TRUE(doc->labels().targets[0].cutting_point);
  EXPECT_TRUE(doc->labels().targets[0].cutting_point->estimated);
  const auto back = image().project(doc->labels().targets[0].cutting_point->position);
  EXPECT_NEAR((*back - hole->cast<double>()).norm(), 0, 0.51);
  // Saved and read back, the flag survives; so does "peduncle not visible".
  ASSERT_TRUE(app_->labels().setPeduncleVisible(0, false));
  app_->saveLabels();
  const CaptureLabels loaded = loadLabels(labelsPathForCapture(capture_));
  ASSERT_EQ(loaded.targets.size(), 1u);
  EXPECT_TRUE(loaded.targets[0].cutting_point->estimated);
  EXPECT_FALSE(loaded.targets[0].peduncle_visible);
  EXPECT_TRUE(groundTruthFromLabels(loaded, "test").targets.empty()) << "a not-visible peduncle is no ground truth";
}

TEST_F(StudioImageTest, AScriptDragsALabelledPointOnTheImageAndUndoPutsItBack) {
  // Two pixels with depth a few pixels apart, at the fruit.
  const auto center = image().project(gt_.targets[0].fruit_center);
  ASSERT_TRUE(center);
  const Eigen::Vector2i p0 = center->array().round().cast<int>();
  std::optional<Eigen::Vector2i> p1;
  for (int dx = 6; dx >= 3 && !p1; --dx)
    for (const int sign : {1, -1})
      if (!p1 && image().hasDepth(p0.x() + sign * dx, p0.y())) p1 = Eigen::Vector2i(p0.x() + sign * dx, p0.y());
  ASSERT_TRUE(image().hasDepth(p0.x(), p0.y()));
  ASSERT_TRUE(p1) << "no fruit pixel with depth beside " << p0.transpose();
  auto text = [&](const std::string& lines) {
    std::string out = lines;
    for (const auto& [key, v] :
         {std::pair{std::string("X0"), p0.x()}, {"Y0", p0.y()}, {"X1", p1->x()}, {"Y1", p1->y()}})
      for (std::size_t at; (at = out.find(key)) != std::string::npos;) out.replace(at, key.size(), std::to_string(v));
    return out;
  };
  const std::string place =
      "image-zoom 8 X0 Y0\ntool fruit-top\nimage-click X0 Y0\n"
      "expect label-point 0 fruit-top X0 Y0 0.01 measured\n"
      "image-drag X0 Y0 X1 Y1 6\n";
  const Script moved = parseScript(text(place + "expect label-point 0 fruit-top X1 Y1 0.01 measured\n"
                                                "expect status-contains moved fruit top\n"
                                                "key z ctrl\nexpect label-point 0 fruit-top X0 Y0 0.01\n"
                                                "key z ctrl shift\nexpect label-point 0 fruit-top X1 Y1 0.01\n"),
                                   "drag.script");
  EXPECT_EQ(ScriptRunner(*app_, moved).run(), 0) << app_->status();
  ASSERT_EQ(app_->labels().document()->labels().targets.size(), 1u);
  EXPECT_EQ(app_->labels().document()->labels().targets[0].fruit_top->index,
            static_cast<std::int64_t>(image().index(p1->x(), p1->y())));
  // The expectation can fail: after a second drag back the point is not at p1.
  const Script back =
      parseScript(text("image-drag X1 Y1 X0 Y0 6\nexpect label-point 0 fruit-top X1 Y1 0.01\n"), "back.script");
  EXPECT_EQ(ScriptRunner(*app_, back).run(), 1);
}

}  // namespace
}  // namespace cutpoint::studio
