// The studio's labels session without a window: clicks in a 3D view of a
// five-point cloud place a fruit top and a width, undo and redo step through
// them, a save is atomic (no temporary file is left beside the labels) and
// loads back identical in a new session, and the messages reach the reporter.
// On the image of a generated RGB-D capture, a dragged width end and cutting
// point take the 3D point of the pixel they are dropped on (estimated where it
// has no depth), each drag one undo step, kept by the recovery journal.
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "cutpoint/io/cloud_io.h"
#include "cutpoint/labels/annotation.h"
#include "cutpoint/scene/camera.h"
#include "cutpoint/scene/image_overlay.h"
#include "cutpoint/studio/label_session.h"
#include "cutpoint/synth/synth.h"
#include "scratch_dir.h"

namespace cutpoint::studio {
namespace {
namespace fs = std::filesystem;

class LabelSessionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::freshDir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    capture_ = (dir_ / "scene.ply").string();
    auto cloud = std::make_shared<Cloud>();
    // A row across the view, one metre in front of the camera, 2 cm apart.
    for (int i = -2; i <= 2; ++i) cloud->points.emplace_back(0.02f * static_cast<float>(i), 0.f, 1.f);
    cloud->colors.resize(cloud->points.size());
    cloud->width = static_cast<int>(cloud->points.size());
    trace_.cloud = cloud;
    view_.width = view_.height = 400;  // camera at the origin looking along +z
    session_.setReporter([this](const std::string& text, bool is_error) {
      messages_.push_back(text);
      if (is_error) errors_.push_back(text);
    });
    session_.panel().tab_open = true;
    ASSERT_TRUE(session_.open(capture_, static_cast<std::int64_t>(cloud->size()))) << session_.openError();
  }

  // The window pixel of cloud point i; the view's top-left corner is at `origin_`.
  Eigen::Vector2f pixelOf(const Eigen::Vector3f& world) const {
    const auto p = scene::projectToPixel(view_.camera, world.cast<double>(), view_.width, view_.height);
    return p->pixel.cast<float>() + origin_;
  }
  // One left click on cloud point i: a press frame, then a release frame.
  void clickPoint(int i) {
    const Eigen::Vector2f at = pixelOf(trace_.cloud->points[i]);
    auto windowPixelOf = [this](const Eigen::Vector3f& w) -> std::optional<Eigen::Vector2f> { return pixelOf(w); };
    LabelPointer p;
    p.x = at.x();
    p.y = at.y();
    p.hovered = p.pressed = p.down = true;
    session_.viewPointer(p, trace_, view_, origin_, windowPixelOf);
    p.pressed = p.down = false;
    session_.viewPointer(p, trace_, view_, origin_, windowPixelOf);
  }
  const CaptureLabels& labels() const { return session_.document()->labels(); }

  fs::path dir_;
  std::string capture_;
  Trace trace_;
  ViewGeometry view_;
  Eigen::Vector2f origin_{30.f, 50.f};
  LabelSession session_;
  std::vector<std::string> messages_, errors_;
};

TEST_F(LabelSessionTest, ClicksPlaceAFruitTopAndAWidthThatUndoAndRedo) {
  session_.setTool(LabelTool::FruitTop);
  EXPECT_TRUE(session_.panel().select_tab);  // a tool chosen elsewhere brings the Labels tab up
  clickPoint(2);
  ASSERT_EQ(labels().targets.size(), 1u);  // the click started a target
  EXPECT_EQ(session_.activeTarget(), 0);
  ASSERT_TRUE(labels().targets[0].fruit_top);
  EXPECT_EQ(labels().targets[0].fruit_top->index, 2);

  session_.setTool(LabelTool::Width);
  clickPoint(0);
  ASSERT_TRUE(session_.widthStart());
  EXPECT_TRUE(labels().targets[0].widths.empty());  // half a measurement is not an edit
  clickPoint(4);
  EXPECT_FALSE(session_.widthStart());
  ASSERT_EQ(labels().targets[0].widths.size(), 1u);
  EXPECT_NEAR(labels().targets[0].widths[0].width(), 0.08, 1e-6);
  EXPECT_EQ(messages_.back(), "width 80.0 mm");

  EXPECT_TRUE(session_.undo());
  EXPECT_TRUE(labels().targets[0].widths.empty());
  EXPECT_TRUE(session_.redo());
  EXPECT_EQ(labels().targets[0].widths.size(), 1u);
  EXPECT_TRUE(errors_.empty()) << errors_.front();
}

