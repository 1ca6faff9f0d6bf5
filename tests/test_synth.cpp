// The generator (core/synth): plans, determinism, and ground truth that
// agrees with the cloud it describes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "cutpoint/io/cloud_io.h"
#include "cutpoint/io/errors.h"
#include "cutpoint/io/ground_truth.h"
#include "cutpoint/synth/render.h"
#include "cutpoint/synth/scene_builder.h"
#include "cutpoint/synth/synth.h"
#include "scratch_dir.h"

namespace fs = std::filesystem;
using namespace cutpoint;
using namespace cutpoint::synth;
using Eigen::Vector3d;

namespace {

using cutpoint::testing::freshDir;

std::string fileBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Small scenes keep the test fast; 320x240 still resolves a 3 mm peduncle
// (1.6 mm pixels at 0.5 m).
std::vector<ScenePlan> smallPlans(const std::string& kind, int count, std::uint64_t seed = 5) {
  PlanRequest r;
  r.count = count;
  r.seed = seed;
  r.size = "320x240";
  r.kind = kind;
  r.bin = "cycle";
  return planScenes(r);
}

double distanceToSegment(const Vector3d& p, const Vector3d& a, const Vector3d& b) {
  const Vector3d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / std::max(1e-18, ab.squaredNorm()), 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

double distanceToPolyline(const Vector3d& p, const std::vector<Vector3d>& line) {
  double best = 1e9;
  for (std::size_t i = 0; i + 1 < line.size(); ++i) best = std::min(best, distanceToSegment(p, line[i], line[i + 1]));
  return best;
}

double distanceToLine(const Vector3d& p, const Vector3d& a, const Vector3d& b) {
  const Vector3d d = (b - a).normalized();
  return ((p - a) - d * (p - a).dot(d)).norm();
}

double arcLength(const std::vector<Vector3d>& line) {
  double s = 0;
  for (std::size_t i = 1; i < line.size(); ++i) s += (line[i] - line[i - 1]).norm();
  return s;
}

// Arc-length fraction of the centerline point closest to p.
double arcFraction(const Vector3d& p, const std::vector<Vector3d>& line, double* distance) {
  double best = 1e9, at = 0, s = 0;
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const Vector3d ab = line[i + 1] - line[i];
    const double len = ab.norm();
    const double t = std::clamp((p - line[i]).dot(ab) / std::max(1e-18, len * len), 0.0, 1.0);
    const double d = (p - (line[i] + t * ab)).norm();
    if (d < best) best = d, at = s + t * len;
    s += len;
  }
  *distance = best;
  return at / s;
}

// Bound on how far sensor noise moves a point along its ray: sigma = k z^2
// from the white and the smooth part, plus quantisation.
double noiseBound(const GeneratorParams& p, double z) { return 6.0 * p.noise_k * z * z + p.depth_unit; }

}  // namespace

TEST(SynthPlan, Table1PresetIs150ScenesWith50PerBinAndLengthsInsideTheirBins) {
  PlanRequest r;
  r.preset = "table1";
  const auto plans = planScenes(r);
  ASSERT_EQ(plans.size(), 150u);
  std::map<std::string, int> per_bin;
  std::map<std::string, std::map<PeduncleKind, int>> kinds;
  std::set<std::string> names;
  for (const ScenePlan& p : plans) {
    ++per_bin[p.bin];
    ++kinds[p.bin][p.kind];
    names.insert(p.name);
    EXPECT_EQ(binForLength(p.peduncle_length_m), p.bin) << p.name << " " << p.peduncle_length_m;
    double lo, hi;
    binRange(p.bin, lo, hi);
    EXPECT_GE(p.peduncle_length_m, lo);
    EXPECT_LE(p.peduncle_length_m, hi);
    EXPECT_EQ(p.width, 640);
    EXPECT_EQ(p.height, 480);
    EXPECT_EQ(p.format, CloudFormat::Rgbd);
  }
  EXPECT_EQ(names.size(), 150u);
  EXPECT_EQ(per_bin["short"], 50);
  EXPECT_EQ(per_bin["medium"], 50);
  EXPECT_EQ(per_bin["long"], 50);
  // Every bin gets every kind (adjacent-stem cases included) about equally.
  for (const auto& [bin, k] : kinds)
    for (PeduncleKind kind : {PeduncleKind::Vertical, PeduncleKind::Horizontal, PeduncleKind::Adjacent}) {
      EXPECT_GE(k.at(kind), 16) << bin << " " << kindName(kind);
      EXPECT_LE(k.at(kind), 17) << bin << " " << kindName(kind);
    }
  // More scenes keep the balance.
  r.count = 300;
  std::map<std::string, int> bigger;
  for (const ScenePlan& p : planScenes(r)) ++bigger[p.bin];
  EXPECT_EQ(bigger["short"], 100);
  EXPECT_EQ(bigger["long"], 100);
}

