// `cutpoint render` as a user runs it, on generated sample scenes: the
// files it writes, its batch and sheet modes, its errors; and that its image
// is the scene builder's (the cutting-point marker of the detector's trace
// projects where the CLI drew it, with the same front camera).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "cutpoint/io/cloud_io.h"
#include "cutpoint/pipeline/detector.h"
#include "cutpoint/render/offscreen.h"
#include "cutpoint/scene/camera.h"
#include "cutpoint/scene/scene_builder.h"

using namespace cutpoint;
using namespace cutpoint::scene;
namespace fs = std::filesystem;

namespace {

const std::string kCutpoint = std::string(CUTPOINT_BIN_DIR) + "/cutpoint";

struct CliRun {
  int status = -1;
  std::string err;
};

// Runs the binary with stderr captured (stdout discarded).
CliRun run(const std::string& args) {
  const fs::path err = fs::temp_directory_path() / ("cutpoint_cli_err_" + std::to_string(getpid()));
  const std::string cmd = kCutpoint + " " + args + " >/dev/null 2>" + err.string();
  CliRun r;
  const int raw = std::system(cmd.c_str());
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  std::FILE* f = std::fopen(err.string().c_str(), "rb");
  if (f) {
    char buf[4096];
    for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) r.err.append(buf, n);
    std::fclose(f);
  }
  fs::remove(err);
  return r;
}

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

class RenderCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("cutpoint_cli_" + std::to_string(getpid())));
    fs::create_directories(*dir_ / "scenes");
    const CliRun g = run("generate --preset sample --quiet --out " + q(*dir_ / "scenes"));
    ASSERT_EQ(g.status, 0) << g.err;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static fs::path scenes() { return *dir_ / "scenes"; }
  static fs::path out(const std::string& name) { return *dir_ / name; }
  static std::vector<std::string> captures() { return listCaptures(scenes().string()); }
  static fs::path* dir_;
};
fs::path* RenderCli::dir_ = nullptr;

}  // namespace

TEST_F(RenderCli, OneStageToOnePngOfTheRequestedSize) {
  const auto files = captures();
  ASSERT_FALSE(files.empty());
  const CliRun r = run("render " + q(files[0]) + " --stage clusters --size 320x200 --out " + q(out("one.png")));
  ASSERT_EQ(r.status, 0) << r.err;
  const Image image = readPng(out("one.png").string());
  EXPECT_EQ(image.width, 320);
  EXPECT_EQ(image.height, 200);
}

TEST_F(RenderCli, TheCutFigureIsTheSceneBuildersPicture) {
  // Find a capture where the detector accepts a target, in process, with
  // the default config the CLI uses too.
  const Detector detector = Detector::fromConfig(DetectorConfig{});
  for (const std::string& file : captures()) {
    Capture capture = loadCapture(file);
    const Eigen::Vector3f up = capture.up.value_or(DetectorConfig{}.up);
    const Trace trace = detector.run(std::make_shared<const Cloud>(std::move(capture.cloud)), up);
    int accepted = -1;
    for (int t = 0; t < static_cast<int>(trace.targets.size()) && accepted < 0; ++t)
      if (trace.targets[t].accepted) accepted = t;
    if (accepted < 0) continue;
    const int w = 640, h = 360;
    const fs::path png = out("cut_" + captureStem(file) + ".png");
    const CliRun r = run("render " + q(file) + " --stage cut --size 640x360 --camera 'target " +
                         std::to_string(accepted) + "' --out " + q(png));
    ASSERT_EQ(r.status, 0) << r.err;
    const Image image = readPng(png.string());
    const Scene scene = buildScene(trace, Stage::Cut);
    const Camera cam = targetCamera(scene, accepted, double(w) / h);
    const auto p = projectToPixel(cam, trace.targets[accepted].cutting_point.cast<double>(), w, h);
    ASSERT_TRUE(p);
    // The marker colour within the marker's radius of the projected point.
    const Color m = palette::cutMarker();
    int hits = 0;
    const int radius = static_cast<int>(SceneOptions().marker_size / 2);
    for (int dy = -radius; dy <= radius; ++dy)
      for (int dx = -radius; dx <= radius; ++dx) {
        const int x = int(p->pixel.x()) + dx, y = int(p->pixel.y()) + dy;
        if (x < 0 || y < 0 || x >= w || y >= h) continue;
        const std::uint8_t* px = image.at(x, y);
        hits += std::abs(px[0] - int(m.r * 255)) < 3 && std::abs(px[1] - int(m.g * 255)) < 3 &&
                std::abs(px[2] - int(m.b * 255)) < 3;
      }
    EXPECT_GT(hits, 20) << file;
    return;
  }
  // The sample preset is the bundled data/ set, where scene_001 has a cut:
  // finding none is a detector failure, not a skip.
  FAIL() << "the detector accepted no target in the generated sample scenes";
}

