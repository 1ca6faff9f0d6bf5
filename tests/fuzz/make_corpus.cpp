// Writes the seed corpus of every fuzz target from valid files made by the
// project's own writers: make_fuzz_corpus OUT  ->  OUT/pcd, OUT/ply,
// OUT/intrinsics, OUT/labels, OUT/config, OUT/detect, OUT/image. A few hand-written
// files add the field layouts docs/format.md "Clouds" allows that our writer never produces.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <vector>

#include "cutpoint/io/cloud_writer.h"
#include "cutpoint/io/image_file.h"
#include "cutpoint/labels/annotation.h"
#include "cutpoint/pipeline/config.h"
#include "synthetic_shapes.h"

using namespace cutpoint;
namespace fs = std::filesystem;

namespace {

// A small truss: fruit, peduncle, stem, as the detector's tests build it.
Cloud truss(float spacing) {
  using namespace cutpoint::testing;
  Cloud c;
  addSphere(c, {0.f, 0.f, 0.45f}, 0.02f, kRed, spacing);
  addTube(c, {0.f, -0.02f, 0.45f}, {0.f, -0.045f, 0.45f}, 0.0022f, kGreen, spacing);
  addTube(c, {0.008f, -0.045f, 0.45f}, {0.008f, -0.12f, 0.45f}, 0.006f, kGreen, spacing);
  addTube(c, {0.f, -0.045f, 0.45f}, {0.004f, -0.045f, 0.45f}, 0.0022f, kGreen, spacing);
  c.width = static_cast<int>(c.points.size());
  return c;
}

Cloud tiny(bool organized, bool labels) {
  Cloud c;
  c.width = organized ? 3 : 6;
  c.height = organized ? 2 : 1;
  for (int i = 0; i < 6; ++i) {
    c.points.emplace_back(0.01f * static_cast<float>(i), -0.02f * static_cast<float>(i),
                          0.4f + 0.001f * static_cast<float>(i));
    c.colors.push_back({static_cast<std::uint8_t>(40 * i), 100, static_cast<std::uint8_t>(200 - 30 * i)});
    if (labels) c.labels.push_back(static_cast<std::uint16_t>(i % 3));
  }
  if (organized) c.points[4] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  return c;
}

void writeText(const fs::path& file, const std::string& text) { std::ofstream(file, std::ios::binary) << text; }

void pcdSeeds(const fs::path& dir) {
  const CloudFormat formats[] = {CloudFormat::PcdAscii, CloudFormat::PcdBinary, CloudFormat::PcdCompressed};
  for (const CloudFormat f : formats) {
    const std::string name = cloudFormatName(f);
    writePcd(tiny(false, false), (dir / (name + "-plain.pcd")).string(), f);
    writePcd(tiny(true, true), (dir / (name + "-organized-labels.pcd")).string(), f);
    writePcd(truss(0.004f), (dir / (name + "-truss.pcd")).string(), f);
  }
  // Layouts only other tools write: separate r g b, rgba as uint32, doubles.
  writeText(
      dir / "ascii-rgb-fields.pcd",
      "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z r g b\nSIZE 4 4 4 1 1 1\nTYPE F F F U U U\nCOUNT 1 1 1 1 1 1\n"
      "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n0 0 0.4 200 30 20\n0.01 0 0.4 60 140 50\n");
  writeText(dir / "ascii-rgba-double.pcd",
            "VERSION 0.7\nFIELDS x y z rgba label\nSIZE 8 8 8 4 4\nTYPE F F F U U\nCOUNT 1 1 1 1 1\n"
            "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n0 0 0.4 4294901760 1\n0.01 0 0.4 4278255360 2\n");
  // Float r g b on a 0..1 scale, as MATLAB's and Open3D's users write them.
  writeText(dir / "ascii-float-rgb-fields.pcd",
            "VERSION 0.7\nFIELDS x y z r g b\nSIZE 4 4 4 4 4 4\nTYPE F F F F F F\nCOUNT 1 1 1 1 1 1\n"
            "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n0 0 0.4 1 0.5 0\n0.01 0 0.4 0.2 0.6 0.1\n");
}

void plySeeds(const fs::path& dir) {
  for (const bool binary : {false, true}) {
    const std::string name = binary ? "binary" : "ascii";
    writePly(tiny(false, false), (dir / (name + "-plain.ply")).string(), binary);
    writePly(tiny(false, true), (dir / (name + "-labels.ply")).string(), binary);
    writePly(truss(0.004f), (dir / (name + "-truss.ply")).string(), binary);
  }
  writeText(dir / "ascii-extra-element.ply",
            "ply\nformat ascii 1.0\ncomment from a mesh tool\nelement vertex 3\nproperty float x\nproperty float y\n"
            "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nproperty float nx\n"
            "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
            "0 0 0.4 200 30 20 1\n0.01 0 0.4 60 140 50 0\n0 0.01 0.4 1 2 3 0\n3 0 1 2\n");
}

// Binary little-endian values appended to `bytes`.
template <typename T>
void put(std::string& bytes, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  bytes.append(b, sizeof(T));
}

// Double coordinates, as photogrammetry and survey tools write them.
void doubleSeeds(const fs::path& pcd_dir, const fs::path& ply_dir) {
  const Cloud c = tiny(false, true);
  std::string ply =
      "ply\nformat binary_little_endian 1.0\nelement vertex 6\nproperty double x\nproperty double y\n"
      "property double z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nproperty ushort label\n"
      "end_header\n";
  std::string pcd =
      "VERSION 0.7\nFIELDS x y z rgb label\nSIZE 8 8 8 4 2\nTYPE F F F U U\nCOUNT 1 1 1 1 1\nWIDTH 6\n"
      "HEIGHT 1\nPOINTS 6\nDATA binary\n";
  std::string ascii =
      "ply\nformat ascii 1.0\nelement vertex 6\nproperty double x\nproperty double y\n"
      "property double z\nproperty float red\nproperty float green\nproperty float blue\nend_header\n";
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    for (int k = 0; k < 3; ++k) put<double>(ply, c.points[i][k]), put<double>(pcd, c.points[i][k]);
    for (const std::uint8_t v : c.colors[i]) put<std::uint8_t>(ply, v);
    put<std::uint16_t>(ply, c.labels[i]);
    put<std::uint32_t>(pcd, (c.colors[i][0] << 16) | (c.colors[i][1] << 8) | c.colors[i][2]);
    put<std::uint16_t>(pcd, c.labels[i]);
    ascii += std::to_string(c.points[i].x()) + " " + std::to_string(c.points[i].y()) + " " +
             std::to_string(c.points[i].z()) + " 0.8 0.1 0.05\n";
  }
  writeText(ply_dir / "binary-double.ply", ply);
  writeText(ply_dir / "ascii-double-float-colour.ply", ascii);
  writeText(pcd_dir / "binary-double.pcd", pcd);
}

