// Loaders: every format of docs/format.md "Inputs", and every bad input it names gives a clear
// InputError naming the file, never a crash.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <utility>

#include "cutpoint/io/cloud_io.h"
#include "cutpoint/io/cloud_writer.h"
#include "cutpoint/io/errors.h"

using namespace cutpoint;
namespace fs = std::filesystem;

namespace {

class LoaderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("cutpoint_loaders_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& bytes) {
    const std::string p = (dir_ / name).string();
    std::ofstream(p, std::ios::binary) << bytes;
    return p;
  }
  // Expects loadCapture to throw an InputError that names the file and says `fragment`.
  void expectError(const std::string& file, const std::string& fragment) {
    try {
      loadCapture(file);
      ADD_FAILURE() << file << " loaded but should not";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), file);
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  }
  fs::path dir_;
};

std::string pcdHeader(const std::string& fields, const std::string& size, const std::string& type, int w, int h,
                      const std::string& data, long long points = -1) {
  std::ostringstream s;
  s << "# .PCD v0.7\nVERSION 0.7\nFIELDS " << fields << "\nSIZE " << size << "\nTYPE " << type << "\nCOUNT";
  std::istringstream f(fields);
  for (std::string x; f >> x;) s << " 1";
  s << "\nWIDTH " << w << "\nHEIGHT " << h << "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS "
    << (points < 0 ? static_cast<long long>(w) * h : points) << "\nDATA " << data << "\n";
  return s.str();
}

template <class T>
void put(std::string& s, T v) {
  s.append(reinterpret_cast<const char*>(&v), sizeof(T));
}

}  // namespace

TEST_F(LoaderTest, PcdAsciiPackedFloatRgb) {
  std::uint32_t bits = 0x00C81E19;  // (200, 30, 25)
  float packed;
  std::memcpy(&packed, &bits, 4);
  std::ostringstream body;
  body.precision(10);
  body << "0.1 0.2 0.5 " << packed << "\n-0.1 0 0.6 " << packed << "\n";
  const auto f = write("a.pcd", pcdHeader("x y z rgb", "4 4 4 4", "F F F F", 2, 1, "ascii") + body.str());
  const Cloud c = loadCapture(f).cloud;
  ASSERT_EQ(c.size(), 2u);
  EXPECT_FLOAT_EQ(c.points[0].y(), 0.2f);
  EXPECT_EQ(c.colors[1], (Rgb{200, 30, 25}));
}

TEST_F(LoaderTest, PcdBinaryOrganizedWithNaNAndUintRgbaAndExtraFields) {
  std::string body;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int i = 0; i < 6; ++i) {
    const bool missing = i == 2;
    put<float>(body, missing ? nan : 0.01f * static_cast<float>(i));
    put<float>(body, missing ? nan : 0.f);
    put<float>(body, missing ? nan : 0.5f);
    put<float>(body, 0.f);                      // normal_x, ignored
    put<std::uint32_t>(body, 0xFF0A141Eu + i);  // rgba: alpha in the top byte
    put<std::uint32_t>(body, 7);                // label
  }
  const auto f =
      write("b.pcd", pcdHeader("x y z normal_x rgba label", "4 4 4 4 4 4", "F F F F U U", 3, 2, "binary") + body);
  const Cloud c = loadCapture(f).cloud;
  EXPECT_EQ(c.width, 3);
  EXPECT_EQ(c.height, 2);
  EXPECT_TRUE(c.organized());
  EXPECT_FALSE(c.points[2].allFinite());
  EXPECT_EQ(c.countFinite(), 5u);
  EXPECT_EQ(c.finite_count, 5u);  // the loader's count, the voxel build's size hint
  EXPECT_EQ(c.colors[1], (Rgb{10, 20, 31}));
  ASSERT_EQ(c.labels.size(), 6u);
  EXPECT_EQ(c.labels[4], 7);
}

TEST_F(LoaderTest, PcdSeparateRgbFields) {
  std::string body;
  put<float>(body, 0.f);
  put<float>(body, 0.f);
  put<float>(body, 1.f);
  body += std::string{char(1), char(2), char(3)};
  const auto f = write("c.pcd", pcdHeader("x y z r g b", "4 4 4 1 1 1", "F F F U U U", 1, 1, "binary") + body);
  EXPECT_EQ(loadCapture(f).cloud.colors[0], (Rgb{1, 2, 3}));
}