TEST_F(RenderCli, DatasetBatchWritesEveryStageOfEveryCapture) {
  const CliRun r =
      run("render " + q(scenes()) + " --stage raw,curve,svm-scatter --size 160x120 --out " + q(out("batch")));
  ASSERT_EQ(r.status, 0) << r.err;
  for (const std::string& file : captures())
    for (const char* stage : {"raw", "curve", "svm-scatter"}) {
      const fs::path f = out("batch") / (captureStem(file) + "_" + stage + ".png");
      ASSERT_TRUE(fs::exists(f)) << f;
      EXPECT_EQ(readPng(f.string()).width, 160);
    }
  EXPECT_NE(r.err.find("render: "), std::string::npos) << "progress lines";
}

TEST_F(RenderCli, SheetTilesStagesAndVectorFilesAreWritten) {
  const auto files = captures();
  ASSERT_FALSE(files.empty());
  const CliRun r =
      run("render " + q(files[0]) + " --stage raw,svm,clusters,cut --size 200x150 --sheet " + q(out("sheet.png")));
  ASSERT_EQ(r.status, 0) << r.err;
  const Image sheet = readPng(out("sheet.png").string());
  EXPECT_GT(sheet.width, 3 * 200);   // 3 columns
  EXPECT_GT(sheet.height, 2 * 150);  // 2 rows
  const CliRun v = run("render " + q(files[0]) + " --stage dag --no-raw --size 320x240 --out " + q(out("dag.svg")));
  ASSERT_EQ(v.status, 0) << v.err;
  std::FILE* f = std::fopen(out("dag.svg").string().c_str(), "rb");
  ASSERT_NE(f, nullptr);
  char head[64] = {};
  EXPECT_GT(std::fread(head, 1, sizeof head - 1, f), 10u);
  std::fclose(f);
  EXPECT_NE(std::string(head).find("<?xml"), std::string::npos);
}

TEST_F(RenderCli, BadInputGetsOneClearLineAndNoFile) {
  const auto files = captures();
  ASSERT_FALSE(files.empty());
  struct Case {
    std::string args, must_mention;
  } cases[] = {
      {"render " + q(files[0]) + " --stage nosuch --out " + q(out("bad1.png")), "nosuch"},
      {"render /no/such.pcd --stage raw --out " + q(out("bad2.png")), "/no/such.pcd"},
      {"render " + q(files[0]) + " --stage raw --size 10x --out " + q(out("bad3.png")), "--size"},
      {"render " + q(files[0]) + " --stage raw --camera 'target x' --out " + q(out("bad4.png")), "--camera"},
      {"render " + q(files[0]) + " --stage raw --camera 'target 99' --out " + q(out("bad5.png")), "target 99"},
      {"render " + q(files[0]) + " --stage raw --out " + q(out("bad6.bmp")), "bad6.bmp"},
      {"render " + q(files[0]) + " --stage raw --out /no/such/dir/x.png", "/no/such/dir"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args);
    const CliRun r = run(c.args);
    EXPECT_NE(r.status, 0);
    EXPECT_NE(r.err.find("error: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.must_mention), std::string::npos) << r.err;
  }
  for (int i = 1; i <= 6; ++i) EXPECT_FALSE(fs::exists(out("bad" + std::to_string(i) + ".png")));
  EXPECT_FALSE(fs::exists(out("bad6.bmp")));
  // A broken capture file: named in the message, exit status non-zero.
  const fs::path broken = out("broken.pcd");
  std::FILE* f = std::fopen(broken.string().c_str(), "wb");
  std::fputs("# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\n", f);
  std::fclose(f);
  const CliRun r = run("render " + q(broken) + " --stage raw --out " + q(out("broken.png")));
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("broken.pcd"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out("broken.png")));
}
