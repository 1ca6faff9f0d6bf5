// The studio's Refit window state, without GUI types:
// refit mu/sigma from a dataset's labels and ground truth, cross-validate and
// train the colour SVM on a background thread, and re-run detection on every
// capture of the dataset with the current and with the refit files, scored
// into two Table 1 reports. Mirrors `cutpoint fit-stats`, `train-svm`, `eval --run`.
#pragma once
#include <atomic>
#include <cstdint>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cutpoint/eval/color_validation.h"
#include "cutpoint/eval/evaluation.h"
#include "cutpoint/eval/stats_fit.h"
#include "cutpoint/labels/color_samples.h"
#include "cutpoint/pipeline/color_model.h"
#include "cutpoint/pipeline/config.h"

namespace cutpoint::studio {

struct RefitSettings {
  int histogram_bins = 10;
  int folds = 5;
  std::size_t max_samples = 6000;  // both classes together, as train-svm's default
  std::uint64_t seed = 1;
  SvmTrainParams svm;
};

struct SvmRefit {
  GatheredSamples gathered;
  std::vector<ColorSample> samples;  // balanced subsample the model was trained on
  CrossValidation cv;
  ColorModel model;
};

struct RefitComparison {
  EvalReport before, after;
  std::string before_stats, before_svm, after_stats, after_svm;  // files each side ran with
};

class RefitSession {
 public:
  ~RefitSession();  // cancels a re-run and waits for running jobs
  void cancelCompare() { cancel_->store(true); }
  void setDataset(const std::string& folder);  // forgets results of another folder
  const std::string& dataset() const { return folder_; }
  RefitSettings& settings() { return settings_; }

  bool fitStats();  // synchronous (reads small JSON files); false with error() set
  void startSvm();  // background
  // Background: every capture with ground truth, once with `current` and once
  // with the written refit files (a side not refit keeps the current file).
  void startCompare(const DetectorConfig& current);
  void poll();     // collects finished jobs; call every frame
  bool waitAll();  // blocks until no job runs; false if one failed
  bool svmBusy() const { return svm_job_.valid(); }
  bool compareBusy() const { return compare_job_.valid(); }
  int compareDone() const { return progress_->load(); }
  int compareTotal() const { return total_->load(); }

  bool writeStats(const std::string& file);  // atomic; false with error() set
  bool writeSvm(const std::string& file);

  const std::optional<StatsFit>& stats() const { return stats_; }
  const std::optional<SvmRefit>& svm() const { return svm_; }
  const std::optional<RefitComparison>& comparison() const { return comparison_; }
  const std::string& statsFile() const { return stats_file_; }  // "" until written
  const std::string& svmFile() const { return svm_file_; }
  const std::string& error() const { return error_; }
  int svmGeneration() const { return svm_generation_; }  // bumps with every new model

 private:
  std::string folder_;
  RefitSettings settings_;
  std::optional<StatsFit> stats_;
  std::optional<SvmRefit> svm_;
  std::optional<RefitComparison> comparison_;
  std::string stats_file_, svm_file_, error_;
  int svm_generation_ = 0;
  std::future<SvmRefit> svm_job_;
  std::future<RefitComparison> compare_job_;
  // Shared with the worker, which may outlive a reset of this session's fields.
  std::shared_ptr<std::atomic<int>> progress_ = std::make_shared<std::atomic<int>>(0);
  std::shared_ptr<std::atomic<int>> total_ = std::make_shared<std::atomic<int>>(0);
  std::shared_ptr<std::atomic<bool>> cancel_ = std::make_shared<std::atomic<bool>>(false);
};

// Bars of the Refit window's histograms (a colour no other panel uses, so a
// captured frame shows whether they are drawn).
inline constexpr std::uint8_t kRefitHistogramColor[3] = {255, 120, 200};
// Scatter cells where the SVM answers tomato / background.
inline constexpr std::uint8_t kRefitTomatoShade[3] = {110, 25, 95};
inline constexpr std::uint8_t kRefitBackgroundShade[3] = {25, 80, 110};

// What the Refit window shows beyond the session (no GUI types).
struct RefitViewState {
  bool open = false;
  char stats_path[1024] = {};
  char svm_path[1024] = {};
  int blue_slice = 128;     // the scatter shows R vs G at this B
  int blue_slab = 32;       // samples within +-slab of the slice are drawn
  int boundary_cells = 48;  // per axis of the shaded decision grid
  // Decision grid cache: predictExact is an SVM evaluation per cell.
  int boundary_generation = -1, boundary_blue = -1;
  std::vector<std::uint8_t> boundary;  // cells row-major, G rows, R columns; 1 = tomato
};

// One capture to score: its ground truth from a `*.gt.json` (docs/format.md "Ground truth") or derived
// from a `*.labels.json` (the files the statistics fit reads, labels winning).
struct RefitScene {
  EvalScene scene;
  bool up_given = true;  // false: labels without an up; the capture's manifest, else the config, decides
};
// InputError when the folder has no ground truth or a file names no capture.
std::vector<RefitScene> refitScenes(const std::string& folder);

SvmRefit refitSvm(const std::string& folder, const RefitSettings& settings);
// Detection on every scene with `config`, scored as `cutpoint eval --run`
// does. `cancel` (may be null) stops it between scenes with an InputError.
EvalReport evaluateDataset(const std::vector<RefitScene>& scenes, const DetectorConfig& config,
                           const std::string& label, std::atomic<int>* progress,
                           const std::atomic<bool>* cancel = nullptr);

}  // namespace cutpoint::studio
