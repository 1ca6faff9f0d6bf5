// One scene end to end: build, render, decide the targets, ground truth in
// the camera frame, and the files.
#include <chrono>
#include <cmath>
#include <filesystem>

#include "cutpoint/io/errors.h"
#include "cutpoint/synth/render.h"
#include "cutpoint/synth/scene_builder.h"
#include "cutpoint/synth/synth.h"

namespace cutpoint::synth {
using Eigen::Vector3d;

namespace {

constexpr int kSceneAttempts = 8;          // rebuilds until the primary target is visible
constexpr std::uint32_t kSceneStream = 0;  // Rng streams: geometry, sensor (+ attempt * 2)
constexpr std::uint32_t kSensorStream = 1;
constexpr double kStemSampleStep = 0.002;  // m, for the visible stem segment

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// The point at `fraction` of a polyline's arc length.
Vector3d alongPolyline(const std::vector<Vector3d>& line, double fraction) {
  double total = 0;
  for (std::size_t i = 1; i < line.size(); ++i) total += (line[i] - line[i - 1]).norm();
  double want = fraction * total;
  for (std::size_t i = 1; i < line.size(); ++i) {
    const double seg = (line[i] - line[i - 1]).norm();
    if (want <= seg && seg > 0) return line[i - 1] + (want / seg) * (line[i] - line[i - 1]);
    want -= seg;
  }
  return line.back();
}

// The part of the stem axis that projects into the image, in the camera frame.
std::pair<Vector3d, Vector3d> visibleStem(const Scene& scene, const StemRecord& stem) {
  const CameraModel& cam = scene.camera;
  const double length = (stem.top - stem.bottom).norm();
  bool any = false;
  Vector3d first, last;
  for (double s = 0; s <= length; s += kStemSampleStep) {
    const Vector3d p = stem.bottom + stem.direction * s;
    double u, v;
    if (!cam.project(p.cast<float>(), u, v)) continue;
    if (u < -0.5 || v < -0.5 || u > cam.intrinsics.width - 0.5 || v > cam.intrinsics.height - 0.5) continue;
    if (!any) first = p;
    last = p;
    any = true;
  }
  if (!any) first = stem.through - 0.05 * stem.direction, last = stem.through + 0.05 * stem.direction;
  return {cam.toCamera(first), cam.toCamera(last)};
}

}  // namespace

GeneratedScene generateScene(const ScenePlan& plan, const GeneratorParams& params) {
  GeneratedScene out;
  for (int attempt = 0; attempt < kSceneAttempts; ++attempt) {
    const auto t0 = std::chrono::steady_clock::now();
    Rng rng(plan.seed, std::uint64_t(plan.index), kSceneStream + 2 * attempt);
    BuildResult built = buildScene(plan, params, rng);
    out.build_ms = msSince(t0);
    out.attempts = attempt + 1;
    if (built.primary < 0) continue;
    const Scene& scene = built.scene;
    const auto t1 = std::chrono::steady_clock::now();
    Rng sensor(plan.seed, std::uint64_t(plan.index), kSensorStream + 2 * attempt);
    RenderOutput rendered = render(scene, params, sensor);
    out.render_ms = msSince(t1);

    // Peduncle points with depth, per truss.
    std::vector<int> seen(scene.trusses.size(), 0);
    for (std::size_t i = 0; i < rendered.cloud.size(); ++i) {
      const int obj = rendered.objects[i];
      if (obj < 0 || rendered.flying[i] || !isFinitePoint(rendered.cloud.points[i])) continue;
      const SceneObject& o = scene.objects[obj];
      if (o.role == Role::Peduncle && o.truss >= 0) ++seen[o.truss];
    }
    if (seen[built.primary] < params.min_primary_peduncle_points) continue;

    const CameraModel& cam = scene.camera;
    out.intrinsics = cam.intrinsics;
    out.up = cam.world_from_camera.transpose() * Eigen::Vector3f::UnitZ();
    out.camera_distance = built.distance;
    out.roll_deg = cam.roll_deg;
    out.pitch_deg = cam.pitch_deg;
    out.gt = GroundTruth{};
    out.gt.up = out.up.cast<double>();
    out.trusses.clear();
    // The primary first, then every other ripe truss with a visible peduncle.
    std::vector<int> order{built.primary};
    for (int i = 0; i < int(scene.trusses.size()); ++i)
      if (i != built.primary) order.push_back(i);
    for (int i : order) {
      const TrussRecord& t = scene.trusses[i];
      if (t.removed) continue;
      TrussInfo info;
      info.ripe = t.ripe;
      info.primary = t.primary;
      info.kind = t.kind;
      info.length = t.length;
      info.radius = t.radius;
      info.max_radius = t.max_radius;
      info.visible_peduncle_points = seen[i];
      info.target = t.ripe && seen[i] >= params.min_visible_peduncle_points;
      for (const Vector3d& p : t.centerline) info.centerline.push_back(cam.toCamera(p));
      for (const Vector3d& p : t.tube_axis) info.tube_axis.push_back(cam.toCamera(p));
      if (info.target) {
        GroundTruthTarget g;
        g.id = int(out.gt.targets.size());
        g.bin = t.bin;
        g.peduncle_length_m = t.length;
        g.peduncle_radius_m = t.radius;
        g.peduncle_centerline = info.centerline;
        // The paper cuts at the peduncle's middle.
        g.cutting_point = alongPolyline(info.centerline, 0.5);
        g.fruit_center = cam.toCamera(t.fruit_center);
        g.fruit_radius_m = t.fruit_radius;
        g.fruit_top = cam.toCamera(t.fruit_top);
        const StemRecord& stem = scene.stems[t.stem];
        g.stem_axis = visibleStem(scene, stem);
        g.stem_radius_m = stem.radius;
        out.gt.targets.push_back(g);
      }
      out.trusses.push_back(info);
    }
    out.cloud = std::move(rendered.cloud);
    return out;
  }
  throw InputError(plan.name, "no build in " + std::to_string(kSceneAttempts) +
                                  " attempts showed the target peduncle with " +
                                  std::to_string(params.min_primary_peduncle_points) + " points with depth (" +
                                  std::to_string(plan.width) + "x" + std::to_string(plan.height) +
                                  " may be too small an image; try a larger --size)");
}

std::vector<std::string> writeScene(const GeneratedScene& scene, const ScenePlan& plan, const std::string& out_dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw InputError(out_dir, "cannot create output folder: " + ec.message());
  const std::string cloud_name = plan.name + cloudFormatExtension(plan.format);
  const std::string cloud_path = (fs::path(out_dir) / cloud_name).string();
  std::vector<std::string> written;
  if (plan.format == CloudFormat::Rgbd) {
    RgbdWriteOptions rgbd;
    rgbd.intrinsics = scene.intrinsics;
    rgbd.up = scene.up;
    const RgbdFiles files = writeRgbd(scene.cloud, cloud_path, rgbd);
    written = {files.color, files.depth, files.intrinsics};
    if (!files.label.empty()) written.push_back(files.label);
    written.push_back(files.manifest);
  } else {
    PcdWriteOptions pcd;
    pcd.keep_organized = plan.organized;
    writeCloud(scene.cloud, cloud_path, plan.format, pcd);
    written.push_back(cloud_path);
  }
  GroundTruth gt = scene.gt;
  gt.cloud = cloud_name;
  const std::string gt_path = (fs::path(out_dir) / (plan.name + ".gt.json")).string();
  saveGroundTruth(gt, gt_path);
  written.push_back(gt_path);
  return written;
}

}  // namespace cutpoint::synth
