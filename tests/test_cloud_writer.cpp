// Writers (core/io/cloud_writer.h) against the loaders (core/io/cloud_io.h): every
// format round-trips points, colours, NaN layout and labels.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "cutpoint/io/cloud_io.h"
#include "cutpoint/io/cloud_writer.h"
#include "cutpoint/io/errors.h"
#include "scratch_dir.h"

namespace fs = std::filesystem;
using namespace cutpoint;

namespace {

using cutpoint::testing::freshDir;

Intrinsics smallIntrinsics() {
  Intrinsics k;
  k.width = 9;
  k.height = 6;
  k.fx = 8.5;
  k.fy = 8.25;
  k.cx = 4.0;
  k.cy = 2.5;
  k.depth_scale = 0.001;
  return k;
}

// An organized cloud whose points lie on their pixel rays with depths that
// are whole millimetres (so the RGB-D pair can hold them exactly), a few NaN
// holes, distinct colours and labels.
Cloud organizedCloud(bool labels) {
  const Intrinsics k = smallIntrinsics();
  Cloud c;
  c.width = k.width;
  c.height = k.height;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const int i = v * k.width + u;
      const bool hole = (i % 7 == 3) || (u == 0 && v == 0);
      const double z = 0.3 + 0.001 * ((i * 37) % 900);
      c.points.push_back(hole ? Eigen::Vector3f(nan, nan, nan)
                              : Eigen::Vector3f(float((u - k.cx) / k.fx * z), float((v - k.cy) / k.fy * z), float(z)));
      c.colors.push_back({std::uint8_t((i * 29) % 256), std::uint8_t((i * 53 + 7) % 256), std::uint8_t(255 - i % 256)});
      if (labels) c.labels.push_back(std::uint16_t(i % 7));
    }
  }
  return c;
}

std::vector<std::size_t> finiteIndices(const Cloud& c) {
  std::vector<std::size_t> idx;
  for (std::size_t i = 0; i < c.size(); ++i)
    if (isFinitePoint(c.points[i])) idx.push_back(i);
  return idx;
}

void expectSamePoint(const Eigen::Vector3f& a, const Eigen::Vector3f& b, float tol) {
  ASSERT_EQ(isFinitePoint(a), isFinitePoint(b));
  if (!isFinitePoint(a)) return;
  EXPECT_NEAR(a.x(), b.x(), tol);
  EXPECT_NEAR(a.y(), b.y(), tol);
  EXPECT_NEAR(a.z(), b.z(), tol);
}

void expectOrganizedRoundTrip(const Cloud& in, const Cloud& out, float tol) {
  ASSERT_EQ(out.width, in.width);
  ASSERT_EQ(out.height, in.height);
  ASSERT_EQ(out.size(), in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    expectSamePoint(in.points[i], out.points[i], tol);
    EXPECT_EQ(in.colors[i], out.colors[i]) << "point " << i;
  }
}

void expectCompactRoundTrip(const Cloud& in, const Cloud& out, float tol, bool labels) {
  const auto idx = finiteIndices(in);
  ASSERT_EQ(out.size(), idx.size());
  ASSERT_EQ(out.countFinite(), idx.size());
  if (labels) {
    ASSERT_EQ(out.labels.size(), idx.size());
  }
  for (std::size_t j = 0; j < idx.size(); ++j) {
    expectSamePoint(in.points[idx[j]], out.points[j], tol);
    EXPECT_EQ(in.colors[idx[j]], out.colors[j]);
    if (labels) {
      EXPECT_EQ(in.labels[idx[j]], out.labels[j]);
    }
  }
}

// Only the files we asked for: no temporary file is left behind.
void expectOnlyFiles(const fs::path& dir, std::set<std::string> expected) {
  std::set<std::string> found;
  for (const auto& e : fs::directory_iterator(dir)) found.insert(e.path().filename().string());
  EXPECT_EQ(found, expected);
}

}  // namespace

