// `cutpoint render CAPTURE --stage image` as a user runs it: on a generated
// RGB-D capture the accepted cutting point's marker is drawn at the pixel
// where the ground-truth cutting point projects (through the capture's own
// intrinsics); the image has the capture's native size, or --size; a
// capture with no image is one error line, a non-zero exit and no file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <tuple>

#include "cutpoint/io/cloud_io.h"
#include "cutpoint/io/ground_truth.h"
#include "cutpoint/labels/annotation.h"
#include "cutpoint/render/offscreen.h"
#include "cutpoint/scene/image_overlay.h"
#include "cutpoint/scene/scene_builder.h"
#include "cutpoint/synth/synth.h"

using namespace cutpoint;
namespace fs = std::filesystem;

namespace {

const std::string kCutpoint = std::string(CUTPOINT_BIN_DIR) + "/cutpoint";

struct CliRun {
  int status = -1;
  std::string err;
};

CliRun run(const std::string& args) {
  const fs::path err = fs::temp_directory_path() / ("cutpoint_image_err_" + std::to_string(getpid()));
  const std::string cmd = kCutpoint + " " + args + " >/dev/null 2>" + err.string();
  CliRun r;
  const int raw = std::system(cmd.c_str());
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  if (std::FILE* f = std::fopen(err.string().c_str(), "rb")) {
    char buf[4096];
    for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) r.err.append(buf, n);
    std::fclose(f);
  }
  fs::remove(err);
  return r;
}

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

bool isCutMarker(const std::uint8_t* p) {  // palette::cutMarker(), as drawn
  const scene::Color c = scene::palette::cutMarker();
  return std::abs(p[0] - c.r * 255) < 40 && std::abs(p[1] - c.g * 255) < 40 && std::abs(p[2] - c.b * 255) < 40;
}

class RenderImage : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("cutpoint_render_image_" + std::to_string(getpid())));
    fs::create_directories(*dir_);
    synth::PlanRequest request;
    request.preset = "sample";  // a scene whose one truss the default detector cuts
    request.count = 1;
    request.seed = 2;
    request.format = "rgbd";
    const synth::ScenePlan plan = synth::planScenes(request).front();
    const synth::GeneratedScene scene = synth::generateScene(plan);
    for (const std::string& f : synth::writeScene(scene, plan, dir_->string()))
      if (isCaptureFile(f)) *capture_ = f;
    *gt_ = scene.gt;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static fs::path* dir_;
  static std::string* capture_;
  static GroundTruth* gt_;
};
fs::path* RenderImage::dir_ = nullptr;
std::string* RenderImage::capture_ = new std::string;
GroundTruth* RenderImage::gt_ = new GroundTruth;

TEST_F(RenderImage, TheCutMarkerIsWhereTheGroundTruthCutProjects) {
  ASSERT_FALSE(capture_->empty());
  ASSERT_FALSE(gt_->targets.empty());
  const fs::path out = *dir_ / "image.png";
  const CliRun r = run("render " + q(*capture_) + " --stage image --out " + q(out));
  ASSERT_EQ(r.status, 0) << r.err;
  const scene::Image png = scene::readPng(out.string());
  const Capture capture = loadCapture(*capture_);
  ASSERT_EQ(png.width, capture.cloud.width) << "native size";
  ASSERT_EQ(png.height, capture.cloud.height);
  const auto image = scene::captureImageOf(std::make_shared<const Cloud>(capture.cloud));
  ASSERT_TRUE(image);
  const auto gt_px = image->project(gt_->targets[0].cutting_point);
  ASSERT_TRUE(gt_px);
  // The marker's pixels: its centre (their mean) lies within a few pixels of
  // the projected ground truth (the detector's cut is within a few mm of it).
  double sx = 0, sy = 0;
  int n = 0;
  const int reach = 40;
  for (int y = std::max(0, static_cast<int>(gt_px->y()) - reach);
       y < std::min(png.height, static_cast<int>(gt_px->y()) + reach); ++y)
    for (int x = std::max(0, static_cast<int>(gt_px->x()) - reach);
         x < std::min(png.width, static_cast<int>(gt_px->x()) + reach); ++x)
      if (isCutMarker(png.at(x, y))) {
        sx += x;
        sy += y;
        ++n;
      }
  ASSERT_GT(n, 10) << "no cutting-point marker near the ground truth's pixel " << gt_px->transpose();
  const double pixel_m = gt_->targets[0].cutting_point.z() / image->k.fx;
  const double tolerance_px = (gt_->targets[0].peduncle_radius_m + 0.004) / pixel_m + 2;
  EXPECT_NEAR(sx / n, gt_px->x(), tolerance_px);
  EXPECT_NEAR(sy / n, gt_px->y(), tolerance_px);

  // --size scales the picture and the marker with it.
  const fs::path half = *dir_ / "half.png";
  const CliRun h = run("render " + q(*capture_) + " --stage image --size " + std::to_string(png.width / 2) + "x" +
                       std::to_string(png.height / 2) + " --out " + q(half) + " --labels --with depth,dag");
  ASSERT_EQ(h.status, 0) << h.err;
  const scene::Image small = scene::readPng(half.string());
  EXPECT_EQ(small.width, png.width / 2);
  EXPECT_EQ(small.height, png.height / 2);
}