TEST_F(LoaderTest, PcdBinaryCompressedRoundTrip) {
  Cloud c;
  c.width = 4;
  c.height = 3;
  for (int i = 0; i < 12; ++i) {
    c.points.emplace_back(0.01f * static_cast<float>(i), -0.02f * static_cast<float>(i),
                          0.4f + 0.001f * static_cast<float>(i));
    c.colors.push_back({static_cast<std::uint8_t>(i * 20), 5, 250});
  }
  c.points[5] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  const std::string f = (dir_ / "d.pcd").string();
  writePcd(c, f, CloudFormat::PcdCompressed);
  const Cloud back = loadCapture(f).cloud;
  ASSERT_EQ(back.size(), 12u);
  EXPECT_EQ(back.height, 3);
  EXPECT_FALSE(back.points[5].allFinite());
  EXPECT_FLOAT_EQ(back.points[7].z(), c.points[7].z());
  EXPECT_EQ(back.colors[11], c.colors[11]);
}

TEST_F(LoaderTest, PlyAsciiAndBinaryWithDoubles) {
  const auto a = write("a.ply",
                       "ply\nformat ascii 1.0\ncomment hi\nelement vertex 2\nproperty float x\nproperty float y\n"
                       "property float z\nproperty float nx\nproperty uchar red\nproperty uchar green\n"
                       "property uchar blue\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n"
                       "0.1 0.2 0.3 0 10 20 30\n0.4 0.5 0.6 0 40 50 60\n");
  const Cloud ca = loadCapture(a).cloud;
  ASSERT_EQ(ca.size(), 2u);
  EXPECT_FLOAT_EQ(ca.points[1].x(), 0.4f);
  EXPECT_EQ(ca.colors[1], (Rgb{40, 50, 60}));

  std::string b =
      "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty double x\nproperty double y\n"
      "property double z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
  for (int i = 0; i < 2; ++i) {
    put<double>(b, 0.25 * i);
    put<double>(b, -0.5);
    put<double>(b, 1.0);
    b += std::string{char(9), char(8), char(7)};
  }
  const Cloud cb = loadCapture(write("b.ply", b)).cloud;
  ASSERT_EQ(cb.size(), 2u);
  EXPECT_EQ(cb.finite_count, 2u);
  EXPECT_FLOAT_EQ(cb.points[1].x(), 0.25f);
  EXPECT_EQ(cb.colors[0], (Rgb{9, 8, 7}));
}

TEST_F(LoaderTest, RgbdPairAndManifest) {
  cv::Mat color(2, 3, CV_8UC3, cv::Scalar(10, 20, 30));  // BGR
  cv::Mat depth(2, 3, CV_16UC1, cv::Scalar(500));
  depth.at<std::uint16_t>(1, 2) = 0;  // no return
  cv::imwrite((dir_ / "color.png").string(), color);
  cv::imwrite((dir_ / "depth.png").string(), depth);
  write("intr.json", R"({"width": 3, "height": 2, "fx": 100, "fy": 100, "cx": 1, "cy": 0.5, "depth_scale": 0.001})");
  const auto m = write("x.rgbd.json",
                       R"({"color": "color.png", "depth": "depth.png", "intrinsics": "intr.json", "up": [-1, 0, 0]})");
  const Capture cap = loadCapture(m);
  EXPECT_EQ(cap.cloud.width, 3);
  EXPECT_EQ(cap.cloud.height, 2);
  ASSERT_TRUE(cap.up.has_value());
  EXPECT_FLOAT_EQ(cap.up->x(), -1.f);
  EXPECT_FLOAT_EQ(cap.cloud.points[0].z(), 0.5f);
  EXPECT_NEAR(cap.cloud.points[0].x(), (0 - 1) * 0.5 / 100, 1e-7);
  EXPECT_FALSE(cap.cloud.points[5].allFinite());
  EXPECT_EQ(cap.cloud.finite_count, 5u);
  EXPECT_EQ(cap.cloud.colors[0], (Rgb{30, 20, 10}));
  EXPECT_EQ(captureStem(m), "x");
}

