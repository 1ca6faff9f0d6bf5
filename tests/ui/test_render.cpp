// Off-screen rendering of every stage of the hand-built Trace, checked on
// the image itself: the element the scene says is frontmost at a pixel (the
// CPU picker, same camera) has its colour in the rendered image there; the
// cutting-point marker sits on the projected cutting point; two renders are
// identical; files (PNG, SVG, PDF) are written whole. Runs under xvfb-run
// (tests/ui/run_headless.sh) or starts its own Xvfb (ensureDisplay).
// Set CUTPOINT_KEEP_RENDERS=DIR to keep the images for a look.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include "cutpoint/io/atomic_file.h"
#include "cutpoint/io/errors.h"
#include "cutpoint/render/display.h"
#include "cutpoint/render/offscreen.h"
#include "cutpoint/scene/camera.h"
#include "cutpoint/scene/label_placement.h"
#include "cutpoint/scene/picking.h"
#include "cutpoint/scene/scene_builder.h"
#include "cutpoint/scene/svg_export.h"
#include "trace_fixture.h"

using namespace cutpoint;
using namespace cutpoint::scene;
namespace fs = std::filesystem;

namespace {

constexpr int kW = 640, kH = 480;
constexpr int kColorTolerance = 6;  // 8-bit levels: rounding only, no lighting in these renders

class RenderTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ensureDisplay();
    trace_ = new Trace(fixture::makeFixtureTrace());
    renderer_ = new OffscreenRenderer(kW, kH);
  }
  static void TearDownTestSuite() {
    delete renderer_;
    delete trace_;
  }
  static const Trace& trace() { return *trace_; }
  static OffscreenRenderer& renderer() { return *renderer_; }

  // Flat colours so a pixel can be compared with its element's colour.
  static Scene flatScene(Stage stage, SceneOptions options = {}) {
    options.caption = false;
    Scene s = buildScene(trace(), stage, options);
    s.lighting = false;
    return s;
  }
  static void keep(const Image& image, const std::string& name) {
    if (const char* dir = std::getenv("CUTPOINT_KEEP_RENDERS")) writePng(image, std::string(dir) + "/" + name + ".png");
  }
  static Trace* trace_;
  static OffscreenRenderer* renderer_;
};
Trace* RenderTest::trace_ = nullptr;
OffscreenRenderer* RenderTest::renderer_ = nullptr;

bool near(const std::uint8_t* px, const Color& c, int tol = kColorTolerance) {
  const int e[3] = {int(std::lround(c.r * 255)), int(std::lround(c.g * 255)), int(std::lround(c.b * 255))};
  for (int k = 0; k < 3; ++k)
    if (std::abs(int(px[k]) - e[k]) > tol) return false;
  return true;
}

// For sampled elements of `name`: the pick at the element's projected
// centre names the frontmost element; the pixel must show that element's
// colour. Returns the fraction that matched (of those picked in `name`).
double pickedColorAgreement(const Scene& scene, const Camera& cam, const Image& image, const std::string& name,
                            int* checked) {
  const Structure* s = scene.find(name);
  if (!s) throw std::runtime_error("no structure " + name);
  int ok = 0, n = 0;
  const int step = std::max(1, s->elementCount() / 300);
  for (int e = 0; e < s->elementCount(); e += step) {
    const auto p = projectToPixel(cam, s->anchorOf(e).cast<double>(), kW, kH);
    if (!p) continue;
    const int x = int(p->pixel.x()), y = int(p->pixel.y());
    if (x < 0 || y < 0 || x >= kW || y >= kH) continue;
    PickOptions po;
    po.tolerance_px = 0;
    const PickResult r = pickScene(scene, cam, kW, kH, x + 0.5, y + 0.5, po);
    if (r.structure != name) continue;
    ++n;
    ok += near(image.at(x, y), scene.find(r.structure)->colorOf(r.element));
  }
  *checked = n;
  return n ? double(ok) / n : 0.0;
}

}  // namespace

