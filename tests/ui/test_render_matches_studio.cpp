// The studio's view screenshot and `cutpoint render` give the same
// image for the same capture, stage and camera (one scene builder, one VTK
// backend). Both real programs run; the images are compared pixel by pixel.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "cutpoint/render/offscreen.h"

namespace fs = std::filesystem;
using cutpoint::scene::Image;

namespace {

const std::string kBin = CUTPOINT_BIN_DIR;
const std::string kCapture = std::string(CUTPOINT_SOURCE_DIR) + "/data/scene_001.rgbd.json";

int run(const std::string& command) { return std::system((command + " > /dev/null 2>&1").c_str()); }

// Share of pixels whose channels all lie within `tolerance` of the other image.
double sameShare(const Image& a, const Image& b, int tolerance) {
  std::size_t same = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      const auto *p = a.at(x, y), *q = b.at(x, y);
      same += std::abs(p[0] - q[0]) <= tolerance && std::abs(p[1] - q[1]) <= tolerance &&
              std::abs(p[2] - q[2]) <= tolerance;
    }
  return static_cast<double>(same) / (static_cast<double>(a.width) * a.height);
}

class RenderMatchesStudio : public ::testing::TestWithParam<std::string> {};

}  // namespace

TEST_P(RenderMatchesStudio, SameImageForTheSameCaptureStageAndCamera) {
  const std::string stage = GetParam();
  const fs::path dir = fs::temp_directory_path() / ("cutpoint_match_" + std::to_string(::getpid()) + "_" + stage);
  fs::create_directories(dir);
  const std::string studio_png = (dir / "studio.png").string(), render_png = (dir / "render.png").string();
  {
    std::ofstream script(dir / "view.script");
    script << "open " << kCapture << "\nwait-detection\nstage " << stage << "\ncamera front\nwait 5\n"
           << "view-screenshot " << studio_png << "\nquit\n";
  }
  ASSERT_EQ(run(kBin + "/cutpoint-studio --script " + (dir / "view.script").string() + " --size 1600x900"), 0);
  const Image studio = cutpoint::scene::readPng(studio_png);
  ASSERT_GT(studio.width, 100);
  // The studio's background and no caption, at the view's own size.
  ASSERT_EQ(run(kBin + "/cutpoint render " + kCapture + " --stage " + stage + " --camera front --background dark" +
                " --no-caption --size " + std::to_string(studio.width) + "x" + std::to_string(studio.height) +
                " --out " + render_png),
            0);
  const Image render = cutpoint::scene::readPng(render_png);
  ASSERT_EQ(render.width, studio.width);
  ASSERT_EQ(render.height, studio.height);
  // Not byte-identical (anti-aliased glyph and line edges differ by a few
  // pixels between the two GL contexts); a different scene, camera or stage
  // changes far more than 1 % of the frame.
  EXPECT_GT(sameShare(studio, render, 8), 0.99) << stage;
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Stages, RenderMatchesStudio, ::testing::Values("raw", "clusters", "dag", "cut"));

TEST(RenderMatchesStudioControl, ADifferentStageIsNotTheSameImage) {
  // The comparison can fail: the dag view against the raw render differs.
  const fs::path dir = fs::temp_directory_path() / ("cutpoint_match_ctl_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  {
    std::ofstream script(dir / "view.script");
    script << "open " << kCapture << "\nwait-detection\nstage dag\ncamera front\nwait 5\n"
           << "view-screenshot " << (dir / "studio.png").string() << "\nquit\n";
  }
  ASSERT_EQ(run(kBin + "/cutpoint-studio --script " + (dir / "view.script").string() + " --size 1600x900"), 0);
  const Image studio = cutpoint::scene::readPng((dir / "studio.png").string());
  ASSERT_EQ(
      run(kBin + "/cutpoint render " + kCapture + " --stage clusters --camera front --background dark --no-caption" +
          " --size " + std::to_string(studio.width) + "x" + std::to_string(studio.height) + " --out " +
          (dir / "render.png").string()),
      0);
  const Image render = cutpoint::scene::readPng((dir / "render.png").string());
  EXPECT_LT(sameShare(studio, render, 8), 0.99);
  fs::remove_all(dir);
}