TEST(CloudWriter, PcdOrganizedWithNanAndLabelsRoundTripsInEveryEncoding) {
  const Cloud in = organizedCloud(true);
  for (CloudFormat f : {CloudFormat::PcdAscii, CloudFormat::PcdBinary, CloudFormat::PcdCompressed}) {
    SCOPED_TRACE(cloudFormatName(f));
    const fs::path dir = freshDir("pcd_" + cloudFormatName(f));
    const std::string file = (dir / "c.pcd").string();
    writePcd(in, file, f);
    const Cloud out = loadPcd(file);
    // ascii keeps 8 significant digits; binary is exact.
    expectOrganizedRoundTrip(in, out, f == CloudFormat::PcdAscii ? 1e-7f : 0.f);
    ASSERT_EQ(out.labels.size(), in.labels.size());
    EXPECT_EQ(out.labels, in.labels);
    expectOnlyFiles(dir, {"c.pcd"});
  }
}

TEST(CloudWriter, PcdUnorganizedDropsNanAndKeepsOrder) {
  const Cloud in = organizedCloud(true);
  PcdWriteOptions options;
  options.keep_organized = false;
  for (CloudFormat f : {CloudFormat::PcdAscii, CloudFormat::PcdBinary, CloudFormat::PcdCompressed}) {
    SCOPED_TRACE(cloudFormatName(f));
    const std::string file = (freshDir("pcdu_" + cloudFormatName(f)) / "c.pcd").string();
    writePcd(in, file, f, options);
    const Cloud out = loadPcd(file);
    EXPECT_EQ(out.height, 1);
    expectCompactRoundTrip(in, out, f == CloudFormat::PcdAscii ? 1e-7f : 0.f, true);
  }
}

TEST(CloudWriter, PcdWithoutLabelsHasNoLabelField) {
  const Cloud in = organizedCloud(false);
  const fs::path dir = freshDir("pcd_nolabel");
  writePcd(in, (dir / "c.pcd").string(), CloudFormat::PcdBinary);
  const Cloud out = loadPcd((dir / "c.pcd").string());
  EXPECT_TRUE(out.labels.empty());
  expectOrganizedRoundTrip(in, out, 0.f);
  std::ifstream text(dir / "c.pcd");
  std::string line;
  std::getline(text, line);
  while (line.rfind("FIELDS", 0) != 0 && std::getline(text, line)) {
  }
  EXPECT_EQ(line, "FIELDS x y z rgb");
}

TEST(CloudWriter, PlyAsciiAndBinaryRoundTripExactly) {
  const Cloud in = organizedCloud(true);
  for (bool binary : {false, true}) {
    SCOPED_TRACE(binary ? "binary" : "ascii");
    const fs::path dir = freshDir(binary ? "ply_bin" : "ply_ascii");
    const std::string file = (dir / "c.ply").string();
    writePly(in, file, binary);
    const Cloud out = loadPly(file);
    expectCompactRoundTrip(in, out, 0.f, true);  // %.9g is exact for floats
    expectOnlyFiles(dir, {"c.ply"});
  }
}