TEST(SynthPlan, LengthsDependOnTheSeedOnlyAndBadOptionsAreInputErrors) {
  PlanRequest r;
  r.preset = "table1";
  r.seed = 9;
  const auto a = planScenes(r), b = planScenes(r);
  r.seed = 10;
  const auto c = planScenes(r);
  int differ = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].peduncle_length_m, b[i].peduncle_length_m);
    if (a[i].peduncle_length_m != c[i].peduncle_length_m) ++differ;
  }
  EXPECT_EQ(differ, int(a.size()));

  auto bad = [](auto change) {
    PlanRequest q;
    change(q);
    EXPECT_THROW(planScenes(q), InputError);
  };
  bad([](PlanRequest& q) { q.preset = "table2"; });
  bad([](PlanRequest& q) { q.size = "640"; });
  bad([](PlanRequest& q) { q.size = "10x10"; });
  bad([](PlanRequest& q) { q.bin = "tiny"; });
  bad([](PlanRequest& q) { q.kind = "diagonal"; });
  bad([](PlanRequest& q) { q.format = "obj"; });
  bad([](PlanRequest& q) { q.count = 0; });
  PlanRequest any;
  any.bin = "any";
  any.count = 40;
  for (const ScenePlan& p : planScenes(any)) EXPECT_EQ(binForLength(p.peduncle_length_m), p.bin);
}

TEST(SynthGenerate, SameSeedGivesByteIdenticalFilesInEveryFormatAndAnotherSeedDiffers) {
  for (CloudFormat f : {CloudFormat::PcdBinary, CloudFormat::PcdCompressed, CloudFormat::PcdAscii,
                        CloudFormat::PlyBinary, CloudFormat::PlyAscii, CloudFormat::Rgbd}) {
    SCOPED_TRACE(cloudFormatName(f));
    ScenePlan plan = smallPlans("mixed", 1).front();
    plan.format = f;
    const fs::path d1 = freshDir("det1"), d2 = freshDir("det2"), d3 = freshDir("det3");
    const auto files1 = writeScene(generateScene(plan), plan, d1.string());
    writeScene(generateScene(plan), plan, d2.string());
    ScenePlan other = plan;
    other.seed = plan.seed + 1;
    writeScene(generateScene(other), other, d3.string());
    ASSERT_GE(files1.size(), 2u);
    for (const std::string& f1 : files1) {
      const std::string name = fs::path(f1).filename().string();
      const std::string bytes = fileBytes(f1);
      EXPECT_FALSE(bytes.empty()) << name;
      EXPECT_EQ(bytes, fileBytes(d2 / name)) << name << " differs between two runs with the same seed";
      if (name.find(".intrinsics.") == std::string::npos) {
        EXPECT_NE(bytes, fileBytes(d3 / name)) << name << " is the same for another seed";
      }
    }
  }
}

