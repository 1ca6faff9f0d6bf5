#include "cutpoint/studio/refit.h"

#include <chrono>
#include <exception>
#include <filesystem>

#include "cutpoint/io/cloud_io.h"
#include "cutpoint/io/errors.h"
#include "cutpoint/labels/annotation.h"
#include "cutpoint/pipeline/detector.h"

namespace cutpoint::studio {
namespace fs = std::filesystem;

SvmRefit refitSvm(const std::string& folder, const RefitSettings& settings) {
  GatherOptions gather;
  gather.seed = settings.seed;
  SvmRefit r;
  r.gathered = gatherColorSamples({folder}, gather);
  // Balanced, half the budget per class, exactly as `cutpoint train-svm`.
  r.samples = subsamplePerClass(r.gathered.samples, settings.max_samples / 2, settings.seed);
  r.cv = crossValidate(r.samples, settings.svm, settings.folds, settings.seed);
  r.model = ColorModel::train(r.samples, settings.svm, 0);
  return r;
}

std::vector<RefitScene> refitScenes(const std::string& folder) {
  std::vector<RefitScene> scenes;
  for (const std::string& file : datasetLabelFiles({folder})) {
    RefitScene r;
    r.scene.gt_file = file;
    r.scene.gt = loadGroundTruthOrLabels(file);
    if (r.scene.gt.cloud.empty()) throw InputError(file, "names no capture to run on");
    const fs::path cloud(r.scene.gt.cloud);
    r.scene.cloud_file = (cloud.is_absolute() ? cloud : fs::path(file).parent_path() / cloud).string();
    r.scene.name = captureStem(r.scene.cloud_file);
    r.up_given = !isLabelsFile(file) || loadLabels(file).up.has_value();
    scenes.push_back(std::move(r));
  }
  return scenes;
}

EvalReport evaluateDataset(const std::vector<RefitScene>& scenes, const DetectorConfig& config,
                           const std::string& label, std::atomic<int>* progress, const std::atomic<bool>* cancel) {
  const Detector detector = Detector::fromConfig(config);
  std::vector<SceneScore> scores;
  for (const RefitScene& r : scenes) {
    if (cancel && cancel->load()) throw InputError(r.scene.gt_file, "re-run cancelled");
    const EvalScene& scene = r.scene;
    Capture capture = loadCapture(scene.cloud_file);
    // As the studio's own runs: the manifest's up beats the config's.
    Eigen::Vector3f up = capture.up ? *capture.up : config.up;
    if (r.up_given) up = scene.gt.up.cast<float>();
    auto cloud = std::make_shared<const Cloud>(std::move(capture.cloud));
    const Trace trace = detector.run(cloud, up.normalized());
    std::vector<Eigen::Vector3d> points;
    for (const TargetTrace& t : trace.targets)
      if (t.accepted) points.push_back(t.cutting_point.cast<double>());
    scores.push_back(scoreScene(scene.gt, points));
    scores.back().name = scene.name;
    scores.back().gt_file = scene.gt_file;
    if (progress) ++*progress;
  }
  return tallyScenes(std::move(scores), MatchRules{}, label);
}

RefitSession::~RefitSession() {
  cancel_->store(true);
  if (svm_job_.valid()) svm_job_.wait();
  if (compare_job_.valid()) compare_job_.wait();
}

void RefitSession::setDataset(const std::string& folder) {
  if (folder == folder_) return;
  waitAll();
  folder_ = folder;
  stats_.reset();
  svm_.reset();
  comparison_.reset();
  stats_file_.clear();
  svm_file_.clear();
  error_.clear();
}

bool RefitSession::fitStats() {
  try {
    StatsFitParams params;
    params.histogram_bins = settings_.histogram_bins;
    stats_ = fitStatsFromDataset({folder_}, params);
    error_.clear();
    return true;
  } catch (const std::exception& e) {
    error_ = std::string("stats: ") + e.what();
    return false;
  }
}

void RefitSession::startSvm() {
  if (svm_job_.valid() || folder_.empty()) return;
  error_.clear();
  svm_job_ = std::async(std::launch::async, refitSvm, folder_, settings_);
}

void RefitSession::startCompare(const DetectorConfig& current) {
  if (compare_job_.valid() || folder_.empty()) return;
  error_.clear();
  DetectorConfig refit = current;
  if (!stats_file_.empty()) refit.stats_file = stats_file_;
  if (!svm_file_.empty()) refit.svm_file = svm_file_;
  progress_->store(0);
  total_->store(0);
  cancel_->store(false);
  auto progress = progress_;
  auto total = total_;
  auto cancel = cancel_;
  compare_job_ = std::async(std::launch::async, [folder = folder_, current, refit, progress, total, cancel] {
    const std::vector<RefitScene> scenes = refitScenes(folder);
    total->store(static_cast<int>(2 * scenes.size()));
    RefitComparison c;
    c.before = evaluateDataset(scenes, current, "before (current files)", progress.get(), cancel.get());
    c.after = evaluateDataset(scenes, refit, "after (refit files)", progress.get(), cancel.get());
    c.before_stats = current.stats_file;
    c.before_svm = current.svm_file;
    c.after_stats = refit.stats_file;
    c.after_svm = refit.svm_file;
    return c;
  });
}

namespace {
template <typename T>
bool ready(const std::future<T>& f) {
  return f.valid() && f.wait_for(std::chrono::seconds(0)) == std::future_status::ready;
}
}  // namespace

void RefitSession::poll() {
  if (ready(svm_job_)) {
    try {
      svm_ = svm_job_.get();
      ++svm_generation_;
    } catch (const std::exception& e) {
      error_ = std::string("SVM: ") + e.what();
    }
  }
  if (ready(compare_job_)) {
    try {
      comparison_ = compare_job_.get();
    } catch (const std::exception& e) {
      error_ = std::string("re-run: ") + e.what();
    }
  }
}

bool RefitSession::waitAll() {
  if (svm_job_.valid()) svm_job_.wait();
  if (compare_job_.valid()) compare_job_.wait();
  const std::string before = error_;
  error_.clear();
  poll();
  const bool ok = error_.empty();
  if (ok) error_ = before;
  return ok;
}

bool RefitSession::writeStats(const std::string& file) {
  if (!stats_) {
    error_ = "stats: fit them first";
    return false;
  }
  try {
    saveStats(stats_->stats, file);
    stats_file_ = file;
    return true;
  } catch (const std::exception& e) {
    error_ = std::string("stats: ") + e.what();
    return false;
  }
}

bool RefitSession::writeSvm(const std::string& file) {
  if (!svm_) {
    error_ = "SVM: train it first";
    return false;
  }
  try {
    svm_->model.save(file);
    svm_file_ = file;
    return true;
  } catch (const std::exception& e) {
    error_ = std::string("SVM: ") + e.what();
    return false;
  }
}

}  // namespace cutpoint::studio