TEST_F(LoaderTest, BadInputsGiveClearErrors) {
  const std::string body(3 * 16, '\0');
  expectError((dir_ / "missing.pcd").string(), "no such file");
  expectError(write("magic.pcd", "hello world\n"), "not a PCD file");
  expectError(write("magic.ply", "plx\nformat ascii 1.0\n"), "not a PLY file");
  // Truncated binary data.
  expectError(write("trunc.pcd", pcdHeader("x y z rgb", "4 4 4 4", "F F F F", 3, 1, "binary") + body.substr(0, 20)),
              "truncated");
  // A header that lies about the point count.
  expectError(write("lie.pcd", pcdHeader("x y z rgb", "4 4 4 4", "F F F F", 3, 1, "binary", 5) + body), "POINTS");
  expectError(write("lie2.pcd", pcdHeader("x y z rgb", "4 4 4 4", "F F F F", 1000000, 1, "binary") + body),
              "truncated");
  expectError(write("lie.ply",
                    "ply\nformat binary_little_endian 1.0\nelement vertex 1000\nproperty float x\n"
                    "property float y\nproperty float z\nproperty uchar red\nproperty uchar green\n"
                    "property uchar blue\nend_header\n" +
                        std::string(30, '\0')),
              "truncated");
  expectError(write("ascii_short.pcd", pcdHeader("x y z rgb", "4 4 4 4", "F F F F", 3, 1, "ascii") + "0 0 1 0\n"),
              "truncated");
  // No colour.
  expectError(write("nocolour.pcd", pcdHeader("x y z", "4 4 4", "F F F", 1, 1, "ascii") + "0 0 1\n"), "no colour");
  expectError(write("nocolour.ply",
                    "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                    "property float z\nend_header\n0 0 1\n"),
              "no colour");
  // All NaN, and infinite coordinates.
  expectError(
      write("nan.pcd", pcdHeader("x y z rgb", "4 4 4 4", "F F F F", 2, 1, "ascii") + "nan nan nan 0\nnan nan nan 0\n"),
      "zero valid points");
  expectError(write("inf.pcd", pcdHeader("x y z rgb", "4 4 4 4", "F F F F", 1, 1, "ascii") + "inf 0 1 0\n"),
              "infinite");
  // Absurd sizes and unsupported encodings.
  expectError(write("huge.pcd", pcdHeader("x y z rgb", "4 4 4 4", "F F F F", 2000000000, 2, "binary")), "absurd");
  expectError(write("enc.pcd", pcdHeader("x y z rgb", "4 4 4 4", "F F F F", 1, 1, "lzma") + body), "encoding");
  expectError(write("be.ply", "ply\nformat binary_big_endian 1.0\nelement vertex 1\nend_header\n"), "not supported");
  // RGB-D: a manifest whose files are missing, or whose depth is 8-bit.
  expectError(write("m.rgbd.json", R"({"color": "nope.png", "depth": "nope.png", "intrinsics": "nope.json"})"), "nope");
  expectError(write("notjson.rgbd.json", "{not json"), "not valid JSON");
  EXPECT_THROW(loadIntrinsics(write("i.json", R"({"width": 3, "height": 2, "fx": -1, "fy": 1, "cx": 0, "cy": 0})")),
               InputError);
  cv::imwrite((dir_ / "c8.png").string(), cv::Mat(2, 2, CV_8UC3, cv::Scalar(1, 2, 3)));
  write("i2.json", R"({"width": 2, "height": 2, "fx": 1, "fy": 1, "cx": 0, "cy": 0})");
  try {
    loadRgbd((dir_ / "c8.png").string(), (dir_ / "c8.png").string(), loadIntrinsics((dir_ / "i2.json").string()));
    ADD_FAILURE() << "8-bit colour accepted as depth";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("16-bit"), std::string::npos) << e.what();
  }
  // Absurd intrinsics reproject depth to infinity: the error names them.
  cv::imwrite((dir_ / "d16.png").string(), cv::Mat(2, 2, CV_16UC1, cv::Scalar(700)));
  const std::string tiny_fx =
      write("tiny_fx.json", R"({"width": 2, "height": 2, "fx": 1e-300, "fy": 1, "cx": 0, "cy": 0})");
  try {
    loadRgbd((dir_ / "c8.png").string(), (dir_ / "d16.png").string(), loadIntrinsics(tiny_fx), tiny_fx);
    ADD_FAILURE() << "infinite coordinates accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("infinite"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("tiny_fx.json"), std::string::npos) << e.what();
  }
}