void intrinsicsSeeds(const fs::path& dir) {
  Intrinsics k;
  k.width = 640, k.height = 480, k.fx = 615.2, k.fy = 615.4, k.cx = 320.5, k.cy = 240.1;
  writeIntrinsics(k, (dir / "d435.json").string());
  k.width = 1280, k.height = 720, k.fx = 605.0, k.fy = 604.8, k.cx = 639.2, k.cy = 366.9, k.depth_scale = 0.0001;
  writeIntrinsics(k, (dir / "azure.json").string());
  // Open3D's PinholeCameraIntrinsic (column-major K, no depth_scale).
  writeText(dir / "open3d-pinhole.json",
            R"({"width": 640, "height": 480, "intrinsic_matrix": [615.2, 0, 0, 0, 615.4, 0, 320.5, 240.1, 1]})");
}

void labelsSeeds(const fs::path& dir) {
  CaptureLabels labels;
  labels.capture = "scene_000.pcd";
  labels.point_count = 307200;
  labels.up = Eigen::Vector3d(0, -1, 0);
  writeText(dir / "empty.labels.json", labelsToJsonText(labels));
  LabelledTarget t;
  t.fruit_top = LabelPoint{Eigen::Vector3d(0.01, -0.02, 0.45), 1200};
  t.centerline = {LabelPoint{Eigen::Vector3d(0.01, -0.021, 0.45), 1210},
                  LabelPoint{Eigen::Vector3d(0.011, -0.035, 0.449), -1},
                  LabelPoint{Eigen::Vector3d(0.012, -0.045, 0.448), 1500}};
  t.widths = {WidthMeasurement{LabelPoint{Eigen::Vector3d(0.009, -0.03, 0.45), 1300},
                               LabelPoint{Eigen::Vector3d(0.0135, -0.03, 0.45), 1301}}};
  t.cutting_point = LabelPoint{Eigen::Vector3d(0.0105, -0.031, 0.45), -1};
  t.note = "leaning calyx";
  labels.targets = {t, LabelledTarget{}};
  labels.color_samples = {{12, SampleClass::Tomato}, {13, SampleClass::Tomato}, {900, SampleClass::Background}};
  writeText(dir / "full.labels.json", labelsToJsonText(labels));
}