TEST_F(LabelSessionTest, SavesAtomicallyAndLoadsBackInANewSession) {
  session_.setTool(LabelTool::CuttingPoint);
  clickPoint(1);
  ASSERT_TRUE(session_.addTarget(LabelledTarget{}));
  EXPECT_EQ(session_.activeTarget(), 1);
  ASSERT_TRUE(session_.setPeduncleVisible(1, false));
  ASSERT_TRUE(session_.document()->dirty());

  ASSERT_TRUE(session_.save());
  EXPECT_FALSE(session_.document()->dirty());
  const std::string file = session_.document()->labelsFile();
  EXPECT_EQ(messages_.back(), "saved " + file);
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename().string());
  EXPECT_EQ(names, std::vector<std::string>{fs::path(file).filename().string()});  // nothing half-written beside it

  const CaptureLabels saved = labels();
  LabelSession reopened;
  ASSERT_TRUE(reopened.open(capture_, static_cast<std::int64_t>(trace_.cloud->size())));
  EXPECT_EQ(reopened.document()->labels(), saved);
  EXPECT_EQ(reopened.activeTarget(), 0);
  EXPECT_EQ(loadLabels(file), saved);
}

TEST_F(LabelSessionTest, DeletingTargetsKeepsTheActiveTargetValid) {
  ASSERT_TRUE(session_.addTarget(LabelledTarget{}));
  ASSERT_TRUE(session_.addTarget(LabelledTarget{}));
  EXPECT_EQ(session_.activeTarget(), 1);
  ASSERT_TRUE(session_.deleteActiveTarget());
  EXPECT_EQ(session_.activeTarget(), 0);
  ASSERT_TRUE(session_.deleteActiveTarget());
  EXPECT_EQ(session_.activeTarget(), -1);
  EXPECT_FALSE(session_.deleteActiveTarget());  // none left

  // An edit that does not fit is refused and reported as an error.
  EXPECT_FALSE(session_.apply(edits::DeleteTarget{3}));
  ASSERT_EQ(errors_.size(), 1u);
  EXPECT_EQ(errors_[0].rfind("label edit refused: ", 0), 0u) << errors_[0];

  // Without the Labels tab the tools leave the mouse to the view.
  session_.panel().tab_open = false;
  session_.setTool(LabelTool::FruitTop);
  clickPoint(2);
  EXPECT_TRUE(labels().targets.empty());
  session_.close();
  EXPECT_EQ(session_.document(), nullptr);
}

// --- Moving labels on the image ---------------------------------------------------

class ImageDragTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const fs::path dir = testing::freshDir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    synth::PlanRequest request;
    request.count = 1;
    request.seed = 5;
    request.format = "rgbd";
    request.kind = "vertical";
    const synth::ScenePlan plan = synth::planScenes(request).front();
    const synth::GeneratedScene scene = synth::generateScene(plan);
    for (const std::string& f : synth::writeScene(scene, plan, dir.string()))
      if (isCaptureFile(f)) capture_ = f;
    ASSERT_FALSE(capture_.empty());
    ASSERT_FALSE(scene.gt.targets.empty());
    gt_ = scene.gt.targets[0];
    auto image = scene::captureImageOf(std::make_shared<const Cloud>(loadCapture(capture_).cloud));
    ASSERT_TRUE(image);
    image_ = *image;
    session_.panel().tab_open = true;
    ASSERT_TRUE(session_.open(capture_, static_cast<std::int64_t>(image_.cloud->size()))) << session_.openError();
  }

  // One press at `from`, the pointer held through `steps` positions to `to`, released there.
  void drag(const Eigen::Vector2d& from, const Eigen::Vector2d& to, int steps = 4) {
    LabelPointer p;
    p.hovered = p.pressed = p.down = true;
    p.x = from.x();
    p.y = from.y();
    session_.imagePointer(p, image_, kZoom);
    p.pressed = false;
    for (int i = 1; i <= steps; ++i) {
      const Eigen::Vector2d at = from + (to - from) * (static_cast<double>(i) / steps);
      p.x = at.x();
      p.y = at.y();
      session_.imagePointer(p, image_, kZoom);
    }
    p.down = false;
    session_.imagePointer(p, image_, kZoom);
  }
  void click(const Eigen::Vector2d& at) { drag(at, at, 1); }

  Eigen::Vector3d pointAt(const Eigen::Vector2i& px) const {
    return image_.cloud->points[image_.index(px.x(), px.y())].cast<double>();
  }
  // A pixel whose 3D point lies on the generated peduncle.
  bool onPeduncle(const Eigen::Vector2i& px) const {
    if (!image_.hasDepth(px.x(), px.y())) return false;
    const Eigen::Vector3d p = pointAt(px);
    double nearest = 1e9;
    for (const auto& c : gt_.peduncle_centerline) nearest = std::min(nearest, (c - p).norm());
    return nearest <= gt_.peduncle_radius_m * 1.5;
  }
  const CaptureLabels& labels() const { return session_.document()->labels(); }

  static constexpr double kZoom = 8;  // window pixels per image pixel
  std::string capture_;
  GroundTruthTarget gt_;
  scene::CaptureImage image_;
  LabelSession session_;
};

TEST_F(ImageDragTest, ADraggedWidthEndTakesItsNewPixelsPointAndUndoesInOneStep) {
  // Peduncle pixels across the middle of the peduncle, and one further along it.
  const auto& cl = gt_.peduncle_centerline;
  const auto m = image_.project(cl[cl.size() / 2]), n = image_.project(cl[cl.size() / 2 + 4]);
  ASSERT_TRUE(m && n);
  const Eigen::Vector2d along = (*n - *m).normalized(), across(-along.y(), along.x());
  std::vector<Eigen::Vector2i> row;
  for (int k = -8; k <= 8; ++k) {
    const Eigen::Vector2i q = (*m + across * k).array().round().cast<int>();
    if (onPeduncle(q) && (row.empty() || row.back() != q)) row.push_back(q);
  }
  ASSERT_GE(row.size(), 2u) << "the generated peduncle shows fewer than two pixels across";
  const Eigen::Vector2i a = row.front(), b = row.back();
  std::optional<Eigen::Vector2i> c;
  for (int k = 12; k >= 4 && !c; --k) {
    const Eigen::Vector2i q = (b.cast<double>() + along * k).array().round().cast<int>();
    if (onPeduncle(q)) c = q;
  }
  ASSERT_TRUE(c) << "no peduncle pixel along the peduncle from " << b.transpose();

  session_.setTool(LabelTool::Width);
  click(a.cast<double>());
  click(b.cast<double>());
  ASSERT_EQ(labels().targets.size(), 1u);
  ASSERT_EQ(labels().targets[0].widths.size(), 1u);
  const WidthMeasurement before = labels().targets[0].widths[0];
  ASSERT_EQ(before.b.index, static_cast<std::int64_t>(image_.index(b.x(), b.y())));

  drag(b.cast<double>(), c->cast<double>());
  ASSERT_EQ(labels().targets[0].widths.size(), 1u);
  const WidthMeasurement after = labels().targets[0].widths[0];
  // Both ends on the peduncle: each is its own pixel's cloud point, as two clicks there give.
  EXPECT_EQ(after.a.index, static_cast<std::int64_t>(image_.index(a.x(), a.y())));
  EXPECT_EQ(after.b.index, static_cast<std::int64_t>(image_.index(c->x(), c->y())));
  EXPECT_FALSE(after.b.estimated);
  const double expected_mm = (pointAt(*c) - pointAt(a)).norm() * 1e3;
  EXPECT_NEAR(after.width() * 1e3, expected_mm, 1e-6);
  EXPECT_GT(std::abs(expected_mm - before.width() * 1e3), 1.0) << "the drag should change the width";
  EXPECT_FALSE(session_.imageDrag());

  // The recovery journal has the moved width: a crash now loses nothing.
  LabelSession recovered;
  ASSERT_TRUE(recovered.open(capture_, static_cast<std::int64_t>(image_.cloud->size())));
  EXPECT_TRUE(recovered.document()->recovered());
  EXPECT_EQ(recovered.document()->labels().targets[0].widths[0], after);

  // One undo step puts it back, the next removes the width; redo replays both.
  ASSERT_TRUE(session_.undo());
  EXPECT_EQ(labels().targets[0].widths[0], before);
  EXPECT_NEAR(labels().targets[0].widths[0].width(), before.width(), 1e-12);
  ASSERT_TRUE(session_.undo());
  EXPECT_TRUE(labels().targets[0].widths.empty());
  ASSERT_TRUE(session_.redo());
  ASSERT_TRUE(session_.redo());
  EXPECT_EQ(labels().targets[0].widths[0], after);
  EXPECT_FALSE(session_.redo());
}