TEST_F(LoaderTest, ListsCapturesInAFolderSorted) {
  write("b.pcd", "x");
  write("a.ply", "x");
  write("c.rgbd.json", "x");
  write("notes.txt", "x");
  write("d.gt.json", "x");
  const auto files = listCaptures(dir_.string());
  ASSERT_EQ(files.size(), 3u);
  EXPECT_EQ(fs::path(files[0]).filename(), "a.ply");
  EXPECT_EQ(fs::path(files[2]).filename(), "c.rgbd.json");
  EXPECT_THROW(listCaptures((dir_ / "nope").string()), InputError);
}

// Collects loader warnings for the lifetime of the object.
struct CapturedWarnings {
  std::vector<std::string> messages;
  LoadWarningHandler previous;
  CapturedWarnings() {
    previous = setLoadWarningHandler(
        [this](const std::string& file, const std::string& message) { messages.push_back(file + ": " + message); });
  }
  ~CapturedWarnings() { setLoadWarningHandler(previous); }
};

const char* kPlyXyzRgbAscii =
    "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
    "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";  // 10 lines

TEST_F(LoaderTest, AsciiValueThatIsNotANumberNamesTheLine) {
  // pcdHeader() writes 11 header lines: the second row is line 13.
  const std::string header = pcdHeader("x y z rgb", "4 4 4 4", "F F F U", 2, 1, "ascii");
  expectError(write("banana.pcd", header + "0 0 1 255\n0 banana 1 255\n"), "line 13: value 2 'banana' of field 'y'");
  expectError(write("trailing.pcd", header + "0 0 1 255\n0 0.5x 1 255\n"), "line 13: value 2 '0.5x'");
  expectError(write("colour.pcd", header + "0 0 1 red\n0 0 1 255\n"), "line 12: colour 'red'");
  expectError(write("banana.ply", std::string(kPlyXyzRgbAscii) + "0 0 1 1 2 3\n0 0 banana 1 2 3\n"),
              "line 12: value 3 'banana' of property 'z' is not a number");
}

TEST_F(LoaderTest, AsciiRowWithTheWrongCountNamesTheLine) {
  const std::string header = pcdHeader("x y z rgb", "4 4 4 4", "F F F U", 2, 1, "ascii");
  expectError(write("short.pcd", header + "0 0 1 255\n0 0 1\n"), "line 13: 3 values, but the header's fields need 4");
  expectError(write("long.pcd", header + "0 0 1 255 7\n0 0 1 255\n"),
              "line 12: 5 values, but the header's fields need 4");
  expectError(write("extra_row.pcd", header + "0 0 1 255\n0 0 1 255\n0 0 1 255\n"), "line 14: more data rows");
  expectError(write("short.ply", std::string(kPlyXyzRgbAscii) + "0.0 0.0 1.0 1 2\n0 0 1 1 2 3\n"),
              "line 11: vertex 0 has 5 values, but the header's properties need 6");
  expectError(write("long.ply", std::string(kPlyXyzRgbAscii) + "0 0 1 1 2 3\n0 0 1 1 2 3 4\n"),
              "line 12: vertex 1 has 7 values");
}

TEST_F(LoaderTest, FloatColorsFollowOneScalePerFile) {
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
      "property float red\nproperty float green\nproperty float blue\nend_header\n";
  // 0..255 in floats: the 1 is one level of green, not full green.
  const Cloud c255 = loadCapture(write("f255.ply", ply + "0 0 1 200 1 30\n0 0 1 0.5 0 1\n")).cloud;
  EXPECT_EQ(c255.colors[0], (Rgb{200, 1, 30}));
  EXPECT_EQ(c255.colors[1], (Rgb{1, 0, 1}));
  const Cloud c1 = loadCapture(write("f1.ply", ply + "0 0 1 1 0.5 0\n0 0 1 0.8 0.1 0.05\n")).cloud;
  EXPECT_EQ(c1.colors[0], (Rgb{255, 128, 0}));
  EXPECT_EQ(c1.colors[1], (Rgb{204, 26, 13}));

  // PCD float r g b, ascii and binary, on either scale.
  const std::string h = pcdHeader("x y z r g b", "4 4 4 4 4 4", "F F F F F F", 2, 1, "ascii");
  EXPECT_EQ(loadCapture(write("f1.pcd", h + "0 0 1 1 0.5 0\n0 0 1 0 0 0.2\n")).cloud.colors[0], (Rgb{255, 128, 0}));
  EXPECT_EQ(loadCapture(write("f255.pcd", h + "0 0 1 200 1 30\n0 0 1 0 0 0.2\n")).cloud.colors[0], (Rgb{200, 1, 30}));
  std::string body;
  for (const float v : {0.f, 0.f, 1.f, 0.2f, 0.4f, 1.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f}) put<float>(body, v);
  const Cloud b =
      loadCapture(write("fb.pcd", pcdHeader("x y z r g b", "4 4 4 4 4 4", "F F F F F F", 2, 1, "binary") + body)).cloud;
  EXPECT_EQ(b.colors[0], (Rgb{51, 102, 255}));
}

