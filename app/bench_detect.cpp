// bench_detect: the detector over whole sets of captures, beside PCL.
//   bench_detect [--set DIR]... [--repeat N] [--no-process] [--config FILE]
//     Each set (default: the table1 and fullrange presets, generated into
//     build/bench_sets/ when absent, and ../shared/real/ when present): per
//     stage median, p95 and max over the captures (each the median of N warm
//     runs, in-process); our voxel grids beside PCL's VoxelGrid on the same
//     cloud; our first steps beside PCL's (two VoxelGrid passes + Euclidean
//     clustering); and fresh processes: `cutpoint detect CAPTURE` (CPU time
//     and its cold timings_ms.total) beside a PCL program doing the first
//     steps (`bench_detect --pcl-first-steps CAPTURE`), each run N times
//     (`--process-runs N`, default 3; 0 as --no-process) and the median of a
//     capture's runs taken, so one descheduling does not stand for a
//     capture's cold time. One core.
//     --config FILE: every run (and the `cutpoint detect` processes) with that
//     detector config instead of the default.
//   bench_detect --capture FILE[@UP]... [benchmark flags]
//     Google Benchmark per capture, as before.
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/region_growing_rgb.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "cli_common.h"
#include "cutpoint/io/assets.h"
#include "cutpoint/io/cloud_io.h"
#include "cutpoint/io/errors.h"
#include "cutpoint/pipeline/detector.h"
#include "cutpoint/pipeline/expansion.h"
#include "cutpoint/synth/synth.h"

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

// The config every benchmark runs with (--config FILE, else the default),
// read before the first detector() call.
DetectorConfig& benchConfig() {
  static DetectorConfig config;
  return config;
}
std::string& benchConfigFile() {  // passed on to `cutpoint detect` in the process rows
  static std::string file;
  return file;
}

const Detector& detector() {
  static const Detector d = Detector::fromConfig(benchConfig());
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
    const auto labels = classifyVoxels(g, detector().color());
    auto clusters =
        growTomatoClusters(*cap->cloud, g, labels, detector().color(), cap->up, c.min_cluster_voxels, nullptr);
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

// ---------------------------------------------------------------- sets mode

// This thread's CPU time (ms): on a shared machine, wall time also counts
// other processes' turns on the core.
double cpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) / 1e6;
}

struct Stats {
  double median = 0, p95 = 0, max = 0;
};
Stats statsOf(std::vector<double> v) {
  Stats s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  auto at = [&](double q) {
    return v[std::min(v.size() - 1, static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size()))) - 1)];
  };
  s.median = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  s.p95 = at(0.95);
  s.max = v.back();
  return s;
}
double median(std::vector<double> v) { return statsOf(std::move(v)).median; }

// PCL's VoxelGrid as a user would call it: leaf size, optional z limit.
std::size_t pclVoxelGrid(const pcl::PointCloud<pcl::PointXYZRGB>::Ptr& cloud, float leaf, int min_points, float max_z,
                         pcl::PointCloud<pcl::PointXYZRGB>& out) {
  pcl::VoxelGrid<pcl::PointXYZRGB> grid;
  grid.setInputCloud(cloud);
  grid.setLeafSize(leaf, leaf, leaf);
  grid.setMinimumPointsNumberPerVoxel(static_cast<unsigned>(min_points));
  if (std::isfinite(max_z)) {
    grid.setFilterFieldName("z");
    grid.setFilterLimits(-std::numeric_limits<float>::max(), max_z);
  }
  grid.filter(out);
  return out.size();
}

// Whether PCL refused the grid: where its voxel index would overflow 32
// bits it warns and gives back the cloud itself. A grid of voxels that hold
// at least two points each has at most half as many points as the cloud,
// so with min_points >= 2 the sizes tell.
bool pclRefused(const pcl::PointCloud<pcl::PointXYZRGB>& cloud, int min_points,
                const pcl::PointCloud<pcl::PointXYZRGB>& out) {
  return min_points >= 2 && !cloud.empty() && out.size() == cloud.size();
}

