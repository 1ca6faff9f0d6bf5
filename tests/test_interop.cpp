// Interop with the tools field researchers use: files that Open3D and PCL's
// command-line tools write load with the same points and colours those
// tools read from them, and files we write read back the same in Open3D and
// PCL. Open3D is driven from python (tests/interop/open3d_io.py); each test
// skips, saying why, when Debian's python3-open3d or pcl-tools is missing
// (.ci/setup installs both). `cutpoint convert` is checked here too: it is
// how a capture is handed to those tools.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "cutpoint/io/cloud_io.h"
#include "cutpoint/io/cloud_writer.h"
#include "cutpoint/io/errors.h"

using namespace cutpoint;
namespace fs = std::filesystem;

namespace {

const char* kPython = "/usr/bin/python3";
const std::string kScript = std::string(CUTPOINT_SOURCE_DIR) + "/tests/interop/open3d_io.py";

bool commandWorks(const std::string& command) { return std::system((command + " >/dev/null 2>&1").c_str()) == 0; }

bool haveOpen3d() {
  static const bool ok = commandWorks(std::string(kPython) + " -c 'import open3d'");
  return ok;
}

bool havePclTools() {
  static const bool ok =
      commandWorks("command -v pcl_convert_pcd_ascii_binary") && commandWorks("command -v pcl_pcd2ply");
  return ok;
}

struct Point {
  Eigen::Vector3d p;
  Rgb c;
};

// FILE.o3d.txt: "x y z r g b" per point, as Open3D read FILE.
std::vector<Point> readDump(const std::string& file) {
  std::ifstream in(file);
  std::vector<Point> out;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::string x, y, z;
    int r, g, b;
    s >> x >> y >> z >> r >> g >> b;
    out.push_back({Eigen::Vector3d(std::strtod(x.c_str(), nullptr), std::strtod(y.c_str(), nullptr),
                                   std::strtod(z.c_str(), nullptr)),
                   Rgb{std::uint8_t(r), std::uint8_t(g), std::uint8_t(b)}});
  }
  return out;
}

// Our reading of `file` against another reader's, point by point; NaN
// points must be NaN in both. `tolerance` is for coordinates a tool wrote
// as rounded text.
void expectSameCloud(const Cloud& ours, const std::vector<Point>& theirs, const std::string& what,
                     double tolerance = 0) {
  ASSERT_EQ(ours.size(), theirs.size()) << what;
  int mismatches = 0;
  for (std::size_t i = 0; i < ours.size() && mismatches < 5; ++i) {
    const Eigen::Vector3f& p = ours.points[i];
    const Eigen::Vector3d& q = theirs[i].p;
    bool same = ours.colors[i] == theirs[i].c;
    for (int k = 0; k < 3; ++k) {
      if (std::isnan(p[k]) || std::isnan(q[k]))
        same = same && std::isnan(p[k]) && std::isnan(q[k]);
      else
        same = same && (tolerance > 0 ? std::abs(p[k] - q[k]) <= tolerance : p[k] == static_cast<float>(q[k]));
    }
    if (!same) {
      ++mismatches;
      ADD_FAILURE() << what << ": point " << i << " is (" << p.transpose() << " | " << int(ours.colors[i][0]) << " "
                    << int(ours.colors[i][1]) << " " << int(ours.colors[i][2]) << ") for us, (" << q.transpose()
                    << " | " << int(theirs[i].c[0]) << " " << int(theirs[i].c[1]) << " " << int(theirs[i].c[2])
                    << ") for the other reader";
    }
  }
}

std::vector<Point> asPoints(const Cloud& c, bool finite_only) {
  std::vector<Point> out;
  for (std::size_t i = 0; i < c.size(); ++i)
    if (!finite_only || c.points[i].allFinite()) out.push_back({c.points[i].cast<double>(), c.colors[i]});
  return out;
}

Cloud finitePart(const Cloud& c) {
  Cloud out;
  for (std::size_t i = 0; i < c.size(); ++i)
    if (c.points[i].allFinite()) out.points.push_back(c.points[i]), out.colors.push_back(c.colors[i]);
  out.width = static_cast<int>(out.points.size());
  return out;
}