TEST_F(LoaderTest, PackedRgbOfTypeFloatHoldingIntegerTextIsReadAsTheIntegerWithAWarning) {
  const std::string h = pcdHeader("x y z rgb", "4 4 4 4", "F F F F", 2, 1, "ascii");
  CapturedWarnings warnings;
  const std::string f = write("int_rgb.pcd", h + "0 0 1 4278190080\n0 0 1 4294901760\n");
  const Cloud c = loadCapture(f).cloud;
  EXPECT_EQ(c.colors[0], (Rgb{0, 0, 0}));
  EXPECT_EQ(c.colors[1], (Rgb{255, 0, 0}));
  ASSERT_EQ(warnings.messages.size(), 1u);
  EXPECT_NE(warnings.messages[0].find(f), std::string::npos);
  EXPECT_NE(warnings.messages[0].find("integer text ('4278190080')"), std::string::npos) << warnings.messages[0];
  // Float text in the same field is the float whose bits are the colour: no warning.
  warnings.messages.clear();
  std::uint32_t bits = 0x00C8011E;
  float packed;
  std::memcpy(&packed, &bits, 4);
  std::ostringstream row;
  row.precision(9);
  row << "0 0 1 " << packed << "\n0 0 1 0\n";
  EXPECT_EQ(loadCapture(write("float_rgb.pcd", h + row.str())).cloud.colors[0], (Rgb{200, 1, 30}));
  EXPECT_TRUE(warnings.messages.empty());
  expectError(write("too_big.pcd", h + "0 0 1 4294967296\n0 0 1 0\n"), "is not a packed 32-bit integer");
}

TEST_F(LoaderTest, BinaryBodyLongerThanTheHeaderSaysIsAnError) {
  std::string body;
  for (int i = 0; i < 2; ++i) {
    for (const float v : {0.f, 0.f, 1.f}) put<float>(body, v);
    put<std::uint32_t>(body, 0x00FF0000u);
  }
  const std::string pcd = pcdHeader("x y z rgb", "4 4 4 4", "F F F U", 2, 1, "binary") + body;
  expectError(write("long.pcd", pcd + "\n\n\n\n"),
              "the binary body is 36 bytes but the header declares 2 points of 16 bytes (32 bytes)");
  // PCL's binary writer extends its files with zero bytes: those are not data.
  EXPECT_EQ(loadCapture(write("pcl_padded.pcd", pcd + std::string(4000, '\0'))).cloud.size(), 2u);
  // What pcl_pcd2ply writes from an ascii PCD: four colour bytes per vertex
  // under a header of three uchar properties.
  std::string ply =
      "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
      "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
  expectError(write("pcl_pcd2ply.ply", ply + body), "the binary body is 32 bytes but the header declares 30");
}

TEST_F(LoaderTest, Open3dPinholeIntrinsicsAndDepthScaleHint) {
  const Intrinsics k = loadIntrinsics(write(
      "o3d.json", R"({"width": 640, "height": 480, "intrinsic_matrix": [615.2, 0, 0, 0, 615.4, 0, 320.5, 240.1, 1]})"));
  EXPECT_EQ(k.width, 640);
  EXPECT_DOUBLE_EQ(k.fx, 615.2);
  EXPECT_DOUBLE_EQ(k.fy, 615.4);
  EXPECT_DOUBLE_EQ(k.cx, 320.5);
  EXPECT_DOUBLE_EQ(k.cy, 240.1);
  EXPECT_DOUBLE_EQ(k.depth_scale, 0.001);
  auto expectIntrinsicsError = [&](const std::string& name, const std::string& text, const std::string& fragment) {
    const std::string file = write(name, text);
    try {
      loadIntrinsics(file);
      ADD_FAILURE() << name << " loaded";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), file);
      EXPECT_NE(e.problem().find(fragment), std::string::npos) << e.problem();
    }
  };
  expectIntrinsicsError("rowmajor.json",
                        R"({"width": 640, "height": 480, "intrinsic_matrix": [615, 0, 320, 0, 615, 240, 0, 0, 1]})",
                        "looks row-major");
  expectIntrinsicsError("eight.json", R"({"width": 640, "height": 480, "intrinsic_matrix": [1, 0, 0, 0, 1, 0, 0, 0]})",
                        "must be 9 numbers");
  expectIntrinsicsError("scale.json",
                        R"({"width": 3, "height": 2, "fx": 1, "fy": 1, "cx": 0, "cy": 0, "depth_scale": 1000})",
                        "metres per depth unit: did you mean 0.001?");
}

