// bench_detect: per-stage timings of the detector on real-size captures, and
// PCL's VoxelGrid + RegionGrowingRGB on the same clouds for the ratio.
//   bench_detect [--capture FILE[@UP]]... [benchmark flags]
// Defaults: the bundled data/ sample's first capture and, when present, the
// real frame ../shared/real/20230628_p5 (up -1,0,0). Single-threaded.
#include <benchmark/benchmark.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/region_growing_rgb.h>

#include <filesystem>
#include <iostream>

#include "cutpoint/io/assets.h"
#include "cutpoint/io/cloud_io.h"
#include "cutpoint/pipeline/detector.h"
#include "cutpoint/pipeline/expansion.h"

namespace fs = std::filesystem;
using namespace cutpoint;

namespace {

struct BenchCapture {
  std::string name;
  std::shared_ptr<const Cloud> cloud;
  Eigen::Vector3f up;
};

std::vector<BenchCapture>& captures() {
  static std::vector<BenchCapture> list;
  return list;
}

const Detector& detector() {
  static const Detector d = Detector::fromConfig(DetectorConfig{});
  return d;
}

pcl::PointCloud<pcl::PointXYZRGB>::Ptr toPcl(const Cloud& c) {
  auto out = std::make_shared<pcl::PointCloud<pcl::PointXYZRGB>>();
  out->reserve(c.size());
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!c.points[i].allFinite()) continue;
    pcl::PointXYZRGB p;
    p.x = c.points[i].x();
    p.y = c.points[i].y();
    p.z = c.points[i].z();
    p.r = c.colors[i][0];
    p.g = c.colors[i][1];
    p.b = c.colors[i][2];
    out->push_back(p);
  }
  return out;
}

void setCounters(benchmark::State& state, const Cloud& c) {
  state.counters["points"] = static_cast<double>(c.countFinite());
}