// 20 x 15 organized, a few hundred points with every colour byte used and
// some NaN pixels.
Cloud sampleCloud() {
  Cloud c;
  c.width = 20;
  c.height = 15;
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> xy(-0.3f, 0.3f), z(0.3f, 1.5f);
  for (int i = 0; i < c.width * c.height; ++i) {
    c.points.emplace_back(xy(rng), xy(rng), z(rng));
    c.colors.push_back(
        {static_cast<std::uint8_t>(rng()), static_cast<std::uint8_t>(rng()), static_cast<std::uint8_t>(rng())});
  }
  c.colors[0] = {200, 1, 30};
  for (const int i : {3, 50, 299}) c.points[i] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  return c;
}

class InteropTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("cutpoint_interop_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  void run(const std::string& command) {
    const std::string log = path("command.log");
    const int status = std::system((command + " >" + log + " 2>&1").c_str());
    std::ifstream in(log);
    const std::string output{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    ASSERT_EQ(status, 0) << command << "\n" << output;
  }
  fs::path dir_;
};

}  // namespace

TEST_F(InteropTest, FilesOpen3dWritesLoadAsOpen3dReadsThem) {
  if (!haveOpen3d()) GTEST_SKIP() << "python3-open3d is not installed (.ci/setup installs it)";
  run(std::string(kPython) + " " + kScript + " write " + dir_.string());
  for (const char* name :
       {"open3d-ascii.pcd", "open3d-binary.pcd", "open3d-compressed.pcd", "open3d-ascii.ply", "open3d-binary.ply"}) {
    const Cloud ours = loadCapture(path(name)).cloud;
    const std::vector<Point> theirs = readDump(path(name) + ".o3d.txt");
    ASSERT_EQ(theirs.size(), 300u) << name;
    EXPECT_EQ(theirs[0].c, (Rgb{200, 1, 30})) << name << ": Open3D itself changed the colour";
    expectSameCloud(ours, theirs, name);
  }
}

TEST_F(InteropTest, FilesWeWriteLoadInOpen3dAsTheyLoadHere) {
  if (!haveOpen3d()) GTEST_SKIP() << "python3-open3d is not installed (.ci/setup installs it)";
  const Cloud cloud = sampleCloud();
  const std::pair<const char*, CloudFormat> files[] = {{"ours-ascii.pcd", CloudFormat::PcdAscii},
                                                       {"ours-binary.pcd", CloudFormat::PcdBinary},
                                                       {"ours-compressed.pcd", CloudFormat::PcdCompressed},
                                                       {"ours-ascii.ply", CloudFormat::PlyAscii},
                                                       {"ours-binary.ply", CloudFormat::PlyBinary}};
  std::string args;
  for (const auto& [name, format] : files) {
    writeCloud(cloud, path(name), format);
    args += " " + path(name);
  }
  run(std::string(kPython) + " " + kScript + " read" + args);
  for (const auto& [name, format] : files) {
    const bool ply = format == CloudFormat::PlyAscii || format == CloudFormat::PlyBinary;
    // PCD keeps the organized grid and its NaN pixels; PLY has only the finite points.
    const std::vector<Point> theirs = readDump(path(name) + ".o3d.txt");
    expectSameCloud(ply ? finitePart(cloud) : cloud, theirs, std::string(name) + " read by Open3D");
    expectSameCloud(loadCapture(path(name)).cloud, theirs, std::string(name) + " read by us");
  }
}