// The paper's first steps in PCL: a sparse and a dense VoxelGrid within the
// range, and Euclidean clustering of the sparse voxels (neighbours within
// one and a half voxels, as our 26-neighbourhood).
// `refused`, when given, says whether PCL refused one of the two grids.
std::size_t pclFirstSteps(const pcl::PointCloud<pcl::PointXYZRGB>::Ptr& cloud, const DetectorConfig& c,
                          bool* refused = nullptr) {
  auto sparse = std::make_shared<pcl::PointCloud<pcl::PointXYZRGB>>();
  pcl::PointCloud<pcl::PointXYZRGB> dense;
  pclVoxelGrid(cloud, c.sparse_voxel_size, c.min_points_per_sparse_voxel, c.max_range, *sparse);
  pclVoxelGrid(cloud, c.dense_voxel_size, c.min_points_per_dense_voxel, c.max_range, dense);
  if (refused)
    *refused = pclRefused(*cloud, c.min_points_per_sparse_voxel, *sparse) ||
               pclRefused(*cloud, c.min_points_per_dense_voxel, dense);
  auto tree = std::make_shared<pcl::search::KdTree<pcl::PointXYZRGB>>();
  pcl::EuclideanClusterExtraction<pcl::PointXYZRGB> ec;
  ec.setClusterTolerance(1.5 * c.sparse_voxel_size);
  ec.setMinClusterSize(c.min_cluster_voxels);
  ec.setSearchMethod(tree);
  ec.setInputCloud(sparse);
  std::vector<pcl::PointIndices> clusters;
  ec.extract(clusters);
  return clusters.size() + dense.size();
}

// Runs `argv` as a fresh process with stdout captured; its CPU time (user +
// system, ms) and exit status.
struct ProcessRun {
  int status = -1;
  double cpu_ms = 0;
  std::string out;
};
ProcessRun runProcess(const std::vector<std::string>& argv) {
  ProcessRun r;
  int pipe_fd[2];
  if (pipe(pipe_fd) != 0) return r;
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(pipe_fd[1], 1);
    const int devnull = ::open("/dev/null", O_WRONLY);
    if (devnull >= 0) dup2(devnull, 2);
    close(pipe_fd[0]);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  close(pipe_fd[1]);
  char buf[65536];
  for (ssize_t n; (n = read(pipe_fd[0], buf, sizeof buf)) > 0;) r.out.append(buf, static_cast<std::size_t>(n));
  close(pipe_fd[0]);
  int status = 0;
  struct rusage usage {};
  if (wait4(pid, &status, 0, &usage) < 0) return r;
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.cpu_ms = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) * 1e3 +
             static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec) / 1e3;
  return r;
}

struct SetRows {
  std::vector<std::string> order;
  std::map<std::string, std::vector<double>> rows;
  void add(const std::string& name, double ms) {
    if (!rows.count(name)) order.push_back(name);
    rows[name].push_back(ms);
  }
};

void printSet(const std::string& title, const SetRows& r) {
  std::cout << "\n" << title << "\n";
  std::cout << std::left << std::setw(58) << "  ms per capture" << std::right << std::setw(9) << "median"
            << std::setw(9) << "p95" << std::setw(9) << "max"
            << "\n";
  for (const auto& name : r.order) {
    const Stats s = statsOf(r.rows.at(name));
    std::cout << "  " << std::left << std::setw(56) << name << std::right << std::fixed << std::setprecision(2)
              << std::setw(9) << s.median << std::setw(9) << s.p95 << std::setw(9) << s.max << "\n";
  }
  std::cout.flush();
}

struct SetCapture {
  std::string file;
  std::optional<Eigen::Vector3f> up;
};

// Generates a preset into `dir` unless a previous run completed it.
void ensurePreset(const std::string& preset, const fs::path& dir) {
  if (fs::exists(dir / ".complete")) return;
  std::cerr << "bench_detect: generating the " << preset << " preset into " << dir << " (once)\n";
  fs::create_directories(dir);
  synth::PlanRequest request;
  request.preset = preset;
  for (const synth::ScenePlan& plan : synth::planScenes(request))
    synth::writeScene(synth::generateScene(plan), plan, dir.string());
  std::FILE* f = std::fopen((dir / ".complete").c_str(), "w");
  if (f) std::fclose(f);
}

// The bytes of `file`, read through a 1 MB buffer: what "at disk speed"
// means for a loader (from the page cache or from disk, as for the load it
// stands beside).
std::size_t readBytes(const std::string& file) {
  std::FILE* f = std::fopen(file.c_str(), "rb");
  if (!f) return 0;
  std::vector<char> buffer(std::size_t(1) << 20);
  std::size_t total = 0;
  for (std::size_t n; (n = std::fread(buffer.data(), 1, buffer.size(), f)) > 0;) total += n;
  std::fclose(f);
  return total;
}

