// The studio's Refit window driven headless over a
// generated dataset of 4 scenes: its statistics equal core's fit of the same
// folder, its k-fold accuracy and confusion matrix equal color_validation's
// for the same seed, the files it writes load back, the before/after Table 1
// covers every ground-truth target on both sides, and the window is drawn.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>

#include "cutpoint/eval/color_validation.h"
#include "cutpoint/eval/evaluation.h"
#include "cutpoint/eval/stats_fit.h"
#include "cutpoint/io/cloud_io.h"
#include "cutpoint/labels/annotation.h"
#include "cutpoint/labels/color_samples.h"
#include "cutpoint/pipeline/color_model.h"
#include "cutpoint/pipeline/detector.h"
#include "cutpoint/pipeline/peduncle_stats.h"
#include "cutpoint/render/display.h"
#include "cutpoint/studio/refit.h"
#include "cutpoint/studio/studio_app.h"
#include "cutpoint/synth/synth.h"

namespace cutpoint::studio {
namespace {
namespace fs = std::filesystem;

constexpr int kScenes = 4;
constexpr std::size_t kMaxSamples = 800;  // SVM training is O(n^2): small keeps the test short
constexpr int kColorTolerance = 6;

std::size_t countColor(const RgbImage& image, const std::uint8_t (&rgb)[3]) {
  std::size_t n = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const auto p = image.at(x, y);
      if (std::abs(p[0] - rgb[0]) <= kColorTolerance && std::abs(p[1] - rgb[1]) <= kColorTolerance &&
          std::abs(p[2] - rgb[2]) <= kColorTolerance)
        ++n;
    }
  return n;
}

class StudioRefitTest : public ::testing::Test {
 protected:
  void SetUp() override {
    scene::ensureDisplay();
    dir_ = fs::temp_directory_path() / ("cutpoint_studio_refit_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    synth::PlanRequest request;
    request.count = kScenes;
    request.seed = 23;
    request.format = "ply-binary";
    for (const synth::ScenePlan& plan : synth::planScenes(request))
      synth::writeScene(synth::generateScene(plan), plan, dir_.string());

    StudioOptions o;
    o.persist = false;
    o.vsync = false;
    o.width = 1280;
    o.height = 900;
    app_ = std::make_unique<StudioApp>(o);
    app_->init();
    app_->open(dir_.string());
    app_->waitForDetection();
    ASSERT_EQ(app_->datasetFolder(), dir_.string());
    app_->refit().settings().max_samples = kMaxSamples;
  }
  void TearDown() override {
    app_.reset();
    fs::remove_all(dir_);
  }
  int runScript(const std::string& text) {
    return app_->runScript(parseScript(text, (dir_ / "refit.script").string()));
  }

  fs::path dir_;
  std::unique_ptr<StudioApp> app_;
};

TEST_F(StudioRefitTest, StatsSvmFilesAndBeforeAfterMatchCore) {
  // Statistics: what the window fitted is core's fit of the same folder.
  const StatsFit core_fit = fitStatsFromDataset({dir_.string()});
  ASSERT_GE(core_fit.stats.samples, 2);
  EXPECT_EQ(runScript("refit-stats\nexpect refit-stats " + std::to_string(core_fit.stats.samples) + "\n"), 0);
  EXPECT_NE(runScript("refit-stats\nexpect refit-stats " + std::to_string(core_fit.stats.samples + 1) + "\n"), 0)
      << "a wrong count must fail the script";
  ASSERT_TRUE(app_->refit().stats().has_value()) << app_->refit().error();
  const StatsFit& shown = *app_->refit().stats();
  EXPECT_DOUBLE_EQ(shown.stats.mu_w, core_fit.stats.mu_w);
  EXPECT_DOUBLE_EQ(shown.stats.sigma_w, core_fit.stats.sigma_w);
  EXPECT_DOUBLE_EQ(shown.stats.mu_d, core_fit.stats.mu_d);
  EXPECT_DOUBLE_EQ(shown.stats.sigma_d, core_fit.stats.sigma_d);
  EXPECT_EQ(shown.width_hist.counts, core_fit.width_hist.counts);
  EXPECT_EQ(shown.distance_hist.counts, core_fit.distance_hist.counts);

  // SVM: the k-fold result is color_validation's for the same samples and seed.
  ASSERT_EQ(runScript("refit-svm\n"), 0) << app_->refit().error();
  ASSERT_TRUE(app_->refit().svm().has_value());
  const RefitSettings& settings = app_->refit().settings();
  GatherOptions gather;
  gather.seed = settings.seed;
  const GatheredSamples gathered = gatherColorSamples({dir_.string()}, gather);
  const std::vector<ColorSample> samples = subsamplePerClass(gathered.samples, kMaxSamples / 2, settings.seed);
  const CrossValidation core_cv = crossValidate(samples, settings.svm, settings.folds, settings.seed);
  const SvmRefit& svm = *app_->refit().svm();
  EXPECT_EQ(svm.samples.size(), samples.size());
  EXPECT_EQ(svm.cv.folds, settings.folds);
  EXPECT_DOUBLE_EQ(svm.cv.confusion.accuracy(), core_cv.confusion.accuracy());
  EXPECT_EQ(svm.cv.confusion.tomato_as_tomato, core_cv.confusion.tomato_as_tomato);
  EXPECT_EQ(svm.cv.confusion.background_as_tomato, core_cv.confusion.background_as_tomato);
  EXPECT_EQ(svm.cv.confusion.total(), samples.size());
  EXPECT_GT(svm.cv.confusion.accuracy(), svm.cv.confusion.majorityRate()) << "the SVM learned nothing";

  // Both files, written atomically, load back as what the window holds.
  EXPECT_NE(runScript("refit-write-stats missing/stats.json\n"), 0) << "a missing folder must fail";
  ASSERT_EQ(runScript("refit-write-stats refit_stats.json\nrefit-write-svm refit_svm.yml\n"), 0)
      << app_->refit().error();
  const PeduncleStats loaded = loadStats((dir_ / "refit_stats.json").string());
  EXPECT_NEAR(loaded.mu_w, core_fit.stats.mu_w, 1e-9);
  EXPECT_NEAR(loaded.sigma_d, core_fit.stats.sigma_d, 1e-9);
  const ColorModel model = ColorModel::load((dir_ / "refit_svm.yml").string(), 0);
  ASSERT_TRUE(model.valid());
  for (const ColorSample& s : samples) ASSERT_EQ(model.predictExact(s.rgb), svm.model.predictExact(s.rgb));
  for (const auto& entry : fs::directory_iterator(dir_)) {
    const std::string name = entry.path().filename().string();
    EXPECT_EQ(name.find(".tmp"), std::string::npos) << "left-over temporary file " << name;
  }

  // Before/after: every target of the dataset's ground truth on both sides.
  int targets = 0;
  const std::vector<EvalScene> scenes = loadEvalScenes(dir_.string());
  ASSERT_EQ(scenes.size(), static_cast<std::size_t>(kScenes));
  for (const EvalScene& s : scenes) targets += static_cast<int>(s.gt.targets.size());
  ASSERT_EQ(runScript("refit-compare\nexpect refit-table all " + std::to_string(targets) + "\n"), 0)
      << app_->refit().error();
  const auto& c = app_->refit().comparison();
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->before.scenes.size(), scenes.size());
  EXPECT_EQ(c->after.scenes.size(), scenes.size());
  EXPECT_EQ(c->after_stats, (dir_ / "refit_stats.json").string());
  EXPECT_EQ(c->after_svm, (dir_ / "refit_svm.yml").string());
  EXPECT_EQ(c->before_stats, app_->config().stats_file);
  EXPECT_EQ(app_->refit().compareDone(), 2 * kScenes);
  // The same report core gives for the refit files, computed here as
  // `cutpoint eval --run` does.
  DetectorConfig refit_config = app_->config();
  refit_config.stats_file = c->after_stats;
  refit_config.svm_file = c->after_svm;
  const Detector detector = Detector::fromConfig(refit_config);
  std::vector<SceneScore> scores;
  for (const EvalScene& s : scenes) {
    auto cloud = std::make_shared<const Cloud>(loadCapture(s.cloud_file).cloud);
    std::vector<Eigen::Vector3d> points;
    for (const TargetTrace& t : detector.run(cloud, s.gt.up.cast<float>()).targets)
      if (t.accepted) points.push_back(t.cutting_point.cast<double>());
    scores.push_back(scoreScene(s.gt, points));
  }
  const EvalReport core_after = tallyScenes(std::move(scores), MatchRules{}, "core");
  for (std::size_t i = 0; i < EvalReport::kBins.size(); ++i) {
    EXPECT_EQ(c->after.bins[i].samples, core_after.bins[i].samples) << EvalReport::kBins[i];
    EXPECT_EQ(c->after.bins[i].detected, core_after.bins[i].detected) << EvalReport::kBins[i];
  }
}

// A capture with a labels file is scored on its labels, not its gt.json, in
// the statistics and in the before/after alike.
TEST_F(StudioRefitTest, LabelsWinOverGroundTruthInTheLoop) {
  const std::vector<EvalScene> scenes = loadEvalScenes(dir_.string());
  ASSERT_EQ(scenes.size(), static_cast<std::size_t>(kScenes));
  const EvalScene& first = scenes.front();
  ASSERT_GE(first.gt.targets.size(), 1u);
  const GroundTruthTarget& t = first.gt.targets.front();
  CaptureLabels labels;
  labels.capture = fs::path(first.cloud_file).filename().string();
  labels.up = first.gt.up;
  LabelledTarget target;
  target.fruit_top = LabelPoint{t.fruit_top, -1};
  for (const auto& p : t.peduncle_centerline) target.centerline.push_back(LabelPoint{p, -1});
  const Eigen::Vector3d mid = t.peduncle_centerline[t.peduncle_centerline.size() / 2];
  const Eigen::Vector3d across =
      first.gt.up.cross(t.peduncle_centerline.back() - t.peduncle_centerline.front()).normalized() *
      t.peduncle_radius_m;
  target.widths.push_back({LabelPoint{mid - across, -1}, LabelPoint{mid + across, -1}});
  target.cutting_point = LabelPoint{t.cutting_point, -1};
  labels.targets.push_back(target);
  saveLabels(labels, labelsPathForCapture(first.cloud_file));

  int targets = 1;  // the labelled one replaces the first capture's gt targets
  for (std::size_t i = 1; i < scenes.size(); ++i) targets += static_cast<int>(scenes[i].gt.targets.size());
  const StatsFit core_fit = fitStatsFromDataset({dir_.string()});
  ASSERT_EQ(core_fit.stats.samples, targets);
  EXPECT_EQ(runScript("refit-stats\nexpect refit-stats " + std::to_string(targets) +
                      "\nrefit-write-stats refit_stats.json\nrefit-compare\nexpect refit-table all " +
                      std::to_string(targets) + "\n"),
            0)
      << app_->refit().error();
  ASSERT_TRUE(app_->refit().comparison().has_value());
  EXPECT_EQ(app_->refit().comparison()->after.scenes.size(), scenes.size());
  EXPECT_EQ(app_->refit().comparison()->after_svm, app_->config().svm_file) << "no SVM refit: the current one";
}

TEST_F(StudioRefitTest, WindowDrawsHistogramBars) {
  ASSERT_EQ(runScript("refit-open\nwait 2\n"), 0);
  const std::size_t before_fit = countColor(app_->captureWindow(), kRefitHistogramColor);
  ASSERT_EQ(runScript("refit-stats\nwait 2\n"), 0) << app_->refit().error();
  const RgbImage shown = app_->captureWindow();
  const std::size_t bars = countColor(shown, kRefitHistogramColor);
  EXPECT_EQ(before_fit, 0u) << "histogram colour on screen before any fit";
  EXPECT_GT(bars, 200u) << "no histogram bars in the captured frame";

  // The Fig. 5 scatter: both sides of the decision boundary shaded at the
  // slice where the generated scenes have both classes.
  EXPECT_EQ(countColor(shown, kRefitTomatoShade), 0u) << "boundary drawn before any model";
  ASSERT_EQ(runScript("refit-svm\nwait 2\n"), 0) << app_->refit().error();
  const RgbImage scatter = app_->captureWindow();
  EXPECT_GT(countColor(scatter, kRefitTomatoShade), 100u) << "no tomato side of the boundary drawn";
  EXPECT_GT(countColor(scatter, kRefitBackgroundShade), 100u) << "no background side of the boundary drawn";

  app_->refitView().open = false;
  const RgbImage closed = app_->captureWindow();
  EXPECT_EQ(countColor(closed, kRefitHistogramColor), 0u) << "bars remain after closing";
  EXPECT_EQ(countColor(closed, kRefitTomatoShade), 0u) << "scatter remains after closing";
}

}  // namespace
}  // namespace cutpoint::studio