TEST_F(InteropTest, PclToolsReadWhatWeWriteAndWeReadWhatTheyWrite) {
  if (!havePclTools()) GTEST_SKIP() << "pcl-tools is not installed (.ci/setup installs it)";
  const Cloud cloud = sampleCloud();
  const std::vector<Point> expected = asPoints(cloud, false);
  writePcd(cloud, path("ours.pcd"), CloudFormat::PcdBinary);
  writePcd(cloud, path("ours-ascii.pcd"), CloudFormat::PcdAscii);
  // PCL re-encodes our files in its three encodings (its ascii prints rgb as
  // a TYPE U integer, and coordinates to 8 digits).
  run("pcl_convert_pcd_ascii_binary " + path("ours.pcd") + " " + path("pcl-ascii.pcd") + " 0");
  run("pcl_convert_pcd_ascii_binary " + path("ours-ascii.pcd") + " " + path("pcl-binary.pcd") + " 1");
  run("pcl_convert_pcd_ascii_binary " + path("ours.pcd") + " " + path("pcl-compressed.pcd") + " 2");
  expectSameCloud(loadCapture(path("pcl-ascii.pcd")).cloud, expected, "pcl-ascii.pcd", 1e-6);
  expectSameCloud(loadCapture(path("pcl-binary.pcd")).cloud, expected, "pcl-binary.pcd");
  const Cloud compressed = loadCapture(path("pcl-compressed.pcd")).cloud;
  expectSameCloud(compressed, expected, "pcl-compressed.pcd");
  EXPECT_EQ(compressed.height, 15);

  // pcl_pcd2ply from a PCD whose rgb is a float (our binary): a good PLY,
  // with a camera element after the vertices. From one whose rgb is TYPE U
  // (any ascii PCD PCL or we write) it writes four colour bytes per vertex
  // under a header of three: refused, never read as garbage.
  run("pcl_pcd2ply " + path("ours.pcd") + " " + path("pcl.ply"));
  const Cloud ply = loadCapture(path("pcl.ply")).cloud;
  ASSERT_EQ(ply.size(), cloud.size());  // pcl_pcd2ply keeps the NaN points
  expectSameCloud(ply, expected, "pcl.ply");
  run("pcl_pcd2ply " + path("pcl-ascii.pcd") + " " + path("pcl-from-ascii.ply"));
  try {
    loadCapture(path("pcl-from-ascii.ply"));
    ADD_FAILURE() << "the PLY pcl_pcd2ply writes from an ascii PCD loaded";
  } catch (const InputError& e) {
    EXPECT_NE(e.problem().find("the binary body is"), std::string::npos) << e.problem();
  }
}

// `cutpoint convert`: the file it writes holds exactly the cloud the
// detector gets from the capture, and bad input leaves nothing behind.
TEST_F(InteropTest, ConvertWritesTheCloudTheDetectorSees) {
  const std::string cutpoint = std::string(CUTPOINT_BIN_DIR) + "/cutpoint";
  ASSERT_TRUE(fs::exists(cutpoint)) << cutpoint << " is not built (a build dependency of this test)";
  // A small RGB-D capture: the 20 x 15 sample as colour and depth images.
  RgbdWriteOptions rgbd;
  rgbd.intrinsics.width = 20, rgbd.intrinsics.height = 15;
  rgbd.intrinsics.fx = rgbd.intrinsics.fy = 30, rgbd.intrinsics.cx = 9.5, rgbd.intrinsics.cy = 7;
  const std::string manifest = writeRgbd(sampleCloud(), path("capture.rgbd.json"), rgbd).manifest;
  const Cloud seen = loadCapture(manifest).cloud;
  ASSERT_TRUE(seen.organized());
  for (const char* encoding : {"ascii", "binary", "compressed"}) {
    const std::string out = path(std::string("sub/rgbd-") + encoding + ".pcd");
    run(cutpoint + " convert " + manifest + " --out " + out + " --encoding " + encoding);
    const Cloud back = loadCapture(out).cloud;
    EXPECT_EQ(back.width, seen.width) << encoding;
    EXPECT_EQ(back.height, seen.height) << encoding;
    expectSameCloud(back, asPoints(seen, false), out);
  }
  run(cutpoint + " convert " + manifest + " --out " + path("rgbd.ply"));
  expectSameCloud(loadCapture(path("rgbd.ply")).cloud, asPoints(seen, true), "rgbd.ply");

  // Bad input: `error:` naming the file, exit status 2, no file written.
  const std::string bad = path("bad.pcd");
  std::ofstream(bad) << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\n"
                        "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n0 banana 1 0\n";
  for (const std::string& args : {bad + " --out " + path("out.pcd"), manifest + " --out " + path("out.txt"),
                                  manifest + " --out " + path("out.ply") + " --encoding compressed"}) {
    const std::string log = path("convert.log");
    const int status = std::system((cutpoint + " convert " + args + " >" + log + " 2>&1").c_str());
    std::ifstream in(log);
    const std::string output{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2) << args << ": " << output;
    EXPECT_EQ(output.rfind("error: ", 0), 0u) << output;
  }
  EXPECT_FALSE(fs::exists(path("out.pcd")));
  EXPECT_FALSE(fs::exists(path("out.ply")));
  for (const auto& entry : fs::directory_iterator(dir_))
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
}