double wallMs() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Drops `file` from the page cache, so that the next read comes from the
// disk; false where the kernel kept some of it (dirty or locked pages, or a
// file system that ignores the advice): no "from disk" figure then.
bool evictFromPageCache(const std::string& file) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  ::fdatasync(fd);
  ::posix_fadvise(fd, 0, 0, POSIX_FADV_DONTNEED);
  struct stat st {};
  bool evicted = ::fstat(fd, &st) == 0 && st.st_size > 0;
  if (evicted) {
    void* map = ::mmap(nullptr, static_cast<std::size_t>(st.st_size), PROT_READ, MAP_SHARED, fd, 0);
    const long page = ::sysconf(_SC_PAGESIZE);
    std::vector<unsigned char> resident((static_cast<std::size_t>(st.st_size) + page - 1) / page);
    evicted = map != MAP_FAILED && ::mincore(map, static_cast<std::size_t>(st.st_size), resident.data()) == 0 &&
              std::none_of(resident.begin(), resident.end(), [](unsigned char r) { return r & 1; });
    if (map != MAP_FAILED) ::munmap(map, static_cast<std::size_t>(st.st_size));
  }
  ::close(fd);
  return evicted;
}

void benchSet(const std::string& name, const std::vector<SetCapture>& files, int repeat, int process_runs,
              const std::string& self) {
  const bool processes = process_runs > 0;
  const Detector& det = detector();
  const DetectorConfig& c = det.config();
  SetRows warm, grids, process, loading, from_disk;
  bool eviction_refused = false;
  std::map<std::string, int> refused_captures;  // captures where PCL refused a grid, by row
  std::vector<double> ours_dense_where_pcl_accepts;
  std::size_t points = 0;
  std::string size;
  for (const SetCapture& file : files) {
    Capture cap = loadCapture(file.file);
    const Eigen::Vector3f up = file.up.value_or(cap.up.value_or(Eigen::Vector3f(0, -1, 0))).normalized();
    const std::string this_size = std::to_string(cap.cloud.width) + "x" + std::to_string(cap.cloud.height);
    if (size.find(this_size) == std::string::npos) size += (size.empty() ? "" : ", ") + this_size;
    const auto cloud = std::make_shared<const Cloud>(std::move(cap.cloud));
    points += cloud->countFinite();
    const auto pcl_cloud = toPcl(*cloud);
    std::map<std::string, std::vector<double>> runs;
    std::map<std::string, int> refusals;  // runs where PCL refused a grid
    // Loading, the files in the page cache (read once above): a binary PCD
    // or PLY beside reading its bytes; an RGB-D pair is its PNGs decoded.
    const bool one_file = file.file.size() > 4 && (file.file.compare(file.file.size() - 4, 4, ".pcd") == 0 ||
                                                   file.file.compare(file.file.size() - 4, 4, ".ply") == 0);
    for (int r = 0; r < repeat; ++r) {
      double t0 = cpuMs();
      benchmark::DoNotOptimize(loadCapture(file.file).cloud.size());
      runs["ours: load the capture (loadCapture)"].push_back(cpuMs() - t0);
      if (!one_file) continue;
      t0 = cpuMs();
      benchmark::DoNotOptimize(readBytes(file.file));
      runs["reading the file's bytes, for reference"].push_back(cpuMs() - t0);
    }
    for (const char* k : {"ours: load the capture (loadCapture)", "reading the file's bytes, for reference"})
      if (!runs[k].empty()) loading.add(k, median(runs[k]));
    // The same from the disk: the file dropped from the page cache before
    // each load (wall-clock time: the load waits for the disk).
    for (int r = 0; one_file && !eviction_refused && r < repeat; ++r) {
      const char* ours = "ours: load the capture (loadCapture), from disk";
      const char* bytes = "reading the file's bytes, from disk, for reference";
      if (!evictFromPageCache(file.file)) {
        eviction_refused = true;
        break;
      }
      double t0 = wallMs();
      benchmark::DoNotOptimize(loadCapture(file.file).cloud.size());
      runs[ours].push_back(wallMs() - t0);
      if (!evictFromPageCache(file.file)) {
        eviction_refused = true;
        break;
      }
      t0 = wallMs();
      benchmark::DoNotOptimize(readBytes(file.file));
      runs[bytes].push_back(wallMs() - t0);
    }
    if (one_file && !eviction_refused)
      for (const char* k :
           {"ours: load the capture (loadCapture), from disk", "reading the file's bytes, from disk, for reference"})
        from_disk.add(k, median(runs[k]));
    det.run(cloud, up);  // warm-up
    const float inf = std::numeric_limits<float>::infinity();
    for (int r = 0; r < repeat; ++r) {
      double t0 = cpuMs();
      const Trace t = det.run(cloud, up);
      runs["total, this thread's CPU time"].push_back(cpuMs() - t0);
      const StageTimings& s = t.timings;
      runs["voxelize"].push_back(s.voxelize);
      runs["classify"].push_back(s.classify);
      runs["cluster"].push_back(s.cluster);
      runs["expand"].push_back(s.expand);
      runs["graph"].push_back(s.graph);
      runs["paths"].push_back(s.paths);
      runs["select"].push_back(s.select);
      runs["total"].push_back(s.total);
      pcl::PointCloud<pcl::PointXYZRGB> out;
      t0 = cpuMs();
      const VoxelGrid sparse =
          VoxelGrid::build(*cloud, c.sparse_voxel_size, c.min_points_per_sparse_voxel, nullptr, c.max_range);
      const auto labels = classifyVoxels(sparse, det.color());
      const auto clusters = growTomatoClusters(*cloud, sparse, labels, det.color(), up, c.min_cluster_voxels, nullptr);
      const VoxelGrid dense =
          VoxelGrid::build(*cloud, c.dense_voxel_size, c.min_points_per_dense_voxel, nullptr, c.max_range);
      runs["ours first steps (2 grids in range + colour clusters)"].push_back(cpuMs() - t0);
      t0 = cpuMs();
      bool refused = false;
      benchmark::DoNotOptimize(pclFirstSteps(pcl_cloud, c, &refused));
      // A refused grid costs PCL next to nothing: its time would flatter it.
      if (!refused) runs["PCL first steps (2 VoxelGrid in range + Euclidean)"].push_back(cpuMs() - t0);
      refusals["PCL first steps (2 VoxelGrid in range + Euclidean)"] += refused;
      t0 = cpuMs();
      const VoxelGrid whole_sparse = VoxelGrid::build(*cloud, c.sparse_voxel_size, c.min_points_per_sparse_voxel);
      runs["ours sparse grid, 12 mm, whole cloud"].push_back(cpuMs() - t0);
      t0 = cpuMs();
      pclVoxelGrid(pcl_cloud, c.sparse_voxel_size, c.min_points_per_sparse_voxel, inf, out);
      refused = pclRefused(*pcl_cloud, c.min_points_per_sparse_voxel, out);
      if (!refused) runs["PCL VoxelGrid, 12 mm, whole cloud"].push_back(cpuMs() - t0);
      refusals["PCL VoxelGrid, 12 mm, whole cloud"] += refused;
      t0 = cpuMs();
      const VoxelGrid whole_dense = VoxelGrid::build(*cloud, c.dense_voxel_size, c.min_points_per_dense_voxel);
      runs["ours dense grid, dense voxel, whole cloud"].push_back(cpuMs() - t0);
      t0 = cpuMs();
      pclVoxelGrid(pcl_cloud, c.dense_voxel_size, c.min_points_per_dense_voxel, inf, out);
      refused = pclRefused(*pcl_cloud, c.min_points_per_dense_voxel, out);
      if (!refused) runs["PCL VoxelGrid, dense voxel, whole cloud"].push_back(cpuMs() - t0);
      refusals["PCL VoxelGrid, dense voxel, whole cloud"] += refused;
      benchmark::DoNotOptimize(sparse.size() + dense.size() + clusters.size() + whole_sparse.size() +
                               whole_dense.size());
    }
    for (const char* k : {"voxelize", "classify", "cluster", "expand", "graph", "paths", "select", "total",
                          "total, this thread's CPU time"})
      warm.add(k, median(runs[k]));
    for (const char* k :
         {"ours first steps (2 grids in range + colour clusters)", "PCL first steps (2 VoxelGrid in range + Euclidean)",
          "ours sparse grid, 12 mm, whole cloud", "PCL VoxelGrid, 12 mm, whole cloud",
          "ours dense grid, dense voxel, whole cloud", "PCL VoxelGrid, dense voxel, whole cloud"}) {
      if (!runs[k].empty()) grids.add(k, median(runs[k]));
      if (refusals[k] > 0) refused_captures[k] += 1;
    }
    if (refusals["PCL VoxelGrid, dense voxel, whole cloud"] == 0)
      ours_dense_where_pcl_accepts.push_back(median(runs["ours dense grid, dense voxel, whole cloud"]));

    if (processes) {
      std::vector<std::string> detect{(fs::path(self).parent_path() / "cutpoint").string(), "detect", file.file};
      if (file.up) {
        std::ostringstream u;
        u << file.up->x() << "," << file.up->y() << "," << file.up->z();
        detect.push_back("--up");
        detect.push_back(u.str());
      }
      if (!benchConfigFile().empty()) {
        detect.push_back("--config");
        detect.push_back(benchConfigFile());
      }
      std::vector<double> cpu, cold, pcl_cpu;
      bool pcl_refused = false;
      for (int r = 0; r < process_runs; ++r) {
        const ProcessRun ours = runProcess(detect);
        if (ours.status == 0) {
          cpu.push_back(ours.cpu_ms);
          try {
            cold.push_back(nlohmann::json::parse(ours.out).at("timings_ms").at("total").get<double>());
          } catch (const std::exception&) {
          }
        } else {
          std::cerr << "bench_detect: " << detect[0] << " detect " << file.file << " exited " << ours.status << "\n";
        }
        const ProcessRun pcl = runProcess({self, "--pcl-first-steps", file.file});
        // The program says "refused" after its count where PCL refused a grid.
        if (pcl.status == 0 && pcl.out.find("refused") == std::string::npos)
          pcl_cpu.push_back(pcl.cpu_ms);
        else if (pcl.status == 0)
          pcl_refused = true;
      }
      if (!cpu.empty()) process.add("cutpoint detect CAPTURE: CPU (user + system)", median(cpu));
      if (!cold.empty()) {
        process.add("  its timings_ms.total (cold, fresh process)", median(cold));
        // Against the same capture's warm in-process total (the 1.5x).
        process.add("  cold / warm total, same capture (ratio, not ms)", median(cold) / median(runs["total"]));
      }
      const char* pcl_row = "PCL first steps program (load + 2 VoxelGrid + clusters): CPU";
      if (pcl_refused)
        refused_captures[pcl_row] += 1;
      else if (!pcl_cpu.empty())
        process.add(pcl_row, median(pcl_cpu));
    }
  }
  const std::string head = name + ": " + std::to_string(files.size()) + " capture(s) (" + size + "), " +
                           std::to_string(points / std::max<std::size_t>(1, files.size())) +
                           " points with depth on average";
  printSet(head + "; detection stages (the detector's wall-clock timings_ms), warm, in-process, median of " +
               std::to_string(repeat) + " runs each",
           warm);
  if (refused_captures.count("PCL VoxelGrid, dense voxel, whole cloud") && !ours_dense_where_pcl_accepts.empty())
    for (double ms : ours_dense_where_pcl_accepts) grids.add("ours dense grid, on the captures PCL's accepts", ms);
  printSet(name + ": first steps and voxel grids, ours beside PCL, same clouds, same run (thread CPU time)", grids);
  printSet(name + ": loading, files in the page cache, median of " + std::to_string(repeat) +
               " loads each (thread CPU time)",
           loading);
  if (eviction_refused)
    std::cout << name << ": loading from disk: not measured (the kernel kept the files in the page cache)\n";
  else if (!from_disk.order.empty())
    printSet(name + ": loading from disk, each file dropped from the page cache before each load, median of " +
                 std::to_string(repeat) + " loads each (wall-clock time)",
             from_disk);
  if (processes)
    printSet(name + ": fresh processes, " + std::to_string(process_runs) +
                 " per capture (each row: the median of a capture's runs)",
             process);
  // PCL's refusals are left out of its rows (a refusal takes no time), and said.
  for (const auto& [row, count] : refused_captures)
    std::cout << "  " << row << ": PCL refused the grid on " << count << " of " << files.size()
              << " captures (its voxel index would overflow 32 bits); those are left out of the row\n";
  std::cout.flush();
}