TEST(SynthGenerate, GroundTruthAgreesWithTheCloud) {
  const GeneratorParams params;
  int scenes = 0, adjacent_touching = 0;
  for (const char* kind : {"vertical", "horizontal", "adjacent"}) {
    for (const ScenePlan& plan : smallPlans(kind, 3, 11)) {
      SCOPED_TRACE(plan.name + " " + kind + " " + plan.bin);
      const GeneratedScene s = generateScene(plan, params);
      ++scenes;
      const Cloud& c = s.cloud;
      ASSERT_EQ(c.width, 320);
      ASSERT_EQ(c.height, 240);
      ASSERT_EQ(c.labels.size(), c.size());
      ASSERT_GE(s.gt.targets.size(), 1u);
      // The primary target is the plan's peduncle.
      const GroundTruthTarget& primary = s.gt.targets.front();
      EXPECT_DOUBLE_EQ(primary.peduncle_length_m, plan.peduncle_length_m);
      EXPECT_EQ(primary.bin, plan.bin);

      int targets = 0;
      for (const TrussInfo& t : s.trusses) targets += t.target;
      EXPECT_EQ(targets, int(s.gt.targets.size()));

      // Every point labelled peduncle lies on some peduncle's tube.
      std::vector<int> near_tube(s.trusses.size(), 0);
      for (std::size_t i = 0; i < c.size(); ++i) {
        ASSERT_LE(c.labels[i], kLabelCalyx);
        if (c.labels[i] != kLabelPeduncle || !isFinitePoint(c.points[i])) continue;
        const Vector3d p = c.points[i].cast<double>();
        double best = 1e9;
        int owner = -1;
        for (std::size_t k = 0; k < s.trusses.size(); ++k) {
          const double d = distanceToPolyline(p, s.trusses[k].tube_axis) - s.trusses[k].max_radius;
          if (d < best) best = d, owner = int(k);
        }
        EXPECT_LE(best, noiseBound(params, p.z())) << "peduncle point " << i << " off every tube";
        if (owner >= 0) ++near_tube[owner];
      }
      EXPECT_GE(near_tube.front(), params.min_visible_peduncle_points) << "the primary peduncle is visible";
      // Ripe trusses whose peduncle shows enough points are all targets;
      // unripe ones never are.
      for (std::size_t k = 0; k < s.trusses.size(); ++k) {
        const TrussInfo& t = s.trusses[k];
        if (!t.ripe) {
          EXPECT_FALSE(t.target);
        }
        if (t.ripe && near_tube[k] >= params.min_visible_peduncle_points) {
          EXPECT_TRUE(t.target) << "truss " << k;
        }
      }

      for (const GroundTruthTarget& g : s.gt.targets) {
        EXPECT_EQ(binForLength(g.peduncle_length_m), g.bin);
        // Dense centerline, fruit end first, as long as the peduncle.
        const auto& cl = g.peduncle_centerline;
        ASSERT_GE(cl.size(), 2u);
        for (std::size_t i = 1; i < cl.size(); ++i) EXPECT_LE((cl[i] - cl[i - 1]).norm(), 0.001 + 1e-9);
        EXPECT_NEAR(arcLength(cl), g.peduncle_length_m, 0.0005);
        // Cut at half the arc length, on the centerline.
        double off = 0;
        EXPECT_NEAR(arcFraction(g.cutting_point, cl, &off), 0.5, 0.01);
        EXPECT_LT(off, 1e-6);
        // Stem end on the stem surface; fruit end at the fruit's calyx,
        // close below the fruit's highest point along up.
        EXPECT_NEAR(distanceToLine(cl.back(), g.stem_axis.first, g.stem_axis.second), g.stem_radius_m, 1e-5);
        EXPECT_GE(g.stem_radius_m, 0.005);
        EXPECT_LE(g.stem_radius_m, 0.007);
        EXPECT_GE(g.peduncle_radius_m, 0.0015);
        EXPECT_LE(g.peduncle_radius_m, 0.003);
        EXPECT_NEAR((cl.front() - g.fruit_center).norm(), g.fruit_radius_m, 0.2 * g.fruit_radius_m);
        const double top_height = (g.fruit_top - g.fruit_center).dot(s.gt.up);
        EXPECT_GE(top_height, 0.8 * g.fruit_radius_m);
        EXPECT_LE(top_height, g.fruit_radius_m + 1e-9);
        EXPECT_GE((g.fruit_top - g.fruit_center).dot(s.gt.up), (cl.front() - g.fruit_center).dot(s.gt.up) - 1e-9);
        EXPECT_GE(g.fruit_radius_m, 0.008);
        EXPECT_LE(g.fruit_radius_m, 0.032);
      }
      // Camera 0.3-0.6 m from the target.
      EXPECT_GE(s.camera_distance, params.min_distance);
      EXPECT_LE(s.camera_distance, params.max_distance);

      if (s.trusses.front().kind == PeduncleKind::Adjacent) {
        // Touching or a few mm from the stem along part of its length.
        const auto& cl = primary.peduncle_centerline;
        int close = 0;
        for (const Vector3d& p : cl)
          if (distanceToLine(p, primary.stem_axis.first, primary.stem_axis.second) - primary.stem_radius_m -
                  primary.peduncle_radius_m <=
              0.003)
            ++close;
        if (close >= int(cl.size()) / 5) ++adjacent_touching;
      }
    }
  }
  EXPECT_EQ(scenes, 9);
  EXPECT_GE(adjacent_touching, 1) << "no adjacent-stem peduncle among the adjacent scenes";
}