TEST_F(RenderTest, VoxelStagesShowTheirElementColorsWhereTheyProject) {
  const std::pair<Stage, const char*> cases[] = {{Stage::Svm, "svm"},           {Stage::Sparse, "sparse"},
                                                 {Stage::Clusters, "clusters"}, {Stage::Expanded, "expanded"},
                                                 {Stage::Slices, "slices"},     {Stage::Dag, "dag_nodes"},
                                                 {Stage::Paths, "kept_nodes"}};
  for (const auto& [stage, name] : cases) {
    SCOPED_TRACE(stageName(stage));
    SceneOptions o;
    o.raw_under = false;  // nothing blends with the stage's colours
    o.layers[stageIndex(Stage::Sparse)].opacity = 1.f;
    o.svm_as_voxels = stage == Stage::Svm;
    Scene scene = flatScene(stage, o);
    for (auto& s : scene.structures) s.opacity = s.name == name ? 1.f : 0.f;  // only the checked layer
    for (auto& s : scene.structures) s.visible = s.name == name;
    const Camera cam = targetCamera(scene, 0, double(kW) / kH);
    const Image image = renderer().render(scene, cam);
    keep(image, std::string("flat_") + stageName(stage));
    int checked = 0;
    const double agreement = pickedColorAgreement(scene, cam, image, name, &checked);
    EXPECT_GE(checked, 5);
    EXPECT_GE(agreement, 0.9) << checked << " elements checked";
  }
}

TEST_F(RenderTest, RawStageShowsRedFruitAndGreenPedunclePixels) {
  const Scene scene = flatScene(Stage::Raw);
  const Camera cam = frontCamera(scene, double(kW) / kH);
  const Image image = renderer().render(scene, cam);
  keep(image, "raw");
  const fixture::FixtureGeometry g;
  // The fruit's front pole, and a point on the front of the peduncle.
  const Eigen::Vector3d pole = (g.fruit_center[0] - Eigen::Vector3f(0, 0, g.fruit_radius)).cast<double>();
  const auto p = projectToPixel(cam, pole, kW, kH);
  ASSERT_TRUE(p);
  EXPECT_TRUE(near(image.at(int(p->pixel.x()), int(p->pixel.y())), rgb8(g.fruit[0], g.fruit[1], g.fruit[2]), 2));
  const Eigen::Vector3d stalk(0, -0.012, 0.4 - g.peduncle_radius);
  const auto q = projectToPixel(cam, stalk, kW, kH);
  ASSERT_TRUE(q);
  int green = 0;  // within 2 px: the points are 2 px and 0.8 mm apart
  for (int dy = -2; dy <= 2; ++dy)
    for (int dx = -2; dx <= 2; ++dx)
      green += near(image.at(int(q->pixel.x()) + dx, int(q->pixel.y()) + dy),
                    rgb8(g.peduncle[0], g.peduncle[1], g.peduncle[2]), 2);
  EXPECT_GT(green, 0);
  // The top-left corner is background.
  EXPECT_TRUE(near(image.at(1, 1), scene.background, 0));
}

TEST_F(RenderTest, CuttingPointMarkerIsAtTheProjectedCuttingPoint) {
  for (const char* preset : {"front", "side", "target 0"}) {
    SCOPED_TRACE(preset);
    Scene scene = buildScene(trace(), Stage::Cut);  // lit, with captions and labels: the real figure
    const Camera cam = presetCamera(parseCameraSpec(preset), scene, double(kW) / kH);
    const Image image = renderer().render(scene, cam);
    keep(image, std::string("cut_") + (preset[0] == 't' ? "target" : preset));
    const auto p = projectToPixel(cam, trace().targets[0].cutting_point.cast<double>(), kW, kH);
    ASSERT_TRUE(p);
    double sx = 0, sy = 0;
    int n = 0;
    // The legend's swatch of the marker colour is not the marker.
    const LabelBox legend = layoutLegend(scene, kW, kH).box;
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x)
        if (near(image.at(x, y), palette::cutMarker(), 2) && !legend.intersects({x + 0.5, y + 0.5, 0.1, 0.1}))
          sx += x + 0.5, sy += y + 0.5, ++n;
    ASSERT_GT(n, 20) << "no marker-coloured pixels";
    EXPECT_NEAR(sx / n, p->pixel.x(), 2.0);
    EXPECT_NEAR(sy / n, p->pixel.y(), 2.0);
  }
}

TEST_F(RenderTest, TwoRunsGiveIdenticalImages) {
  for (Stage stage : kAllStages) {
    SCOPED_TRACE(stageName(stage));
    const Scene scene = buildScene(trace(), stage);
    const Camera cam = frontCamera(scene, double(kW) / kH);
    const Image a = renderer().render(scene, cam);
    OffscreenRenderer fresh(kW, kH);
    const Image b = fresh.render(scene, cam);
    keep(a, std::string("lit_") + stageName(stage));
    ASSERT_EQ(a.rgb.size(), b.rgb.size());
    EXPECT_TRUE(a.rgb == b.rgb);
    // Not blank: the stage drew something besides the background.
    int drawn = 0;
    for (int y = 0; y < kH; y += 2)
      for (int x = 0; x < kW; x += 2) drawn += !near(a.at(x, y), scene.background, 0);
    EXPECT_GT(drawn, 100);
  }
}