int pclFirstStepsProcess(const std::string& file) {
  try {
    Capture cap = loadCapture(file);
    const auto cloud = toPcl(cap.cloud);
    bool refused = false;
    const std::size_t count = pclFirstSteps(cloud, DetectorConfig{}, &refused);
    std::printf("%zu%s\n", count, refused ? " refused" : "");
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
}

int runSets(const std::vector<std::string>& dirs, int repeat, int process_runs, const std::string& self) {
  std::vector<std::pair<std::string, std::vector<SetCapture>>> sets;
  auto addFolder = [&](const std::string& name, const std::string& dir) {
    std::vector<SetCapture> files;
    for (const auto& f : listCaptures(dir)) files.push_back({f, std::nullopt});
    if (files.empty())  // a folder of frame folders, as ../shared/real/
      for (const auto& entry : fs::directory_iterator(dir))
        if (fs::exists(entry.path() / "capture.rgbd.json"))
          files.push_back({(entry.path() / "capture.rgbd.json").string(), std::nullopt});
    std::sort(files.begin(), files.end(), [](const auto& a, const auto& b) { return a.file < b.file; });
    if (files.empty()) throw InputError(dir, "folder holds no capture (.pcd, .ply, .rgbd.json, */capture.rgbd.json)");
    sets.emplace_back(name, std::move(files));
  };
  if (!dirs.empty()) {
    for (const auto& d : dirs) addFolder(fs::path(d).filename().string(), d);
  } else {
    const fs::path root = fs::path(self).parent_path().parent_path() / "bench_sets";
    for (const char* preset : {"table1", "fullrange"}) {
      ensurePreset(preset, root / preset);
      addFolder(preset, (root / preset).string());
    }
    const fs::path real = fs::path(CUTPOINT_SOURCE_DIR) / ".." / "shared" / "real";
    std::error_code ec;
    if (fs::is_directory(real, ec))
      addFolder("real", real.string());  // manifests carry up
    else
      std::cerr << "note: " << real << " absent, benchmarking without the real frames\n";
  }
  std::cout << "bench_detect: one core, cutpoint's heap (useHugePageHeap); load average at start: ";
  double load[3] = {0, 0, 0};
  if (getloadavg(load, 3) == 3) std::cout << load[0] << " " << load[1] << " " << load[2];
  std::cout << "\n";
  for (const auto& [name, files] : sets) benchSet(name, files, repeat, process_runs, self);
  if (getloadavg(load, 3) == 3)
    std::cout << "\nload average at end: " << load[0] << " " << load[1] << " " << load[2] << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // The heap `cutpoint` runs with: buffers freed by one run are kept for
  // the next, so warm runs here are what `cutpoint detect` over a folder
  // sees, for us and for PCL alike.
  cutpoint::app::useHugePageHeap();
  std::vector<std::string> specs, set_dirs;
  std::vector<char*> rest{argv[0]};
  int repeat = 5, process_runs = 3;
  std::error_code self_ec;
  const std::string self = fs::read_symlink("/proc/self/exe", self_ec).string();
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::cout << "usage: bench_detect [--set DIR]... [--repeat N] [--process-runs N] [--no-process] [--config FILE]\n"
                   "       bench_detect --capture FILE[@UP]... [Google Benchmark flags]\n"
                   "Without --set: the table1 and fullrange presets (generated into build/bench_sets/)\n"
                   "and ../shared/real/ when present. --repeat: warm runs per capture (5);\n"
                   "--process-runs: fresh processes per capture (3; 0 = --no-process);\n"
                   "--config: the detector config (JSON, as `cutpoint detect --config`) for every run.\n";
      return 0;
    }
    if (a == "--pcl-first-steps" && i + 1 < argc) return pclFirstStepsProcess(argv[i + 1]);
    if (a == "--capture" && i + 1 < argc)
      specs.push_back(argv[++i]);
    else if (a == "--set" && i + 1 < argc)
      set_dirs.push_back(argv[++i]);
    else if (a == "--repeat" && i + 1 < argc)
      repeat = std::max(1, std::atoi(argv[++i]));
    else if (a == "--process-runs" && i + 1 < argc)
      process_runs = std::max(0, std::atoi(argv[++i]));
    else if (a == "--no-process")
      process_runs = 0;
    else if (a == "--config" && i + 1 < argc)
      benchConfigFile() = argv[++i];
    else
      rest.push_back(argv[i]);
  }
  try {
    if (!benchConfigFile().empty()) benchConfig() = loadConfig(benchConfigFile());
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  if (specs.empty()) {
    try {
      detector();  // load the default stats and SVM before timing
      return runSets(set_dirs, repeat, process_runs, self);
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      return 2;
    }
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