// The files in tests/fuzz/regressions/ that a loader must reject before it
// allocates what the header claims or converts what does not fit; the fuzz
// replay tests check only that they do not crash, these check the reason.
TEST(LoaderFuzzRegressions, RejectedWithTheReasonBeforeAllocating) {
  const std::string dir = std::string(CUTPOINT_SOURCE_DIR) + "/tests/fuzz/regressions/";
  const std::pair<const char*, const char*> cases[] = {
      {"pcd/compressed-block-claims-4GB.pcd", "more than LZF can"},
      {"pcd/ascii-rows-too-short-for-their-values.pcd", "more than 8 bytes of text can hold"},
      {"pcd/double-coordinate-beyond-float.pcd", "out-of-range coordinates"},
      {"pcd/binary-data-starting-with-COLUMNS.pcd", "no colour"},  // PCL crashed on it
      {"ply/ascii-claims-200M-vertices.ply", "truncated"},
      {"ply/double-coordinate-beyond-float.ply", "out-of-range coordinates"},
      {"ply/binary-element-of-26M-entries-before-the-vertices.ply", "truncated in element 'nothing'"},  // was a hang
      {"pcd/ascii-value-not-a-number.pcd", "line 12: value 2 'banana' of field 'y' is not a number"},
      {"pcd/ascii-row-one-value-short.pcd", "line 13: 3 values, but the header's fields need 4"},
      {"pcd/binary-body-longer-than-its-header.pcd", "the binary body is"},
      {"ply/ascii-value-not-a-number.ply", "line 11: value 1 'banana' of property 'x' is not a number"},
      {"ply/ascii-row-one-value-long.ply", "line 12: vertex 1 has 7 values"},
      {"ply/pcl_pcd2ply-from-an-ascii-pcd.ply", "the binary body is 132 bytes but the header declares 129"},
      {"intrinsics/depth-scale-in-units-per-metre.json", "did you mean 0.001?"},
      {"intrinsics/open3d-row-major.json", "looks row-major"},
  };
  for (const auto& [name, reason] : cases) {
    const std::string file = dir + name;
    try {
      if (std::string(name).rfind("intrinsics/", 0) == 0)
        loadIntrinsics(file);
      else
        loadCapture(file);
      ADD_FAILURE() << file << " loaded";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), file);
      EXPECT_NE(e.problem().find(reason), std::string::npos) << file << ": " << e.problem();
    }
  }
}

TEST(LoaderFuzzRegressions, OddButValidPlyFilesLoad) {
  const std::string dir = std::string(CUTPOINT_SOURCE_DIR) + "/tests/fuzz/regressions/ply/";
  // A NaN or out-of-range label becomes 0 / 65535 instead of an undefined cast.
  const Cloud labelled = loadPly(dir + "label-nan.ply");
  ASSERT_EQ(labelled.labels.size(), 2u);
  EXPECT_EQ(labelled.labels[0], 0);
  EXPECT_EQ(labelled.labels[1], 65535);
  // 2^28 elements with no properties before the vertices: nothing to skip.
  EXPECT_EQ(loadPly(dir + "empty-element-with-huge-count.ply").size(), 1u);
  // Float colours on 0..255: one rule per file keeps the 1 a 1.
  EXPECT_EQ(loadPly(dir + "float-colour-on-0-255.ply").colors[0], (Rgb{200, 1, 30}));
}