void configSeeds(const fs::path& dir) {
  DetectorConfig c;
  writeText(dir / "defaults.json", configToJsonText(c));
  c.sparse_voxel_size = 0.01f, c.dense_voxel_size = 0.0025f, c.occlusion_bridge_depth = 0.009f;
  c.search_horizontal = false, c.end_effector_angle_deg = 30.f, c.up = Eigen::Vector3f(-1, 0, 0);
  writeText(dir / "tuned.json", configToJsonText(c));
  writeText(dir / "partial.json", R"({"dense_voxel_size": 0.004, "seed": 7, "svm_file": "svm.yml"})");
}

// The fuzz_detect encoding (see fuzz_detect.cpp) of a cloud near z = 0.4 m.
void writeDetectInput(const fs::path& file, const Cloud& c, std::uint8_t knobs) {
  std::string bytes = {static_cast<char>(knobs), 0, 100, 4};  // up (0, -1, 0), seed 1
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    const Eigen::Vector3f p = c.points[i] - Eigen::Vector3f(0, 0, 0.4f);
    for (int k = 0; k < 3; ++k) {
      const auto q = static_cast<std::int16_t>(std::lround(p[k] / 0.00025f));
      char two[2];
      std::memcpy(two, &q, 2);
      bytes.append(two, 2);
    }
    for (const std::uint8_t v : c.colors[i]) bytes.push_back(static_cast<char>(v));
  }
  writeText(file, bytes);
}

void detectSeeds(const fs::path& dir) {
  writeDetectInput(dir / "truss.bin", truss(0.0015f), 0x05);  // 12 mm / 3 mm
  writeDetectInput(dir / "truss-vertical-only.bin", truss(0.0015f), 0x25);
}

}  // namespace

// Small images of every type a capture holds; the JPEG comes from OpenCV, as
// a camera tool would write it.
void imageSeeds(const fs::path& dir) {
  for (const int type : {CV_8UC1, CV_8UC3, CV_8UC4, CV_16UC1}) {
    cv::Mat m(6, 9, type);
    cv::randu(m, 0, type == CV_16UC1 ? 4000 : 256);
    writeText(dir / ("t" + std::to_string(type) + ".png"), encodePng(m, "seed"));
  }
  cv::Mat color(16, 16, CV_8UC3);
  cv::randu(color, 0, 256);
  std::vector<std::uint8_t> jpeg;
  if (!cv::imencode(".jpg", color, jpeg)) throw std::runtime_error("JPEG encoding failed");
  writeText(dir / "colour.jpg", std::string(jpeg.begin(), jpeg.end()));
}

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR\n", argv[0]);
    return 2;
  }
  const fs::path out = argv[1];
  const std::pair<const char*, void (*)(const fs::path&)> targets[] = {
      {"pcd", pcdSeeds},       {"ply", plySeeds},       {"intrinsics", intrinsicsSeeds},
      {"labels", labelsSeeds}, {"config", configSeeds}, {"detect", detectSeeds},
      {"image", imageSeeds}};
  try {
    for (const auto& [name, write] : targets) {
      fs::remove_all(out / name);  // no stale seeds from an older generator
      fs::create_directories(out / name);
      write(out / name);
    }
    doubleSeeds(out / "pcd", out / "ply");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_fuzz_corpus: %s\n", e.what());
    return 1;
  }
  std::printf("seed corpus written to %s\n", out.c_str());
  return 0;
}
