// The dag-graph figure to PNG and SVG (the library and `cutpoint render
// --stage dag-graph`), placed labels and legends as drawn pixels, and the
// capture's folder in the title. Needs a display (run_headless.sh).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <regex>

#include "cutpoint/io/atomic_file.h"
#include "cutpoint/render/display.h"
#include "cutpoint/render/figure.h"
#include "cutpoint/scene/dag_layout.h"
#include "cutpoint/scene/label_placement.h"
#include "trace_fixture.h"

using namespace cutpoint;
using namespace cutpoint::scene;
namespace fs = std::filesystem;

namespace {

constexpr int kW = 800, kH = 450;

bool near(const std::uint8_t* px, const Color& c, int tolerance) {
  return std::abs(px[0] - std::lround(c.r * 255)) <= tolerance &&
         std::abs(px[1] - std::lround(c.g * 255)) <= tolerance && std::abs(px[2] - std::lround(c.b * 255)) <= tolerance;
}

int countColor(const Image& image, const Color& c, int tolerance, int x0 = 0, int y0 = 0, int x1 = -1, int y1 = -1) {
  if (x1 < 0) x1 = image.width;
  if (y1 < 0) y1 = image.height;
  int n = 0;
  for (int y = std::max(0, y0); y < std::min(image.height, y1); ++y)
    for (int x = std::max(0, x0); x < std::min(image.width, x1); ++x) n += near(image.at(x, y), c, tolerance);
  return n;
}

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("cutpoint_pictures_" + std::to_string(getpid()));
  fs::create_directories(p);
  return p / name;
}

class RenderPictures : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ensureDisplay();
    trace_ = new Trace(fixture::makeFixtureTrace());
    renderer_ = new OffscreenRenderer(kW, kH);
  }
  static void TearDownTestSuite() {
    delete renderer_;
    delete trace_;
    std::error_code ec;
    fs::remove_all(scratch("x").parent_path(), ec);
  }
  static const Trace& trace() { return *trace_; }
  static OffscreenRenderer& renderer() { return *renderer_; }
  static Trace* trace_;
  static OffscreenRenderer* renderer_;
};
Trace* RenderPictures::trace_ = nullptr;
OffscreenRenderer* RenderPictures::renderer_ = nullptr;

}  // namespace

TEST_F(RenderPictures, DagGraphPngDrawsEveryNodeInItsRoleColorAndTheKeptPathBold) {
  const auto spec = figureFromName("dag-graph");
  ASSERT_TRUE(spec);
  EXPECT_EQ(spec->kind, FigureKind::DagGraph);
  FigureOptions fo;
  fo.scene.target = 0;
  const Scene scene = figureScene(trace(), *spec, fo, nullptr);
  const Camera cam = figureCamera(scene, *spec, fo, double(kW) / kH);
  const Image image = renderFigure(renderer(), trace(), *spec, fo, nullptr);
  ASSERT_EQ(image.width, kW);
  const DagLayout layout = layoutDag(trace(), 0, 0);
  int matched = 0;
  for (const DagNodeLayout& n : layout.nodes) {
    const auto p = projectToPixel(cam, Eigen::Vector3d(n.position.x(), n.position.y(), 0), kW, kH);
    ASSERT_TRUE(p);
    matched += near(image.at(int(p->pixel.x()), int(p->pixel.y())), palette::role(n.role), 3);
  }
  EXPECT_GE(matched, static_cast<int>(layout.nodes.size() * 9 / 10)) << matched << " of " << layout.nodes.size();
  // The kept path between two kept nodes, drawn bold in its colour.
  ASSERT_GE(layout.kept_path.size(), 2u);
  const auto a = projectToPixel(cam,
                                Eigen::Vector3d(layout.nodes[layout.kept_path[0]].position.x(),
                                                layout.nodes[layout.kept_path[0]].position.y(), 0),
                                kW, kH);
  const auto b = projectToPixel(cam,
                                Eigen::Vector3d(layout.nodes[layout.kept_path[1]].position.x(),
                                                layout.nodes[layout.kept_path[1]].position.y(), 0),
                                kW, kH);
  const Eigen::Vector2d mid = (a->pixel + b->pixel) * 0.5;
  EXPECT_GT(
      countColor(image, palette::keptPath(), 3, int(mid.x()) - 4, int(mid.y()) - 4, int(mid.x()) + 5, int(mid.y()) + 5),
      20)
      << "no bold kept-path stroke between its first two nodes";
  // The legend at the bottom left has the role colours as swatches.
  const LegendLayout legend = layoutLegend(scene, kW, kH);
  ASSERT_FALSE(scene.legend.empty());
  EXPECT_GT(countColor(image, palette::role(1), 3, int(legend.box.x), int(legend.box.y),
                       int(legend.box.x + legend.box.w), int(legend.box.y + legend.box.h)),
            10);
}

