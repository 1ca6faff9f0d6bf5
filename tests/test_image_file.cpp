// Our PNG/JPEG codec (libpng and libjpeg directly) against OpenCV's: the
// images other tools write read back as OpenCV reads them, ours read back in
// OpenCV, and broken files are InputErrors naming the file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "cli_run.h"
#include "cutpoint/io/errors.h"
#include "cutpoint/io/image_file.h"
#include "scratch_dir.h"

using namespace cutpoint;
namespace fs = std::filesystem;

namespace {

const fs::path kData = fs::path(CUTPOINT_SOURCE_DIR) / "data";
const fs::path kReal = fs::path(CUTPOINT_SHARED_DIR) / "real";

bool same(const cv::Mat& a, const cv::Mat& b) {
  return a.type() == b.type() && a.size() == b.size() && cv::norm(a, b, cv::NORM_INF) == 0;
}

// Every channel/depth combination a capture, a label image or a picture uses.
std::vector<cv::Mat> sampleImages() {
  cv::RNG rng(7);
  std::vector<cv::Mat> out;
  for (int type : {CV_8UC1, CV_8UC3, CV_8UC4, CV_16UC1}) {
    cv::Mat m(37, 53, type);  // odd sizes: rows are not padded to a multiple
    rng.fill(m, cv::RNG::UNIFORM, 0, type == CV_16UC1 ? 65536 : 256);
    out.push_back(m);
  }
  return out;
}

std::string expectInputError(const std::string& file) {
  try {
    readImageFile(file, ImageRead::Unchanged);
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), file);
    return e.problem();
  }
  ADD_FAILURE() << file << " was read without an error";
  return "";
}

}  // namespace

TEST(ImageFile, PngsOpenCvWroteReadBackAsOpenCvReadsThem) {
  const fs::path dir = cutpoint::testing::freshDir("opencv_png");
  for (const cv::Mat& m : sampleImages()) {
    const std::string file = (dir / ("t" + std::to_string(m.type()) + ".png")).string();
    ASSERT_TRUE(cv::imwrite(file, m));
    EXPECT_TRUE(same(readImageFile(file, ImageRead::Unchanged), m)) << file;
    EXPECT_TRUE(same(readImageFile(file, ImageRead::Color), cv::imread(file, cv::IMREAD_COLOR))) << file;
  }
}

TEST(ImageFile, BundledAndRealCapturesDecodeAsOpenCvDecodesThem) {
  std::vector<fs::path> files = {kData / "scene_001.color.png", kData / "scene_001.depth.png",
                                 kData / "scene_001.label.png"};
  if (fs::is_directory(kReal))
    for (const char* name : {"color.png", "depth.png", "label.png"}) files.push_back(kReal / "20230315_p2" / name);
  for (const fs::path& f : files) {
    ASSERT_TRUE(fs::is_regular_file(f)) << f;
    EXPECT_TRUE(same(readImageFile(f.string(), ImageRead::Unchanged), cv::imread(f.string(), cv::IMREAD_UNCHANGED)))
        << f;
    EXPECT_TRUE(same(readImageFile(f.string(), ImageRead::Color), cv::imread(f.string(), cv::IMREAD_COLOR))) << f;
  }
}

TEST(ImageFile, JpegsDecodeAsOpenCvDecodesThem) {
  const fs::path dir = cutpoint::testing::freshDir("jpeg");
  for (const cv::Mat& m : sampleImages()) {
    if (m.depth() != CV_8U || m.channels() == 4) continue;  // JPEG holds 8-bit grey or colour
    const std::string file = (dir / ("t" + std::to_string(m.type()) + ".jpg")).string();
    ASSERT_TRUE(cv::imwrite(file, m));
    EXPECT_TRUE(same(readImageFile(file, ImageRead::Unchanged), cv::imread(file, cv::IMREAD_UNCHANGED))) << file;
    EXPECT_TRUE(same(readImageFile(file, ImageRead::Color), cv::imread(file, cv::IMREAD_COLOR))) << file;
  }
}

TEST(ImageFile, OurPngsReadBackInOpenCv) {
  const fs::path dir = cutpoint::testing::freshDir("ours");
  for (const cv::Mat& m : sampleImages()) {
    const std::string file = (dir / ("t" + std::to_string(m.type()) + ".png")).string();
    std::ofstream(file, std::ios::binary) << encodePng(m, file);
    EXPECT_TRUE(same(cv::imread(file, cv::IMREAD_UNCHANGED), m)) << file;
  }
  EXPECT_THROW(encodePng(cv::Mat(2, 2, CV_32FC1), "float.png"), InputError);
  EXPECT_THROW(encodePng(cv::Mat(), "empty.png"), InputError);
}

TEST(ImageFile, BrokenFilesAreInputErrorsNamingTheFile) {
  const fs::path dir = cutpoint::testing::freshDir("broken");
  const std::string png = cutpoint::testing::slurp(kData / "scene_001.color.png");
  cv::Mat color(256, 256, CV_8UC3);  // noise: half the file ends inside the scan, after the headers
  cv::RNG(3).fill(color, cv::RNG::UNIFORM, 0, 256);
  std::vector<std::uint8_t> jpeg_bytes;
  ASSERT_TRUE(cv::imencode(".jpg", color, jpeg_bytes));
  const std::string jpeg(jpeg_bytes.begin(), jpeg_bytes.end());
  std::string bad_crc = png;
  bad_crc[bad_crc.size() / 2] ^= 0x5a;  // inside the image data: its CRC fails

  const struct {
    const char* name;
    std::string bytes;
    const char* problem;
  } cases[] = {
      {"half.png", png.substr(0, png.size() / 2), "truncated"},
      {"header_only.png", png.substr(0, 20), "truncated"},
      {"crc.png", bad_crc, "not a readable PNG"},
      {"half.jpg", jpeg.substr(0, jpeg.size() / 2), "truncated"},
      {"text.png", "hello, not an image\n", "not a PNG or JPEG image"},
      {"empty.png", "", "empty"},
  };
  for (const auto& c : cases) {
    const std::string file = (dir / c.name).string();
    std::ofstream(file, std::ios::binary) << c.bytes;
    const std::string problem = expectInputError(file);
    EXPECT_NE(problem.find(c.problem), std::string::npos) << c.name << ": " << problem;
  }
  EXPECT_NE(expectInputError((dir / "missing.png").string()).find("cannot open"), std::string::npos);
}