TEST_F(RenderTest, LitClustersKeepTheirHue) {
  SceneOptions o;
  o.raw_under = false;
  const Scene scene = buildScene(trace(), Stage::Clusters, o);
  const Camera cam = targetCamera(scene, 1, double(kW) / kH);
  const Image image = renderer().render(scene, cam);
  const auto p = projectToPixel(cam, trace().clusters[1].centroid.cast<double>() - Eigen::Vector3d(0, 0, 0.02), kW, kH);
  ASSERT_TRUE(p);
  const std::uint8_t* px = image.at(int(p->pixel.x()), int(p->pixel.y()));
  const Color c = palette::cluster(1);
  // Shading scales the colour; its dominant channel stays dominant.
  const float expected[3] = {c.r, c.g, c.b};
  const int dominant = int(std::max_element(expected, expected + 3) - expected);
  for (int k = 0; k < 3; ++k)
    if (k != dominant) {
      EXPECT_GT(px[dominant], px[k]);
    }
}

TEST_F(RenderTest, FilesArePngSvgAndPdf) {
  const fs::path dir = fs::temp_directory_path() / ("cutpoint_render_test_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const Scene scene = buildScene(trace(), Stage::Dag);
  const Camera cam = targetCamera(scene, 0, double(kW) / kH);
  const Image image = renderer().render(scene, cam);
  renderer().renderToFile(scene, cam, (dir / "dag.png").string());
  const Image back = readPng((dir / "dag.png").string());
  EXPECT_EQ(back.width, kW);
  EXPECT_EQ(back.height, kH);
  EXPECT_TRUE(back.rgb == image.rgb);
  renderer().renderToFile(scene, cam, (dir / "dag.svg").string());
  const std::string svg = readFileText((dir / "dag.svg").string());
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  renderer().renderToFile(scene, cam, (dir / "dag.pdf").string());
  const std::string pdf = readFileText((dir / "dag.pdf").string());
  EXPECT_EQ(pdf.rfind("%PDF", 0), 0u);
  EXPECT_NE(pdf.find("%%EOF"), std::string::npos);
  EXPECT_THROW(renderer().renderToFile(scene, cam, (dir / "dag.bmp2").string()), InputError);
  EXPECT_THROW(renderer().renderToFile(scene, cam, "/no/such/dir/x.png"), InputError);
  EXPECT_FALSE(fs::exists("/no/such/dir/x.png"));
  fs::remove_all(dir);
}

TEST_F(RenderTest, SvgIsVectorWithTheMarkerAtTheProjectedCuttingPoint) {
  const Scene scene = buildScene(trace(), Stage::Cut);
  const Camera cam = targetCamera(scene, 0, double(kW) / kH);
  const std::string svg = sceneToSvg(scene, cam, kW, kH);
  const std::string key = "<circle cx=\"";
  const std::size_t at = svg.find("fill=\"#ff00ff\"");
  ASSERT_NE(at, std::string::npos) << "no cutting-point marker";
  const std::size_t c = svg.rfind(key, at);
  ASSERT_NE(c, std::string::npos);
  double cx = 0, cy = 0;
  ASSERT_EQ(std::sscanf(svg.c_str() + c, "<circle cx=\"%lf\" cy=\"%lf\"", &cx, &cy), 2);
  const auto p = projectToPixel(cam, trace().targets[0].cutting_point.cast<double>(), kW, kH);
  EXPECT_NEAR(cx, p->pixel.x(), 0.01);
  EXPECT_NEAR(cy, p->pixel.y(), 0.01);
  // The scissors' plane is a polygon and the cloud's points are rects, not an image.
  EXPECT_NE(svg.find("<polygon"), std::string::npos);
  EXPECT_NE(svg.find("<rect x="), std::string::npos);
  EXPECT_EQ(svg.find("<image"), std::string::npos);
  // Cube faces of the clusters carry the cluster colour (flat scene: unshaded).
  SceneOptions o;
  o.raw_under = false;
  Scene clusters = buildScene(trace(), Stage::Clusters, o);
  clusters.lighting = false;
  const std::string cs = sceneToSvg(clusters, cam, kW, kH);
  char color[16];
  const Color c0 = palette::cluster(0);
  std::snprintf(color, sizeof color, "#%02x%02x%02x", int(std::lround(c0.r * 255)), int(std::lround(c0.g * 255)),
                int(std::lround(c0.b * 255)));
  EXPECT_NE(cs.find(std::string("fill=\"") + color + "\""), std::string::npos) << color;
}

TEST_F(RenderTest, CurveChartShowsTheCurveAndTheChosenNode) {
  const std::vector<CurveData> curves = {curveFor(trace(), 0), curveFor(trace(), 1)};
  const Image image = renderer().renderCurves(curves);
  keep(image, "curve");
  ASSERT_EQ(image.width, kW);
  int chosen = 0, line = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      chosen += near(image.at(x, y), palette::cutMarker(), 30);
      line += near(image.at(x, y), rgb8(30, 60, 200), 30);
    }
  EXPECT_GT(chosen, 10) << "the chosen-node marker";
  EXPECT_GT(line, 50) << "the D(n) line";
}

