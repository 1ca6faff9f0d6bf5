// Refitting eq. (1)'s statistics (core/eval/stats_fit.h, `cutpoint fit-stats`):
// exact values on a hand-made set, the true mean and spread recovered from
// ground truth drawn with a known spread, labels preferred over gt, clear
// errors, and the command end to end.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>

#include "cutpoint/eval/stats_fit.h"
#include "cutpoint/io/atomic_file.h"
#include "cutpoint/io/errors.h"
#include "cutpoint/io/ground_truth.h"
#include "cutpoint/labels/annotation.h"
#include "cutpoint/pipeline/peduncle_stats.h"
#include "cutpoint/synth/synth.h"

namespace fs = std::filesystem;
using namespace cutpoint;
using Eigen::Vector3d;

namespace {

fs::path freshDir(const std::string& name) {
  fs::path dir = fs::temp_directory_path() / ("cutpoint_test_stats_fit_" + std::to_string(getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// A straight peduncle rising (up = -y) from the fruit top at x0, with the
// cutting point `d` above the top.
GroundTruthTarget peduncle(int id, double x0, double width, double d, double length) {
  GroundTruthTarget t;
  t.id = id;
  t.peduncle_radius_m = width / 2;
  t.peduncle_length_m = length;
  t.bin = binForLength(length);
  t.fruit_top = Vector3d(x0, 0, 0.4);
  t.peduncle_centerline = {t.fruit_top, t.fruit_top + Vector3d(0, -length, 0)};
  t.cutting_point = t.fruit_top + Vector3d(0, -d, 0);
  return t;
}

void writeGt(const fs::path& file, const std::vector<GroundTruthTarget>& targets) {
  GroundTruth gt;
  gt.cloud = file.stem().stem().string() + ".pcd";
  gt.targets = targets;
  saveGroundTruth(gt, file.string());
}

// Box-Muller on mt19937_64: the same numbers on every standard library.
struct Normal {
  std::mt19937_64 rng;
  explicit Normal(std::uint64_t seed) : rng(seed) {}
  double operator()(double mean, double sd) {
    const double u1 = (static_cast<double>(rng() >> 11) + 1.0) / 9007199254740993.0;
    const double u2 = static_cast<double>(rng() >> 11) / 9007199254740992.0;
    return mean + sd * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }
};

int run(const std::string& args, std::string* err = nullptr) {
  const std::string err_file = (fs::temp_directory_path() / ("fit_stats_err_" + std::to_string(getpid()))).string();
  const int status =
      std::system((std::string(CUTPOINT_BIN_DIR) + "/cutpoint " + args + " > /dev/null 2> " + err_file).c_str());
  if (err) *err = readFileText(err_file);
  fs::remove(err_file);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST(StatsFit, ExactValuesOnAHandMadeSet) {
  const fs::path dir = freshDir("exact");
  writeGt(dir / "a.gt.json", {peduncle(0, 0.0, 0.004, 0.010, 0.015), peduncle(1, 0.1, 0.005, 0.012, 0.025)});
  writeGt(dir / "b.gt.json", {peduncle(0, 0.0, 0.006, 0.014, 0.030)});
  const StatsFit fit = fitStatsFromDataset({dir.string()});
  EXPECT_EQ(fit.stats.samples, 3);
  EXPECT_NEAR(fit.stats.mu_w, 0.005, 1e-12);
  EXPECT_NEAR(fit.stats.sigma_w, 0.001, 1e-12);  // sample sd (n - 1)
  EXPECT_NEAR(fit.stats.mu_d, 0.012, 1e-12);
  EXPECT_NEAR(fit.stats.sigma_d, 0.002, 1e-12);
  EXPECT_EQ(fit.short_count, 1);
  EXPECT_EQ(fit.medium_count, 1);
  EXPECT_EQ(fit.long_count, 1);
  EXPECT_EQ(fit.files.size(), 2u);
  int total = 0;
  for (int c : fit.width_hist.counts) total += c;
  EXPECT_EQ(total, 3);
  EXPECT_EQ(fit.width_hist.counts.front(), 1);
  EXPECT_EQ(fit.width_hist.counts.back(), 1);
  EXPECT_NEAR(fit.width_hist.lo, 0.004, 1e-12);
  EXPECT_NEAR(fit.width_hist.hi, 0.006, 1e-12);
  const std::string report = statsFitReport(fit, true);
  EXPECT_NE(report.find("mu_w = 5.00 mm"), std::string::npos) << report;
  EXPECT_NE(report.find("short (11-23 mm) 1"), std::string::npos) << report;
}

// The "generator" here draws peduncle widths and half-lengths from normal
// distributions with a known mean and spread, exactly as the gt files (docs/format.md "Ground truth") of
// generated scenes record them (cutting point at mid-length).
TEST(StatsFit, RecoversTheTrueMeanAndSpreadOfKnownGroundTruth) {
  const fs::path dir = freshDir("known");
  constexpr double kMuW = 0.0045, kSigmaW = 0.0008, kMuHalf = 0.0125, kSigmaHalf = 0.0025;
  constexpr int kScenes = 60, kPerScene = 5, kN = kScenes * kPerScene;
  Normal normal(99);
  std::vector<double> w, d;
  for (int s = 0; s < kScenes; ++s) {
    std::vector<GroundTruthTarget> targets;
    for (int i = 0; i < kPerScene; ++i) {
      const double width = std::max(0.001, normal(kMuW, kSigmaW));
      const double half = std::max(0.004, normal(kMuHalf, kSigmaHalf));
      targets.push_back(peduncle(i, 0.1 * i, width, half, 2 * half));
      w.push_back(width);
      d.push_back(half);
    }
    char name[32];
    std::snprintf(name, sizeof name, "scene_%03d.gt.json", s);
    writeGt(dir / name, targets);
  }
  const StatsFit fit = fitStatsFromDataset({dir.string()});
  ASSERT_EQ(fit.stats.samples, kN);
  // Tolerance: 4 standard errors of the estimate (mean: sigma / sqrt(n);
  // standard deviation: sigma / sqrt(2 (n - 1))).
  const double se_mean = 4.0 / std::sqrt(kN), se_sd = 4.0 / std::sqrt(2.0 * (kN - 1));
  std::printf("[ fit     ] n = %d: mu_w %.3f (true %.3f) sigma_w %.3f (%.3f) mu_d %.3f (%.3f) sigma_d %.3f (%.3f) mm\n",
              kN, fit.stats.mu_w * 1e3, kMuW * 1e3, fit.stats.sigma_w * 1e3, kSigmaW * 1e3, fit.stats.mu_d * 1e3,
              kMuHalf * 1e3, fit.stats.sigma_d * 1e3, kSigmaHalf * 1e3);
  EXPECT_NEAR(fit.stats.mu_w, kMuW, kSigmaW * se_mean);
  EXPECT_NEAR(fit.stats.sigma_w, kSigmaW, kSigmaW * se_sd);
  EXPECT_NEAR(fit.stats.mu_d, kMuHalf, kSigmaHalf * se_mean);
  EXPECT_NEAR(fit.stats.sigma_d, kSigmaHalf, kSigmaHalf * se_sd);
  // And exactly the sample's own mean (gt stores values to full precision).
  double mw = 0;
  for (double x : w) mw += x;
  EXPECT_NEAR(fit.stats.mu_w, mw / kN, 1e-12);
  EXPECT_EQ(fit.short_count + fit.medium_count + fit.long_count + fit.unbinned_count, kN);
}

// The generator (core/synth) draws every peduncle's radius uniformly from
// 1.5-3 mm (width 3-6 mm: mean 4.5, sd 3/sqrt(12) = 0.866 mm) and, with
// --bin long, every ripe peduncle's length from 27-42 mm (half-length 13.5-21
// mm: mean 17.25, sd 7.5/sqrt(12) = 2.165 mm), and cuts at mid-length.
// Tolerance: 4 standard errors of each estimate (mean sigma/sqrt(n), sd
// sigma/sqrt(2(n-1)), conservative for a uniform law).
// d (fruit top to cutting point, what eq. 1 and the statistics file use)
// differs from the half-length by at most the gap between the generator's
// fruit top (the fruit's highest point) and the peduncle's fruit end, and is
// shorter on bent peduncles (chord < arc): checked against those bounds.
TEST(StatsFit, RecoversTheGeneratorsWidthAndHalfLengthFromGeneratedScenes) {
  const fs::path dir = freshDir("generated");
  synth::PlanRequest request;
  request.count = 36;
  request.seed = 42;
  request.bin = "long";
  request.size = "480x360";
  std::vector<double> true_w;
  for (const synth::ScenePlan& plan : synth::planScenes(request)) {
    const synth::GeneratedScene scene = synth::generateScene(plan);
    for (const synth::TrussInfo& t : scene.trusses)
      if (t.target) true_w.push_back(2 * t.radius);
    saveGroundTruth(scene.gt, (dir / (plan.name + ".gt.json")).string());
  }
  const StatsFit fit = fitStatsFromDataset({dir.string()});
  const int n = fit.stats.samples;
  ASSERT_EQ(n, static_cast<int>(true_w.size()));
  ASSERT_GE(n, 36);
  ASSERT_EQ(fit.length_samples, n);
  EXPECT_EQ(fit.long_count, n);

  constexpr double kMuW = 0.0045, kSigmaW = 0.003 / 3.4641016151377544;
  constexpr double kMuHalf = 0.01725, kSigmaHalf = 0.0075 / 3.4641016151377544;
  const double se_mean = 4.0 / std::sqrt(n), se_sd = 4.0 / std::sqrt(2.0 * (n - 1));
  std::printf(
      "[ fit     ] %d generated targets: mu_w %.3f (true %.3f) sigma_w %.3f (%.3f); half-length mean %.3f "
      "(true %.3f) sd %.3f (%.3f); mu_d %.3f sigma_d %.3f mm\n",
      n, fit.stats.mu_w * 1e3, kMuW * 1e3, fit.stats.sigma_w * 1e3, kSigmaW * 1e3, fit.mu_half_length * 1e3,
      kMuHalf * 1e3, fit.sigma_half_length * 1e3, kSigmaHalf * 1e3, fit.stats.mu_d * 1e3, fit.stats.sigma_d * 1e3);
  EXPECT_NEAR(fit.stats.mu_w, kMuW, kSigmaW * se_mean);
  EXPECT_NEAR(fit.stats.sigma_w, kSigmaW, kSigmaW * se_sd);
  EXPECT_NEAR(fit.mu_half_length, kMuHalf, kSigmaHalf * se_mean);
  EXPECT_NEAR(fit.sigma_half_length, kSigmaHalf, kSigmaHalf * se_sd);

  // Widths are exactly what the generator recorded for these peduncles.
  double mw = 0;
  for (double w : true_w) mw += w / n;
  EXPECT_NEAR(fit.stats.mu_w, mw, 1e-12);

  // d against the half-length, per target, through the triangle inequality:
  // |d - |cut - fruit end|| <= |fruit top - fruit end|, |cut - fruit end| <= half-length.
  double mean_gap = 0;
  for (const auto& f : fit.files)
    for (const auto& t : loadGroundTruth(f).targets) {
      const double gap = (t.fruit_top - t.peduncle_centerline.front()).norm();
      const double to_end = (t.cutting_point - t.peduncle_centerline.front()).norm();
      const double d = (t.cutting_point - t.fruit_top).norm();
      EXPECT_LE(to_end, t.peduncle_length_m / 2 + 1e-6) << f;
      EXPECT_LE(std::abs(d - to_end), gap + 1e-9) << f;
      mean_gap += gap / n;
    }
  std::printf("[ fit     ] generator fruit top to the peduncle's fruit end: mean %.2f mm\n", mean_gap * 1e3);
  EXPECT_LE(fit.stats.mu_d, fit.mu_half_length + mean_gap + 1e-9);
}

TEST(StatsFit, LabelsWinOverGroundTruthAndIncompleteTargetsAreSkipped) {
  const fs::path dir = freshDir("labels");
  writeGt(dir / "s1.gt.json", {peduncle(0, 0, 0.009, 0.030, 0.040)});  // ignored: s1 is labelled
  writeGt(dir / "s2.gt.json", {peduncle(0, 0, 0.004, 0.010, 0.020)});
  CaptureLabels labels;
  labels.capture = "s1.pcd";
  LabelledTarget t;
  t.fruit_top = LabelPoint{Vector3d(0, 0, 0.4)};
  t.centerline = {*t.fruit_top, LabelPoint{Vector3d(0, -0.024, 0.4)}};
  t.widths = {{LabelPoint{Vector3d(-0.003, -0.01, 0.4)}, LabelPoint{Vector3d(0.003, -0.01, 0.4)}},
              {LabelPoint{Vector3d(-0.002, -0.01, 0.4)}, LabelPoint{Vector3d(0.002, -0.01, 0.4)}}};
  t.cutting_point = LabelPoint{Vector3d(0, -0.014, 0.4)};
  labels.targets.push_back(t);
  t.cutting_point.reset();
  labels.targets.push_back(t);  // no cutting point: skipped
  saveLabels(labels, (dir / "s1.labels.json").string());
  fs::create_directories(dir / "sub");
  writeGt(dir / "sub" / "s3.gt.json", {peduncle(0, 0, 0.006, 0.012, 0.020)});  // found recursively
  writeFileAtomic((dir / ".s4.labels.recovery.json").string(), "{ broken");    // hidden: never read

  const StatsFit fit = fitStatsFromDataset({dir.string()});
  ASSERT_EQ(fit.stats.samples, 3);
  EXPECT_EQ(fit.files.size(), 3u);
  ASSERT_EQ(fit.skipped.size(), 1u);
  EXPECT_NE(fit.skipped[0].find("no cutting point"), std::string::npos);
  EXPECT_NEAR(fit.stats.mu_w, (0.005 + 0.004 + 0.006) / 3, 1e-12);  // labelled width = mean of its 6 and 4 mm
  EXPECT_NEAR(fit.stats.mu_d, (0.014 + 0.010 + 0.012) / 3, 1e-12);
  EXPECT_EQ(fit.medium_count, 1);  // the labelled 24 mm centreline
}

TEST(StatsFit, TooFewOrDegenerateSamplesAreErrors) {
  const fs::path dir = freshDir("few");
  EXPECT_THROW(fitStatsFromDataset({(dir / "missing").string()}), InputError);
  EXPECT_THROW(fitStatsFromDataset({dir.string()}), InputError);  // nothing in it
  writeGt(dir / "one.gt.json", {peduncle(0, 0, 0.004, 0.010, 0.020)});
  try {
    fitStatsFromDataset({dir.string()});
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("at least 2"), std::string::npos) << e.what();
  }
  writeGt(dir / "two.gt.json", {peduncle(0, 0, 0.004, 0.010, 0.020)});  // same values: zero spread
  EXPECT_THROW(fitStatsFromDataset({dir.string()}), InputError);
  writeFileAtomic((dir / "three.gt.json").string(), "{\"targets\": 3}");
  try {
    fitStatsFromDataset({dir.string()});
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), (dir / "three.gt.json").string());
  }
}

TEST(FitStatsCommand, WritesTheStatisticsFileOrFailsCleanly) {
  const fs::path dir = freshDir("cli");
  writeGt(dir / "a.gt.json", {peduncle(0, 0.0, 0.004, 0.010, 0.015), peduncle(1, 0.1, 0.005, 0.012, 0.025)});
  writeGt(dir / "b.gt.json", {peduncle(0, 0.0, 0.006, 0.014, 0.030)});
  const std::string out = (dir / "stats.json").string();
  ASSERT_EQ(run("fit-stats " + dir.string() + " --out " + out + " --hist"), 0);
  const PeduncleStats s = loadStats(out);
  EXPECT_NEAR(s.mu_w, 0.005, 1e-12);
  EXPECT_NEAR(s.sigma_d, 0.002, 1e-12);
  EXPECT_EQ(s.samples, 3);
  EXPECT_NE(s.source.find("3 peduncles"), std::string::npos);

  std::string err;
  const std::string bad_out = (dir / "never.json").string();
  EXPECT_NE(run("fit-stats " + (dir / "nope").string() + " --out " + bad_out, &err), 0);
  EXPECT_NE(err.find("nope"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_FALSE(fs::exists(bad_out));
}