TEST(SynthGenerate, UpMatchesTheCameraRollAndPitchAndGoesIntoTheManifest) {
  int rolled = 0;
  for (const ScenePlan& plan0 : smallPlans("mixed", 4, 21)) {
    ScenePlan plan = plan0;
    plan.format = CloudFormat::Rgbd;
    const GeneratedScene s = generateScene(plan);
    const Eigen::Vector3f expected =
        Eigen::AngleAxisf(float(-s.roll_deg * M_PI / 180), Eigen::Vector3f::UnitZ()) *
        (Eigen::AngleAxisf(float(-s.pitch_deg * M_PI / 180), Eigen::Vector3f::UnitX()) * Eigen::Vector3f(0, -1, 0));
    EXPECT_NEAR((s.up - expected).norm(), 0.f, 1e-5f);
    EXPECT_NEAR((s.gt.up - expected.cast<double>()).norm(), 0.0, 1e-5);
    // In the image, up leans by the roll angle.
    const double lean = std::atan2(s.up.x(), -s.up.y()) * 180 / M_PI;
    EXPECT_NEAR(lean, -s.roll_deg, 0.5 + 0.1 * std::abs(s.pitch_deg));
    if (std::abs(s.roll_deg) > 1) ++rolled;

    const fs::path dir = freshDir("manifest");
    writeScene(s, plan, dir.string());
    const Capture cap = loadCapture((dir / (plan.name + ".rgbd.json")).string());
    ASSERT_TRUE(cap.up.has_value());
    EXPECT_NEAR((*cap.up - s.up).norm(), 0.f, 1e-6f);
    const GroundTruth gt = loadGroundTruth((dir / (plan.name + ".gt.json")).string());
    EXPECT_EQ(gt.cloud, plan.name + ".rgbd.json");
    EXPECT_EQ(gt.targets.size(), s.gt.targets.size());
    EXPECT_EQ(cap.cloud.countFinite(), s.cloud.countFinite());
  }
  EXPECT_GE(rolled, 1);
}