TEST_F(ImageDragTest, APointDroppedWhereThePixelHasNoDepthIsEstimated) {
  // The cutting point's pixel, and the nearest pixel without depth that
  // still has depth near it.
  const auto cut = image_.project(gt_.cutting_point);
  ASSERT_TRUE(cut);
  const Eigen::Vector2i c = cut->array().round().cast<int>();
  ASSERT_TRUE(image_.hasDepth(c.x(), c.y()));
  std::optional<Eigen::Vector2i> hole;
  for (int r = 1; r < 200 && !hole; ++r)
    for (int dy = -r; dy <= r && !hole; ++dy)
      for (int dx = -r; dx <= r && !hole; ++dx) {
        const Eigen::Vector2i q = c + Eigen::Vector2i(dx, dy);
        if (image_.contains(q.x(), q.y()) && !image_.hasDepth(q.x(), q.y()) &&
            scene::pointAtPixel(image_, q.x(), q.y()))
          hole = q;
      }
  ASSERT_TRUE(hole) << "no pixel without depth near the cut";

  session_.setTool(LabelTool::CuttingPoint);
  click(c.cast<double>());
  ASSERT_EQ(labels().targets.size(), 1u);
  ASSERT_TRUE(labels().targets[0].cutting_point);
  const LabelPoint placed = *labels().targets[0].cutting_point;
  EXPECT_FALSE(placed.estimated);

  // Grabbed and released on the spot: a click, which places it again (no change).
  drag(c.cast<double>() + Eigen::Vector2d(0.2, 0.1), hole->cast<double>());
  const LabelPoint moved = *labels().targets[0].cutting_point;
  EXPECT_TRUE(moved.estimated);
  EXPECT_EQ(moved.index, -1);
  const auto back = image_.project(moved.position);
  ASSERT_TRUE(back);
  EXPECT_NEAR((*back - hole->cast<double>()).norm(), 0, 1e-6) << "it lies on the ray of the pixel it was dropped on";

  // Dropped outside the image, where nothing has depth, it stays where it was.
  drag(hole->cast<double>(), Eigen::Vector2d(-30, -30));
  EXPECT_EQ(*labels().targets[0].cutting_point, moved);
  ASSERT_TRUE(session_.undo());
  EXPECT_EQ(*labels().targets[0].cutting_point, placed) << "the drop outside was no undo step";
}

}  // namespace
}  // namespace cutpoint::studio
