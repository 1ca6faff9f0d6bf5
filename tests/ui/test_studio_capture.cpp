// The studio on real inputs: generated captures and, when present, a real
// frame from ../shared/real, loaded and detected by the core on the worker
// thread; the command line's --screenshot and --script paths; datasets,
// drag and drop, and preferences that persist between runs.
#include <GLFW/glfw3.h>
#include <gtest/gtest.h>

#include <cfloat>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "cutpoint/io/cloud_io.h"
#include "cutpoint/io/errors.h"
#include "cutpoint/io/ground_truth.h"
#include "cutpoint/render/display.h"
#include "cutpoint/render/offscreen.h"
#include "cutpoint/studio/studio_app.h"
#include "cutpoint/synth/synth.h"

namespace cutpoint::studio {
namespace {
namespace fs = std::filesystem;
using scene::Stage;

bool isRedPixel(const std::array<std::uint8_t, 3>& p) { return p[0] > 120 && p[0] > 2 * p[1] && p[0] > 2 * p[2]; }

int redPixelsInView(const RgbImage& image, const Rect& v) {
  int red = 0;
  for (int y = static_cast<int>(v.y); y < static_cast<int>(v.y + v.h); ++y)
    for (int x = static_cast<int>(v.x); x < static_cast<int>(v.x + v.w); ++x) red += isRedPixel(image.at(x, y));
  return red;
}

StudioOptions headlessOptions() {
  StudioOptions o;
  o.persist = false;
  o.vsync = false;
  o.width = 1280;
  o.height = 720;
  o.stage = "raw";
  return o;
}

fs::path freshDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("cutpoint_studio_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Generated scenes written as PLY into `dir`; returns the capture files.
std::vector<std::string> generate(const fs::path& dir, int count) {
  synth::PlanRequest request;
  request.count = count;
  request.seed = 7;
  request.format = "ply-binary";
  std::vector<std::string> captures;
  for (const synth::ScenePlan& plan : synth::planScenes(request)) {
    const synth::GeneratedScene scene = synth::generateScene(plan);
    for (const std::string& f : synth::writeScene(scene, plan, dir.string()))
      if (isCaptureFile(f)) captures.push_back(f);
  }
  std::sort(captures.begin(), captures.end());
  return captures;
}

int run(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}
std::string studioBinary() { return std::string(CUTPOINT_BIN_DIR) + "/cutpoint-studio"; }

class StudioCaptureTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene::ensureDisplay();
    dir_ = new fs::path(freshDir("captures"));
    captures_ = new std::vector<std::string>(generate(*dir_, 2));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete captures_;
  }
  void SetUp() override { ASSERT_EQ(captures_->size(), 2u); }
  static fs::path* dir_;
  static std::vector<std::string>* captures_;
};
fs::path* StudioCaptureTest::dir_ = nullptr;
std::vector<std::string>* StudioCaptureTest::captures_ = nullptr;

TEST_F(StudioCaptureTest, GeneratedCaptureShowsRedFruitWhereTheGroundTruthSays) {
  StudioApp app(headlessOptions());
  app.init();
  app.open(captures_->front());
  ASSERT_TRUE(app.waitForDetection()) << app.lastError();
  ASSERT_NE(app.trace(), nullptr);
  RgbImage image;
  app.frame(nullptr, &image);
  const GroundTruth gt = loadGroundTruth(fs::path(captures_->front()).replace_extension(".gt.json").string());
  ASSERT_FALSE(gt.targets.empty());
  int fruits_seen = 0;
  for (const auto& t : gt.targets) {
    // The fruit's point nearest the sensor (at the origin).
    const Eigen::Vector3d c = t.fruit_center;
    const Eigen::Vector3f pole = (c - c.normalized() * t.fruit_radius_m).cast<float>();
    const auto p = app.windowPixelOf(pole);
    ASSERT_TRUE(p.has_value());
    int red = 0;
    for (int dy = -3; dy <= 3; ++dy)
      for (int dx = -3; dx <= 3; ++dx)
        red += isRedPixel(image.at(static_cast<int>(p->x()) + dx, static_cast<int>(p->y()) + dy));
    fruits_seen += red > 10;
  }
  EXPECT_GE(fruits_seen, 1) << "no ground-truth fruit is red on screen";
  // Red is where the ground-truth fruits project, not elsewhere: its density
  // inside their discs is many times that in the rest of the view.
  struct Disc {
    Eigen::Vector2f c;
    float r;
  };
  std::vector<Disc> discs;
  for (const auto& t : gt.targets) {
    const auto c = app.windowPixelOf(t.fruit_center.cast<float>());
    const Eigen::Vector3d side = t.fruit_center + Eigen::Vector3d(t.fruit_radius_m, 0, 0);
    const auto e = app.windowPixelOf(side.cast<float>());
    if (c && e) discs.push_back({*c, (*e - *c).norm()});
  }
  const Rect v = app.viewRect();
  long in = 0, in_red = 0, out = 0, out_red = 0;
  for (int y = static_cast<int>(v.y); y < static_cast<int>(v.y + v.h); ++y)
    for (int x = static_cast<int>(v.x); x < static_cast<int>(v.x + v.w); ++x) {
      bool inside = false;
      for (const Disc& d : discs) inside = inside || (Eigen::Vector2f(x, y) - d.c).norm() <= d.r;
      const bool red = isRedPixel(image.at(x, y));
      (inside ? in : out) += 1;
      (inside ? in_red : out_red) += red;
    }
  ASSERT_GT(in, 0);
  const double density_in = double(in_red) / static_cast<double>(in),
               density_out = double(out_red) / static_cast<double>(std::max(1L, out));
  EXPECT_GT(density_in, 5 * density_out) << in_red << "/" << in << " red inside the fruit discs, " << out_red << "/"
                                         << out << " outside";
}

TEST_F(StudioCaptureTest, ParameterChangeRerunsOnTheWorkerWhileFramesKeepComing) {
  StudioApp app(headlessOptions());
  app.init();
  app.open(captures_->front());
  ASSERT_TRUE(app.waitForDetection()) << app.lastError();
  const Trace* before = app.trace();
  app.setParameter("slice_thickness", "0.004");
  // The call returned with the detection still pending: the old trace stays
  // on screen and frames are drawn meanwhile.
  EXPECT_TRUE(app.detectionBusy());
  EXPECT_EQ(app.trace(), before);
  app.frame();
  app.frame();
  ASSERT_TRUE(app.waitForDetection()) << app.lastError();
  ASSERT_NE(app.trace(), before);
  EXPECT_FLOAT_EQ(app.trace()->config.slice_thickness, 0.004f);
  EXPECT_GT(app.lastRerunLatencyMs(), 0.0);
  // Bad values are refused with the knob's name, and nothing re-runs.
  EXPECT_THROW(app.setParameter("slice_thickness", "-1"), InputError);
  EXPECT_THROW(app.setParameter("no_such_knob", "1"), InputError);
  EXPECT_FALSE(app.detectionBusy());
}

TEST_F(StudioCaptureTest, FolderOpensAsADatasetAndPageKeysWalkIt) {
  StudioApp app(headlessOptions());
  app.init();
  app.open(dir_->string());
  ASSERT_EQ(app.dataset().size(), 2u);
  EXPECT_EQ(app.currentCapture(), captures_->at(0));
  ASSERT_TRUE(app.waitForDetection()) << app.lastError();
  EXPECT_EQ(app.dataset()[0].status, CaptureStatus::Done);
  EXPECT_EQ(app.dataset()[1].status, CaptureStatus::NotRun);
  SyntheticInput in;
  in.has_mouse = true;
  in.x = in.y = -FLT_MAX;
  in.keys_pressed = {GLFW_KEY_PAGE_DOWN};
  app.frame(&in);
  EXPECT_EQ(app.currentCapture(), captures_->at(1));
  ASSERT_TRUE(app.waitForDetection()) << app.lastError();
  EXPECT_EQ(app.dataset()[1].status, CaptureStatus::Done);
  in.keys_pressed = {GLFW_KEY_PAGE_UP};
  app.frame(&in);
  EXPECT_EQ(app.currentCapture(), captures_->at(0));
}

TEST_F(StudioCaptureTest, DroppedFilesOpen) {
  StudioApp app(headlessOptions());
  app.init();
  app.dropFiles({captures_->at(1)});
  EXPECT_EQ(app.currentCapture(), captures_->at(1));
  ASSERT_TRUE(app.waitForDetection()) << app.lastError();
  app.dropFiles({captures_->at(1), captures_->at(0)});  // several: a dataset of those
  EXPECT_EQ(app.dataset().size(), 2u);
  EXPECT_EQ(app.currentCapture(), captures_->at(0));
  app.waitForDetection();
}

TEST_F(StudioCaptureTest, ScreenshotCommandSavesTheWholeWindowAtTheStage) {
  const fs::path out = *dir_ / "shot_dag.png";
  fs::remove(out);
  ASSERT_EQ(
      run(studioBinary() + " " + captures_->front() + " --stage dag --screenshot " + out.string() + " --size 1024x640"),
      0);
  const scene::Image image = scene::readPng(out.string());
  EXPECT_EQ(image.width, 1024);
  EXPECT_EQ(image.height, 640);
  // Panels and the view: many distinct colours, not a blank frame.
  std::set<int> colors;
  for (int y = 0; y < image.height; y += 4)
    for (int x = 0; x < image.width; x += 4) {
      const std::uint8_t* p = image.at(x, y);
      colors.insert((p[0] << 16) | (p[1] << 8) | p[2]);
    }
  EXPECT_GT(colors.size(), 200u);
}

TEST_F(StudioCaptureTest, CommandLineRefusesBadInputWithoutWritingAFile) {
  const fs::path out = *dir_ / "never.png";
  fs::remove(out);
  EXPECT_NE(
      run(studioBinary() + " " + (*dir_ / "missing.ply").string() + " --screenshot " + out.string() + " 2>/dev/null"),
      0);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(run(studioBinary() + " " + captures_->front() + " --stage nonsense --screenshot " + out.string() +
                " 2>/dev/null"),
            2);
  EXPECT_FALSE(fs::exists(out));
  const fs::path broken = *dir_ / "broken.ply";
  std::ofstream(broken) << "ply\nformat binary_little_endian 1.0\nelement vertex 100\nend_header\n";
  EXPECT_NE(run(studioBinary() + " " + broken.string() + " --screenshot " + out.string() + " 2>/dev/null"), 0);
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(StudioCaptureTest, ScriptDrivesTheAppAndFailsOnAFalseExpectation) {
  const fs::path script = *dir_ / "steps.script";
  std::ofstream(script) << "open " << captures_->front() << "\n"
                        << "wait-detection\n"
                        << "stage dag\nexpect stage dag\n"
                        << "key right\nexpect stage paths\n"
                        << "key left\nkey left\nexpect stage slices\n"
                        << "key home\nexpect stage raw\n"
                        << "screenshot " << (*dir_ / "script_raw.png").string() << "\n";
  EXPECT_EQ(run(studioBinary() + " --script " + script.string()), 0);
  EXPECT_TRUE(fs::exists(*dir_ / "script_raw.png"));
  const fs::path wrong = *dir_ / "wrong.script";
  std::ofstream(wrong) << "open " << captures_->front() << "\nwait-detection\nstage dag\nexpect stage cut\n";
  EXPECT_EQ(run(studioBinary() + " --script " + wrong.string() + " 2>/dev/null"), 1);
  const fs::path typo = *dir_ / "typo.script";
  std::ofstream(typo) << "stagee dag\n";
  EXPECT_EQ(run(studioBinary() + " --script " + typo.string() + " 2>/dev/null"), 2);
}

TEST_F(StudioCaptureTest, PreferencesAndRecentFilesPersistBetweenRuns) {
  const fs::path home = freshDir("config");
  const char* old = std::getenv("XDG_CONFIG_HOME");
  const std::string saved = old ? old : "";
  setenv("XDG_CONFIG_HOME", home.c_str(), 1);
  StudioOptions o = headlessOptions();
  o.persist = true;
  {
    StudioApp app(o);
    app.init();
    app.layers().point_size = 5.f;
    app.layersChanged();
    app.setStage(Stage::Clusters);
    app.open(captures_->at(1));
    app.waitForDetection();
  }  // saved on exit
  EXPECT_TRUE(fs::exists(home / "cutpoint" / "studio.json"));
  EXPECT_TRUE(fs::exists(home / "cutpoint" / "imgui.ini"));
  {
    o.stage.clear();  // the saved one
    StudioApp app(o);
    app.init();
    ASSERT_FALSE(app.preferences().recent_files.empty());
    EXPECT_EQ(fs::path(app.preferences().recent_files.front()), fs::absolute(captures_->at(1)).lexically_normal());
    EXPECT_FLOAT_EQ(app.layers().point_size, 5.f);
    EXPECT_EQ(app.stage(), Stage::Clusters);
  }
  if (old)
    setenv("XDG_CONFIG_HOME", saved.c_str(), 1);
  else
    unsetenv("XDG_CONFIG_HOME");
  fs::remove_all(home);
}

TEST(StudioRealFrame, RealAzureKinectFrameLoadsAndShowsRipeFruit) {
  const std::string capture = std::string(CUTPOINT_SHARED_DIR) + "/real/20230628_p5/capture.rgbd.json";
  if (!fs::exists(capture)) GTEST_SKIP() << "shared real frames not found at " << capture;
  scene::ensureDisplay();
  StudioOptions o = headlessOptions();
  o.up = Eigen::Vector3f(-1, 0, 0);
  StudioApp app(o);
  app.init();
  app.open(capture);
  ASSERT_TRUE(app.waitForDetection()) << app.lastError();
  EXPECT_GT(app.trace()->cloud->countFinite(), 100000u);
  RgbImage image;
  app.frame(nullptr, &image);
  EXPECT_GT(redPixelsInView(image, app.viewRect()), 1000);
}

}  // namespace
}  // namespace cutpoint::studio
