// The studio's labels session without a window: clicks in a 3D view of a
// five-point cloud place a fruit top and a width, undo and redo step through
// them, a save is atomic (no temporary file is left beside the labels) and
// loads back identical in a new session, and the messages reach the reporter.
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "cutpoint/labels/annotation.h"
#include "cutpoint/scene/camera.h"
#include "cutpoint/studio/label_session.h"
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
    for (int i = -2; i <= 2; ++i) cloud->points.emplace_back(0.02f * i, 0.f, 1.f);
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

}  // namespace
}  // namespace cutpoint::studio