TEST_F(RenderPictures, DagGraphSvgHasANodeCircleAndAKeptStrokePerElement) {
  const fs::path file = scratch("dag.svg");
  FigureOptions fo;
  fo.scene.target = 0;
  renderFigureToFile(renderer(), trace(), *figureFromName("dag-graph"), fo, nullptr, file.string());
  const std::string svg = readFileText(file.string());
  const DagLayout layout = layoutDag(trace(), 0, 0);
  int role_polygons = 0;
  const Color pedunc = palette::role(1);
  char hex[8];
  std::snprintf(hex, sizeof hex, "#%02x%02x%02x", int(std::lround(pedunc.r * 255)), int(std::lround(pedunc.g * 255)),
                int(std::lround(pedunc.b * 255)));
  for (std::size_t at = svg.find(std::string("fill=\"") + hex); at != std::string::npos;
       at = svg.find(std::string("fill=\"") + hex, at + 1))
    ++role_polygons;
  int peduncles = 0;
  for (const DagNodeLayout& n : layout.nodes) peduncles += n.role == 1;
  EXPECT_GE(role_polygons, peduncles);  // one per node, plus the legend swatch
  const std::regex kept("stroke-width=\"7\"");
  const auto count = std::distance(std::sregex_iterator(svg.begin(), svg.end(), kept), std::sregex_iterator());
  EXPECT_EQ(count, static_cast<long>(layout.kept_path.size()) - 1);
  EXPECT_NE(svg.find(">kept path<"), std::string::npos);
  EXPECT_NE(svg.find("Slice graph of T0"), std::string::npos);
}

TEST_F(RenderPictures, CutLabelsDrawOnABackingBoxAndTheTitleNamesTheFolder) {
  FigureOptions fo;
  fo.title = captureTitle("/data/20230628_p5/capture.rgbd.json");
  fo.camera = parseCameraSpec("target 0");
  const FigureSpec spec = *figureFromName("cut");
  const Scene scene = figureScene(trace(), spec, fo, nullptr);
  EXPECT_NE(scene.caption.find("20230628_p5/capture.rgbd.json"), std::string::npos) << scene.caption;
  const Camera cam = figureCamera(scene, spec, fo, double(kW) / kH);
  const Image image = renderer().render(scene, cam);
  const auto groups = placeSceneLabels(scene, cam, kW, kH);
  ASSERT_EQ(groups.size(), 1u);
  for (const PlacedLabel& l : groups[0].labels) {
    ASSERT_TRUE(l.shown);
    // Inside the box: the background colour (the backing) and the text's ink.
    const int bg = countColor(image, scene.background, 40, int(l.box.x) + 2, int(l.box.y) + 2,
                              int(l.box.x + l.box.w) - 2, int(l.box.y + l.box.h) - 2);
    const int ink = countColor(image, Color{0, 0, 0}, 90, int(l.box.x) + 2, int(l.box.y) + 2,
                               int(l.box.x + l.box.w) - 2, int(l.box.y + l.box.h) - 2);
    const int area = int((l.box.w - 4) * (l.box.h - 4));
    EXPECT_GT(bg, area / 2) << "no backing box";
    EXPECT_GT(ink, 15) << "no text in the box";
  }
}

TEST(RenderPicturesCli, DagGraphStageWritesPngAndSvg) {
  const std::string capture = std::string(CUTPOINT_SOURCE_DIR) + "/data/scene_001.rgbd.json";
  if (!fs::exists(capture)) GTEST_SKIP() << capture << " not found";
  const std::string bin = std::string(CUTPOINT_BIN_DIR) + "/cutpoint";
  const fs::path dir = fs::temp_directory_path() / ("cutpoint_dag_cli_" + std::to_string(getpid()));
  fs::create_directories(dir);
  for (const char* ext : {"png", "svg"}) {
    SCOPED_TRACE(ext);
    const fs::path out = dir / (std::string("graph.") + ext);
    const std::string cmd =
        bin + " render '" + capture + "' --stage dag-graph --size 640x360 --out '" + out.string() + "' >/dev/null 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    ASSERT_TRUE(fs::exists(out));
    if (std::string(ext) == "png") {
      const Image image = readPng(out.string());
      EXPECT_EQ(image.width, 640);
      EXPECT_GT(countColor(image, palette::keptPath(), 3), 30) << "no kept path drawn";
    } else {
      const std::string svg = readFileText(out.string());
      EXPECT_NE(svg.find("<svg"), std::string::npos);
      EXPECT_NE(svg.find("Slice graph of T"), std::string::npos);
      EXPECT_NE(svg.find("data/scene_001.rgbd.json"), std::string::npos) << "the title names the folder";
    }
  }
  // An unknown stage names the new one among the choices.
  const std::string bad = bin + " render '" + capture + "' --stage dag-grap --out '" + (dir / "x.png").string() +
                          "' 2>&1 | grep -q dag-graph";
  EXPECT_EQ(std::system(bad.c_str()), 0);
  fs::remove_all(dir);
}

TEST(RenderPicturesCli, ARolledRealFrameIsRenderedInPortraitSoTheCloudFillsIt) {
  const std::string capture = std::string(CUTPOINT_SHARED_DIR) + "/real/20230628_p5/capture.rgbd.json";
  if (!fs::exists(capture)) GTEST_SKIP() << capture << " not found (the real frames live in ../shared/real/)";
  const std::string bin = std::string(CUTPOINT_BIN_DIR) + "/cutpoint";
  const fs::path out = fs::temp_directory_path() / ("cutpoint_real_raw_" + std::to_string(getpid()) + ".png");
  const std::string cmd =
      bin + " render '" + capture + "' --up -1,0,0 --stage raw --out '" + out.string() + "' >/dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const Image image = readPng(out.string());
  fs::remove(out);
  EXPECT_GT(image.height, image.width) << "up = -x: the frame stands on its side";
  // The cloud spans most of the width as well as the height (rows clear of the caption).
  int left = image.width, right = -1;
  for (int y = image.height / 10; y < image.height * 9 / 10; y += 4)
    for (int x = 0; x < image.width; ++x)
      if (!near(image.at(x, y), Color{1, 1, 1}, 8)) left = std::min(left, x), right = std::max(right, x);
  EXPECT_GT(right - left, image.width * 0.8) << left << ".." << right;
}