TEST(SynthGenerate, TheSensorModelDropsDepthAndMixesItAcrossEdges) {
  const GeneratorParams params;
  const ScenePlan plan = smallPlans("mixed", 1, 3).front();
  Rng rng(plan.seed, plan.index, 0);
  const BuildResult built = buildScene(plan, params, rng);
  ASSERT_GE(built.primary, 0);
  const Scene& scene = built.scene;
  Rng sensor(plan.seed, plan.index, 1);
  const RenderOutput out = render(scene, params, sensor);
  const RayCast rc = castRays(scene);
  const int w = scene.camera.intrinsics.width, h = scene.camera.intrinsics.height;
  std::vector<double> clean(std::size_t(w) * h, 0.0);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const std::size_t i = std::size_t(v) * w + u;
      if (rc.primitive[i] >= 0)
        clean[i] = rc.t[i] * scene.camera.rayDirection(u, v).dot(scene.camera.world_from_camera.col(2));
    }
  std::size_t in_range = 0, missing = 0, flying = 0, fruit = 0, fruit_depth = 0;
  for (int v = 1; v + 1 < h; ++v)
    for (int u = 1; u + 1 < w; ++u) {
      const std::size_t i = std::size_t(v) * w + u;
      const bool has = isFinitePoint(out.cloud.points[i]);
      if (clean[i] > params.min_range && clean[i] < params.max_range) {
        ++in_range;
        missing += !has;
      }
      if (out.cloud.labels[i] == kLabelRipeFruit) ++fruit, fruit_depth += has;
      if (!out.flying[i] || !has) continue;
      ++flying;
      EXPECT_EQ(out.cloud.labels[i], kLabelBackground) << "a flying pixel belongs to no organ";
      // Its depth lies between the surfaces meeting at the edge.
      double lo = clean[i], hi = clean[i];
      for (std::size_t j : {i - 1, i + 1, i - w, i + w})
        if (clean[j] > 0) lo = std::min(lo, clean[j]), hi = std::max(hi, clean[j]);
      const double z = out.cloud.points[i].z(), slack = noiseBound(params, z);
      EXPECT_GT(hi - lo, params.edge_jump_m);
      EXPECT_GE(z, lo - slack);
      EXPECT_LE(z, hi + slack);
    }
  EXPECT_GT(flying, 20u);
  EXPECT_GT(missing, in_range / 100) << "dropouts";
  EXPECT_LT(missing, in_range / 2);
  ASSERT_GT(fruit, 50u);
  EXPECT_GT(double(fruit_depth) / static_cast<double>(fruit), 0.7);
  EXPECT_LT(fruit_depth, fruit);
  // Every point with depth lies on its pixel's ray (so the RGB-D pair is lossless).
  const Intrinsics& k = scene.camera.intrinsics;
  for (int v = 0; v < h; v += 7)
    for (int u = 0; u < w; u += 5) {
      const Eigen::Vector3f& p = out.cloud.points[std::size_t(v) * w + u];
      if (!isFinitePoint(p)) continue;
      EXPECT_NEAR(p.x(), (u - k.cx) / k.fx * p.z(), 1e-5);
      EXPECT_NEAR(p.y(), (v - k.cy) / k.fy * p.z(), 1e-5);
      EXPECT_NEAR(std::fmod(p.z() / params.depth_unit + 0.5, 1.0), 0.5, 1e-3) << "depth is quantised";
    }
}

TEST(SynthGenerate, Table1ScenesCarryTheirPlannedTargetAndLoadBack) {
  PlanRequest r;
  r.preset = "table1";
  r.size = "320x240";
  r.count = 3;
  const fs::path dir = freshDir("table1");
  for (const ScenePlan& plan : planScenes(r)) {
    const GeneratedScene s = generateScene(plan);
    writeScene(s, plan, dir.string());
    const GroundTruth gt = loadGroundTruth((dir / (plan.name + ".gt.json")).string());
    ASSERT_GE(gt.targets.size(), 1u);
    EXPECT_EQ(gt.targets.front().bin, plan.bin);
    for (const auto& t : gt.targets) EXPECT_EQ(t.bin, plan.bin) << "ripe trusses take the scene's bin";
    const Capture cap = loadCapture((dir / gt.cloud).string());
    EXPECT_EQ(cap.cloud.width, 320);
  }
  EXPECT_EQ(listCaptures(dir.string()).size(), 3u);
}

// data/ was made by `cutpoint generate --preset sample` with GCC; this build
// (GCC Release, or the Clang sanitizer build) must make it byte for byte.
// It failed under Clang until no call drew twice in its arguments (their
// evaluation order is unspecified): a seed now means one scene everywhere.
TEST(SynthGenerate, TheSamplePresetRemakesTheBundledDataByteForByteWithThisCompiler) {
  PlanRequest request;
  request.preset = "sample";
  const fs::path out = freshDir("sample_again");
  const fs::path data = fs::path(CUTPOINT_SOURCE_DIR) / "data";
  int compared = 0;
  for (const ScenePlan& plan : planScenes(request)) {
    for (const std::string& file : writeScene(generateScene(plan), plan, out.string())) {
      const std::string name = fs::path(file).filename().string();
      ASSERT_TRUE(fs::exists(data / name)) << name;
      EXPECT_TRUE(fileBytes(file) == fileBytes(data / name)) << name << " differs from data/" << name;
      ++compared;
    }
  }
  EXPECT_GE(compared, 8);
}