TEST(LoaderFuzzRegressions, OddButValidPcdFilesLoad) {
  const std::string dir = std::string(CUTPOINT_SOURCE_DIR) + "/tests/fuzz/regressions/pcd/";
  EXPECT_EQ(loadPcd(dir + "float-rgb-fields-on-0-1.pcd").colors[0], (Rgb{255, 128, 0}));
  CapturedWarnings warnings;
  EXPECT_EQ(loadPcd(dir + "rgb-type-F-holding-integer-text.pcd").colors[1], (Rgb{255, 0, 0}));
  EXPECT_EQ(warnings.messages.size(), 1u);
  const Intrinsics k =
      loadIntrinsics(std::string(CUTPOINT_SOURCE_DIR) + "/tests/fuzz/regressions/intrinsics/open3d-pinhole.json");
  EXPECT_DOUBLE_EQ(k.cx, 639.2);
}

// Binary bodies are read a buffer of whole points at a time (256 kB): every
// point of a body several buffers long, with a point size that does not
// divide the buffer, lands where it belongs; the float colours' scale is
// decided over the whole file (the one 0..255 value is in the last buffer);
// the finite count and an infinity are seen in any buffer.
TEST_F(LoaderTest, BinaryBodiesOfSeveralReadBuffersLoadEveryPoint) {
  constexpr int n = 40001;  // 18-byte PCD points: 14563 to a buffer
  auto coordinate = [](int i, int axis) { return 0.001f * static_cast<float>(i) + static_cast<float>(axis); };
  auto color = [](int i) { return Rgb{static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(i >> 8), 7}; };
  auto pcdBody = [&](float last_z) {
    std::string body;
    for (int i = 0; i < n; ++i) {
      const bool missing = i % 1000 == 999;  // NaN points spread over every buffer
      for (int axis = 0; axis < 3; ++axis) {
        const float nan = std::numeric_limits<float>::quiet_NaN();
        put<float>(body, missing ? nan : (i == n - 1 && axis == 2 ? last_z : coordinate(i, axis)));
      }
      const Rgb c = color(i);
      put<std::uint32_t>(body, (std::uint32_t{c[0]} << 16) | (std::uint32_t{c[1]} << 8) | c[2]);
      put<std::uint16_t>(body, static_cast<std::uint16_t>(i % 65536));
    }
    return pcdHeader("x y z rgb label", "4 4 4 4 2", "F F F U U", n, 1, "binary") + body;
  };
  const Cloud pcd = loadCapture(write("long.pcd", pcdBody(coordinate(n - 1, 2)))).cloud;
  ASSERT_EQ(pcd.size(), static_cast<std::size_t>(n));
  EXPECT_EQ(pcd.finite_count, static_cast<std::size_t>(n - n / 1000));
  for (int i = 0; i < n; ++i) {
    ASSERT_EQ(pcd.colors[i], color(i)) << "point " << i;
    ASSERT_EQ(pcd.labels[i], i % 65536) << "point " << i;
    if (i % 1000 == 999) {
      ASSERT_TRUE(pcd.points[i].array().isNaN().all()) << "point " << i;
    } else {
      ASSERT_EQ(pcd.points[i], Eigen::Vector3f(coordinate(i, 0), coordinate(i, 1), coordinate(i, 2))) << "point " << i;
    }
  }
  expectError(write("inf.pcd", pcdBody(std::numeric_limits<float>::infinity())), "contains infinite");

  // PLY, float colours, 22 bytes a vertex: 0..1 but for the last vertex's 255.
  std::string ply = "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(n) +
                    "\nproperty float x\nproperty float y\nproperty float z\nproperty float red\nproperty float green\n"
                    "property ushort blue\nend_header\n";
  for (int i = 0; i < n; ++i) {
    for (int axis = 0; axis < 3; ++axis) put<float>(ply, coordinate(i, axis));
    put<float>(ply, i == n - 1 ? 255.f : 1.f);
    put<float>(ply, 0.f);
    put<std::uint16_t>(ply, 9);
  }
  const Cloud p = loadCapture(write("long.ply", ply)).cloud;
  ASSERT_EQ(p.size(), static_cast<std::size_t>(n));
  EXPECT_EQ(p.finite_count, static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    ASSERT_EQ(p.points[i], Eigen::Vector3f(coordinate(i, 0), coordinate(i, 1), coordinate(i, 2))) << "vertex " << i;
    ASSERT_EQ(p.colors[i], (Rgb{static_cast<std::uint8_t>(i == n - 1 ? 255 : 1), 0, 9})) << "vertex " << i;
  }
}