TEST_F(RenderImage, ACaptureWithoutAnImageIsOneErrorAndNoFile) {
  const Capture capture = loadCapture(*capture_);
  Cloud flat;
  for (std::size_t i = 0; i < capture.cloud.size(); ++i)
    if (isFinitePoint(capture.cloud.points[i])) {
      flat.points.push_back(capture.cloud.points[i]);
      flat.colors.push_back(capture.cloud.colors[i]);
    }
  flat.width = static_cast<int>(flat.points.size());
  const fs::path pcd = *dir_ / "flat.ply";
  {
    std::FILE* f = std::fopen(pcd.string().c_str(), "wb");
    ASSERT_NE(f, nullptr);
    std::fprintf(f,
                 "ply\nformat ascii 1.0\nelement vertex %zu\nproperty float x\nproperty float y\n"
                 "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n",
                 flat.points.size());
    for (std::size_t i = 0; i < flat.points.size(); ++i)
      std::fprintf(f, "%f %f %f %d %d %d\n", flat.points[i].x(), flat.points[i].y(), flat.points[i].z(),
                   flat.colors[i][0], flat.colors[i][1], flat.colors[i][2]);
    std::fclose(f);
  }
  const fs::path out = *dir_ / "none.png";
  const CliRun r = run("render " + q(pcd) + " --stage image --out " + q(out));
  EXPECT_NE(r.status, 0);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_NE(r.err.find("error: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no image"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

}  // namespace

namespace {

// The real frames' labels (made on the image in the studio,
// tests/data/real_labels/*.script): every ripe truss has a fruit top; only
// those whose peduncle could be seen carry a centreline, width and cut.
TEST(RealLabels, EveryTrussHasAFruitTopAndOnlyVisiblePedunclesAreGroundTruth) {
  const fs::path dir = fs::path(CUTPOINT_SOURCE_DIR) / "tests/data/real_labels";
  for (const auto& [frame, trusses, visible] : {std::tuple{"20230628_p5", 23, 1}, std::tuple{"20230525_p7", 11, 2}}) {
    const CaptureLabels labels = loadLabels((dir / (std::string(frame) + ".labels.json")).string());
    ASSERT_EQ(static_cast<int>(labels.targets.size()), trusses) << frame;
    int seen = 0;
    for (const LabelledTarget& t : labels.targets) {
      EXPECT_TRUE(t.fruit_top) << frame;
      if (t.peduncle_visible) {
        ++seen;
        EXPECT_EQ(missingForGroundTruth(t), "") << frame;
      }
    }
    EXPECT_EQ(seen, visible) << frame;
    EXPECT_EQ(static_cast<int>(groundTruthFromLabels(labels, frame).targets.size()), visible) << frame;
  }
}

// `cutpoint eval` scores the real frames against those labels when the
// frames are there (../shared/real beside the repository).
TEST(RealLabels, EvalScoresTheRealFramesAgainstTheirLabels) {
  const fs::path real = fs::path(CUTPOINT_SHARED_DIR) / "real";
  std::error_code ec;
  if (!fs::is_directory(real / "20230628_p5", ec) || !fs::is_directory(real / "20230525_p7", ec))
    GTEST_SKIP() << real << " is absent: the real frames are not beside the repository";
  const fs::path out = fs::temp_directory_path() / ("cutpoint_real_eval_" + std::to_string(getpid()) + ".md");
  const CliRun r = run("eval " + q(fs::path(CUTPOINT_SOURCE_DIR) / "tests/data/real_labels") + " --run --md " + q(out));
  ASSERT_EQ(r.status, 0) << r.err;
  std::FILE* f = std::fopen(out.string().c_str(), "rb");
  ASSERT_NE(f, nullptr);
  std::string md;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) md.append(buf, n);
  std::fclose(f);
  fs::remove(out);
  // The labels hold 3 visible peduncles (1 on 20230628_p5, 2 on
  // 20230525_p7; one is over 42 mm long, in no bin), scored as targets.
  EXPECT_NE(md.find("Table 1: 2 scenes"), std::string::npos) << md.substr(0, 2000);
  EXPECT_NE(md.find("| Number of samples | 0 | 0 | 2 | 3 |"), std::string::npos) << md.substr(0, 2000);
  EXPECT_NE(md.find("## Misses of proposed"), std::string::npos) << md.substr(0, 2000);
}

}  // namespace