TEST(CloudWriter, RgbdPairRoundTripsThroughItsManifest) {
  const Cloud in = organizedCloud(true);
  const fs::path dir = freshDir("rgbd");
  RgbdWriteOptions options;
  options.intrinsics = smallIntrinsics();
  options.up = Eigen::Vector3f(0.1f, -0.99f, 0.05f).normalized();
  const RgbdFiles files = writeRgbd(in, (dir / "cap.rgbd.json").string(), options);
  expectOnlyFiles(dir, {"cap.rgbd.json", "cap.color.png", "cap.depth.png", "cap.intrinsics.json", "cap.label.png"});

  const Capture cap = loadCapture(files.manifest);
  // Depth is whole millimetres; x, y are reprojected through the intrinsics.
  expectOrganizedRoundTrip(in, cap.cloud, 2e-6f);
  ASSERT_TRUE(cap.up.has_value());
  EXPECT_NEAR((*cap.up - *options.up).norm(), 0.f, 1e-6f);

  const cv::Mat label = cv::imread(files.label, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(label.type(), CV_8UC1);
  for (int v = 0; v < label.rows; ++v)
    for (int u = 0; u < label.cols; ++u) EXPECT_EQ(label.at<std::uint8_t>(v, u), in.labels[v * label.cols + u]);
  const cv::Mat depth = cv::imread(files.depth, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(depth.type(), CV_16UC1);
  EXPECT_EQ(depth.at<std::uint16_t>(0, 0), 0) << "a NaN point is depth 0";
}

TEST(CloudWriter, RgbdNeedsAnOrganizedCloudOfTheIntrinsicsSize) {
  Cloud in = organizedCloud(false);
  const fs::path dir = freshDir("rgbd_bad");
  RgbdWriteOptions options;
  options.intrinsics = smallIntrinsics();
  options.intrinsics.width = 10;
  EXPECT_THROW(writeRgbd(in, (dir / "x.rgbd.json").string(), options), InputError);
  in.height = 1;
  in.width = int(in.size());
  options.intrinsics = smallIntrinsics();
  EXPECT_THROW(writeRgbd(in, (dir / "x.rgbd.json").string(), options), InputError);
  expectOnlyFiles(dir, {});
}

TEST(CloudWriter, InconsistentCloudOrMissingFolderFailsWithoutWritingAnything) {
  Cloud in = organizedCloud(true);
  in.colors.pop_back();
  const fs::path dir = freshDir("bad");
  for (CloudFormat f : {CloudFormat::PcdAscii, CloudFormat::PcdBinary, CloudFormat::PcdCompressed,
                        CloudFormat::PlyAscii, CloudFormat::PlyBinary}) {
    try {
      writeCloud(in, (dir / "c.out").string(), f);
      ADD_FAILURE() << cloudFormatName(f) << " accepted a cloud with fewer colours than points";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), (dir / "c.out").string());
    }
  }
  expectOnlyFiles(dir, {});
  const Cloud good = organizedCloud(false);
  for (CloudFormat f : {CloudFormat::PcdAscii, CloudFormat::PcdBinary, CloudFormat::PlyBinary})
    EXPECT_THROW(writeCloud(good, (dir / "no_such_folder" / "c.pcd").string(), f), InputError);
  expectOnlyFiles(dir, {});
}

TEST(CloudWriter, RewritingReplacesTheWholeFile) {
  const fs::path dir = freshDir("rewrite");
  const std::string file = (dir / "c.pcd").string();
  writePcd(organizedCloud(true), file, CloudFormat::PcdAscii);
  const auto big = fs::file_size(file);
  Cloud one;
  one.points = {Eigen::Vector3f(0.1f, 0.2f, 0.3f)};
  one.colors = {{1, 2, 3}};
  one.width = 1;
  writePcd(one, file, CloudFormat::PcdAscii);
  EXPECT_LT(fs::file_size(file), big);
  const Cloud out = loadPcd(file);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out.colors[0], (Rgb{1, 2, 3}));
  expectOnlyFiles(dir, {"c.pcd"});
}

TEST(CloudWriter, FormatNamesParseAndUnknownOnesAreInputErrors) {
  for (CloudFormat f : {CloudFormat::PcdAscii, CloudFormat::PcdBinary, CloudFormat::PcdCompressed,
                        CloudFormat::PlyAscii, CloudFormat::PlyBinary, CloudFormat::Rgbd})
    EXPECT_EQ(parseCloudFormat(cloudFormatName(f)), f);
  EXPECT_EQ(cloudFormatExtension(CloudFormat::Rgbd), ".rgbd.json");
  EXPECT_EQ(cloudFormatExtension(CloudFormat::PcdCompressed), ".pcd");
  EXPECT_THROW(parseCloudFormat("pcd"), InputError);
  EXPECT_THROW(parseCloudFormat(""), InputError);
}