void BM_DetectTotal(benchmark::State& state, const BenchCapture* cap) {
  StageTimings sum;
  for (auto _ : state) {
    Trace t = detector().run(cap->cloud, cap->up);
    benchmark::DoNotOptimize(t.targets.data());
    sum.voxelize += t.timings.voxelize;
    sum.classify += t.timings.classify;
    sum.cluster += t.timings.cluster;
    sum.expand += t.timings.expand;
    sum.graph += t.timings.graph;
    sum.paths += t.timings.paths;
    sum.select += t.timings.select;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["voxelize_ms"] = sum.voxelize / n;
  state.counters["classify_ms"] = sum.classify / n;
  state.counters["cluster_ms"] = sum.cluster / n;
  state.counters["expand_ms"] = sum.expand / n;
  state.counters["graph_ms"] = sum.graph / n;
  state.counters["paths_ms"] = sum.paths / n;
  state.counters["select_ms"] = sum.select / n;
  setCounters(state, *cap->cloud);
}

// Our equivalent of PCL's pair: sparse voxelization + SVM labels + region growing.
void BM_OursVoxelizeAndCluster(benchmark::State& state, const BenchCapture* cap) {
  const DetectorConfig& c = detector().config();
  for (auto _ : state) {
    const VoxelGrid g = VoxelGrid::build(*cap->cloud, c.sparse_voxel_size, c.min_points_per_sparse_voxel);
    const auto labels = classifyVoxels(g, detector().colour());
    auto clusters =
        growTomatoClusters(*cap->cloud, g, labels, detector().colour(), cap->up, c.min_cluster_voxels, nullptr);
    benchmark::DoNotOptimize(clusters.data());
  }
  setCounters(state, *cap->cloud);
}

void BM_OursSparseVoxelize(benchmark::State& state, const BenchCapture* cap) {
  const DetectorConfig& c = detector().config();
  for (auto _ : state) {
    VoxelGrid g = VoxelGrid::build(*cap->cloud, c.sparse_voxel_size, c.min_points_per_sparse_voxel);
    benchmark::DoNotOptimize(g.size());
  }
  setCounters(state, *cap->cloud);
}

void BM_PclVoxelGrid(benchmark::State& state, const BenchCapture* cap) {
  const auto cloud = toPcl(*cap->cloud);
  const float s = detector().config().sparse_voxel_size;
  for (auto _ : state) {
    pcl::PointCloud<pcl::PointXYZRGB> out;
    pcl::VoxelGrid<pcl::PointXYZRGB> grid;
    grid.setInputCloud(cloud);
    grid.setLeafSize(s, s, s);
    grid.filter(out);
    benchmark::DoNotOptimize(out.size());
  }
  setCounters(state, *cap->cloud);
}

// RegionGrowingRGB on the VoxelGrid output (the fair pairing: both cluster
// voxel-sized elements) and, separately, on the full cloud.
void runRegionGrowing(benchmark::State& state, const BenchCapture* cap, bool downsample) {
  auto cloud = toPcl(*cap->cloud);
  const float s = detector().config().sparse_voxel_size;
  for (auto _ : state) {
    pcl::PointCloud<pcl::PointXYZRGB>::Ptr input = cloud;
    if (downsample) {
      input = std::make_shared<pcl::PointCloud<pcl::PointXYZRGB>>();
      pcl::VoxelGrid<pcl::PointXYZRGB> grid;
      grid.setInputCloud(cloud);
      grid.setLeafSize(s, s, s);
      grid.filter(*input);
    }
    auto tree = std::make_shared<pcl::search::KdTree<pcl::PointXYZRGB>>();
    pcl::RegionGrowingRGB<pcl::PointXYZRGB> rg;
    rg.setInputCloud(input);
    rg.setSearchMethod(tree);
    rg.setDistanceThreshold(downsample ? 1.5f * s : 0.01f);
    rg.setPointColorThreshold(6);
    rg.setRegionColorThreshold(5);
    rg.setMinClusterSize(downsample ? 3 : 100);
    std::vector<pcl::PointIndices> clusters;
    rg.extract(clusters);
    benchmark::DoNotOptimize(clusters.data());
  }
  setCounters(state, *cap->cloud);
}

void BM_PclVoxelGridPlusRegionGrowingRGB(benchmark::State& state, const BenchCapture* cap) {
  runRegionGrowing(state, cap, true);
}
void BM_PclRegionGrowingRGBFullCloud(benchmark::State& state, const BenchCapture* cap) {
  runRegionGrowing(state, cap, false);
}

std::string defaultSample() {
  const fs::path data = fs::path(CUTPOINT_SOURCE_DIR) / "data";
  std::error_code ec;
  if (!fs::is_directory(data, ec)) return "";
  const auto files = listCaptures(data.string());
  return files.empty() ? "" : files.front();
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> specs;
  std::vector<char*> rest{argv[0]};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--capture" && i + 1 < argc)
      specs.push_back(argv[++i]);
    else
      rest.push_back(argv[i]);
  }
  if (specs.empty()) {
    if (auto s = defaultSample(); !s.empty()) specs.push_back(s);
    const fs::path real =
        fs::path(CUTPOINT_SOURCE_DIR) / ".." / "shared" / "real" / "20230628_p5" / "capture.rgbd.json";
    std::error_code ec;
    if (fs::exists(real, ec))
      specs.push_back(real.string() + "@-1,0,0");
    else
      std::cerr << "note: " << real << " absent, benchmarking without a real frame\n";
  }
  try {
    for (const auto& spec : specs) {
      const auto at = spec.find('@');
      const std::string file = spec.substr(0, at);
      Capture cap = loadCapture(file);
      Eigen::Vector3f up = cap.up.value_or(Eigen::Vector3f(0, -1, 0));
      if (at != std::string::npos) {
        std::stringstream ss(spec.substr(at + 1));
        char c;
        ss >> up.x() >> c >> up.y() >> c >> up.z();
        up.normalize();
      }
      const std::string name =
          captureStem(file) + "_" + std::to_string(cap.cloud.width) + "x" + std::to_string(cap.cloud.height);
      captures().push_back({name, std::make_shared<const Cloud>(std::move(cap.cloud)), up});
    }
    detector();  // load the default stats and SVM before timing
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  for (const auto& cap : captures()) {
    const BenchCapture* p = &cap;
    benchmark::RegisterBenchmark(("DetectTotal/" + cap.name).c_str(), BM_DetectTotal, p)->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("OursSparseVoxelize/" + cap.name).c_str(), BM_OursSparseVoxelize, p)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("OursVoxelizeAndCluster/" + cap.name).c_str(), BM_OursVoxelizeAndCluster, p)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("PclVoxelGrid/" + cap.name).c_str(), BM_PclVoxelGrid, p)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("PclVoxelGridPlusRegionGrowingRGB/" + cap.name).c_str(),
                                 BM_PclVoxelGridPlusRegionGrowingRGB, p)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("PclRegionGrowingRGBFullCloud/" + cap.name).c_str(), BM_PclRegionGrowingRGBFullCloud,
                                 p)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(1);
  }
  int n = static_cast<int>(rest.size());
  benchmark::Initialize(&n, rest.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