TEST_F(RenderTest, AVectorCurveChartIsTheSameBytesWhenWrittenAgain) {
  // GL2PS stamps the time of writing; a figure rerun a second later must
  // not differ, or every regeneration of docs/img changes every SVG.
  const fs::path dir = fs::temp_directory_path() / ("cutpoint_render_svg_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::vector<CurveData> curves = {curveFor(trace(), 0)};
  const std::vector<std::string> exts = {".svg", ".eps"};
  for (const std::string& ext : exts) renderer().renderCurvesToFile(curves, (dir / ("a" + ext)).string());
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));  // the stamp has whole seconds
  for (const std::string& ext : exts) {
    renderer().renderCurvesToFile(curves, (dir / ("b" + ext)).string());
    const std::string a = readFileText((dir / ("a" + ext)).string());
    EXPECT_NE(a.find("GL2PS"), std::string::npos) << ext;
    EXPECT_EQ(a.find("CreationDate"), std::string::npos) << ext;
    EXPECT_TRUE(a == readFileText((dir / ("b" + ext)).string())) << ext;
  }
  fs::remove_all(dir);
}

TEST_F(RenderTest, FigureSheetTilesImagesWithCaptions) {
  Image a, b;
  a.width = b.width = 40;
  a.height = b.height = 30;
  a.rgb.assign(40 * 30 * 3, 255);
  b.rgb.assign(40 * 30 * 3, 0);
  SheetOptions o;
  o.columns = 2;
  const Image sheet = tileImages({a, b}, {"a", "b"}, o);
  EXPECT_EQ(sheet.width, 2 * 40 + 3 * o.gap);
  EXPECT_EQ(sheet.height, 30 + o.caption_height + 2 * o.gap);
  EXPECT_EQ(sheet.at(o.gap + 40 + o.gap + 5, o.gap + 5)[0], 0);  // the black tile in column 2
  int ink = 0;                                                   // caption text under the tiles
  for (int y = o.gap + 30; y < o.gap + 30 + o.caption_height; ++y)
    for (int x = 0; x < sheet.width; ++x) ink += sheet.at(x, y)[0] < 128;
  EXPECT_GT(ink, 0);
}

// In a child process: no DISPLAY -> ensureDisplay starts Xvfb and renders;
// no DISPLAY and no Xvfb on PATH -> one clear DisplayError, no abort.
TEST(Display, StartsItsOwnXvfbOrFailsWithOneClearLine) {
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    unsetenv("DISPLAY");
    try {
      ensureDisplay();
      if (!ownXvfbRunning() || !displayUsable()) _exit(10);
      const Image img = renderToImage(buildScene(fixture::makeFixtureTrace(), Stage::Raw), Camera{}, 64, 48);
      _exit(img.width == 64 ? 0 : 11);
    } catch (...) {
      _exit(12);
    }
  }
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << "the child died by a signal";
  EXPECT_EQ(WEXITSTATUS(status), 0);

  int pipefd[2];
  ASSERT_EQ(pipe(pipefd), 0);
  const pid_t child2 = fork();
  ASSERT_GE(child2, 0);
  if (child2 == 0) {
    close(pipefd[0]);
    unsetenv("DISPLAY");
    setenv("PATH", "/nonexistent", 1);
    try {
      ensureDisplay();
      _exit(20);
    } catch (const DisplayError& e) {
      const std::string m = e.what();
      (void)!write(pipefd[1], m.data(), m.size());
      _exit(0);
    }
  }
  close(pipefd[1]);
  std::string message;
  char buf[512];
  for (ssize_t n; (n = read(pipefd[0], buf, sizeof buf)) > 0;) message.append(buf, n);
  close(pipefd[0]);
  waitpid(child2, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_NE(message.find("xvfb"), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << "one line";
}
