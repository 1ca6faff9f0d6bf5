// `cutpoint eval GT_DIR [--pred DIR | --run]`: scores detections against
// ground truth as the paper's Table 1 (core/eval/evaluation.h has the rules).
// With --run it runs the proposed detector or the layers baseline itself over
// the set, one scene per worker thread.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <memory>
#include <mutex>
#include <thread>

#include "command.h"
#include "cutpoint/eval/evaluation.h"
#include "cutpoint/io/atomic_file.h"
#include "cutpoint/io/cloud_io.h"
#include "cutpoint/io/errors.h"
#include "cutpoint/pipeline/config.h"
#include "cutpoint/pipeline/detector.h"
#include "cutpoint/pipeline/layers_baseline.h"

namespace cutpoint::app {
namespace {
namespace fs = std::filesystem;

struct EvalOptions {
  std::string gt_dir, pred_dir, method = "proposed", config_file, stats_file, svm_file;
  std::string csv_file, md_file, out_pred_dir;
  bool run = false, all_scenes = false;
  int jobs = 0;
};

// A bar redrawn in place when stderr is a terminal; otherwise a plain line
// every `kPlainLineEvery`-th of the set, so logs stay short.
class Progress {
 public:
  explicit Progress(std::size_t total) : total_(total), tty_(isatty(fileno(stderr)) != 0) {}
  void done(const std::string& scene) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++done_;
    if (tty_) {
      const int filled = static_cast<int>(kBarWidth * done_ / total_);
      std::fprintf(stderr, "\r[%s%s] %zu/%zu %-24.24s", std::string(filled, '#').c_str(),
                   std::string(kBarWidth - filled, '.').c_str(), done_, total_, scene.c_str());
      if (done_ == total_) std::fputc('\n', stderr);
    } else {
      const std::size_t step = std::max<std::size_t>(1, total_ / kPlainLineEvery);
      if (done_ % step == 0 || done_ == total_)
        std::fprintf(stderr, "eval: %zu/%zu scenes (last %s)\n", done_, total_, scene.c_str());
    }
    std::fflush(stderr);
  }

 private:
  static constexpr int kBarWidth = 40;
  static constexpr std::size_t kPlainLineEvery = 10;
  std::mutex mutex_;
  std::size_t total_, done_ = 0;
  bool tty_;
};

struct SceneRun {
  std::vector<Eigen::Vector3d> points;  // reported cutting points
  std::vector<std::string> rejections;  // "rejected fruit at (x, y, z): reason"
  std::string written;                  // detect JSON written to --out-pred, if any
};

std::string rejection(const Eigen::Vector3f& top, const std::string& reason) {
  char where[96];
  std::snprintf(where, sizeof where, "rejected fruit top (%.3f, %.3f, %.3f): ", top.x(), top.y(), top.z());
  return where + reason;
}

// Runs the chosen method on one scene and writes its detect JSON to
// --out-pred if set.
SceneRun detectScene(const EvalScene& scene, const Detector& detector, const EvalOptions& o) {
  Capture capture = loadCapture(scene.cloud_file);
  auto cloud = std::make_shared<const Cloud>(std::move(capture.cloud));
  const Trace trace = detector.run(cloud, scene.gt.up.cast<float>());
  SceneRun run;
  std::string json_text;
  const std::string input = fs::path(scene.cloud_file).filename().string();
  if (o.method == "layers") {
    const LayersResult layers = runLayersBaseline(trace);
    for (const LayersTarget& t : layers.targets) {
      if (t.accepted)
        run.points.push_back(t.cutting_point.cast<double>());
      else
        run.rejections.push_back(rejection(t.fruit_top, t.reason));
    }
    if (!o.out_pred_dir.empty()) json_text = layersDetectionJson(trace, layers, input);
  } else {
    for (const TargetTrace& t : trace.targets) {
      if (t.accepted)
        run.points.push_back(t.cutting_point.cast<double>());
      else
        run.rejections.push_back(rejection(t.fruit_top, t.reason));
    }
    if (!o.out_pred_dir.empty()) json_text = detectionJson(trace, input);
  }
  if (!o.out_pred_dir.empty()) {
    run.written = (fs::path(o.out_pred_dir) / (scene.name + ".json")).string();
    writeFileAtomic(run.written, json_text);
  }
  return run;
}

std::vector<SceneScore> runAll(const std::vector<EvalScene>& scenes, const EvalOptions& o) {
  // Fail before a long run, not in the middle of it.
  for (const EvalScene& scene : scenes) {
    std::error_code ec;
    if (scene.cloud_file.empty()) throw InputError(scene.gt_file, "names no 'cloud' to run on");
    if (!fs::exists(scene.cloud_file, ec))
      throw InputError(scene.cloud_file, "no such file (named by " + scene.gt_file + ")");
  }
  DetectorConfig config = o.config_file.empty() ? DetectorConfig{} : loadConfig(o.config_file);
  if (!o.stats_file.empty()) config.stats_file = o.stats_file;
  if (!o.svm_file.empty()) config.svm_file = o.svm_file;
  const Detector detector = Detector::fromConfig(config);
  if (!o.out_pred_dir.empty()) {
    std::error_code ec;
    fs::create_directories(o.out_pred_dir, ec);
    if (ec) throw InputError(o.out_pred_dir, "cannot create the folder: " + ec.message());
  }
  std::vector<SceneScore> scores(scenes.size());
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  Progress progress(scenes.size());
  auto worker = [&] {
    for (std::size_t i; !failed && (i = next++) < scenes.size();) {
      try {
        SceneRun run = detectScene(scenes[i], detector, o);
        scores[i] = scoreScene(scenes[i].gt, run.points);
        scores[i].prediction_file = run.written;
        scores[i].notes = std::move(run.rejections);
        progress.done(scenes[i].name);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        failed = true;
      }
    }
  };
  const int jobs = std::max(1, std::min<int>(o.jobs, static_cast<int>(scenes.size())));
  std::vector<std::thread> threads;
  for (int j = 0; j < jobs; ++j) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  if (error) std::rethrow_exception(error);
  return scores;
}

std::vector<SceneScore> scorePredictions(const std::vector<EvalScene>& scenes, const std::string& pred_dir) {
  std::error_code ec;
  if (!fs::is_directory(pred_dir, ec)) throw InputError(pred_dir, "not a folder");
  std::vector<SceneScore> scores;
  for (const EvalScene& scene : scenes) {
    const std::string file = (fs::path(pred_dir) / (scene.name + ".json")).string();
    const bool missing = !fs::exists(file, ec);
    scores.push_back(scoreScene(scene.gt, missing ? std::vector<Eigen::Vector3d>{} : loadPredictedPoints(file)));
    scores.back().prediction_file = file;
    scores.back().prediction_missing = missing;
    if (missing) std::cerr << "warning: " << file << ": no prediction file; scored as no detections\n";
  }
  return scores;
}

int runEval(const EvalOptions& o) {
  if (o.run == !o.pred_dir.empty()) throw CLI::ValidationError("eval", "give exactly one of --pred DIR and --run");
  const std::vector<EvalScene> scenes = loadEvalScenes(o.gt_dir);
  std::vector<SceneScore> scores = o.run ? runAll(scenes, o) : scorePredictions(scenes, o.pred_dir);
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    scores[i].name = scenes[i].name;
    scores[i].gt_file = scenes[i].gt_file;
  }
  const std::string label = o.run ? (o.method == "layers" ? "layers baseline [20] (--run)" : "proposed method (--run)")
                                  : "predictions in " + o.pred_dir;
  const EvalReport report = tallyScenes(std::move(scores), MatchRules{}, label);
  if (!o.csv_file.empty()) writeReportCsv(report, o.csv_file);
  if (!o.md_file.empty()) writeReportMarkdown(report, o.md_file);
  std::cout << reportText(report, o.all_scenes);
  return 0;
}

const CommandRegistrar kRegistrar("eval", 40, [](CLI::App& root, int& exit_code) {
  auto o = std::make_shared<EvalOptions>();
  o->jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  CLI::App* cmd = root.add_subcommand("eval", "Score detections against ground truth as the paper's Table 1");
  cmd->add_option("GT_DIR", o->gt_dir, "Folder of <scene>.gt.json files beside their clouds")->required();
  auto* pred = cmd->add_option("--pred", o->pred_dir, "Folder of <scene>.json outputs of `cutpoint detect`");
  auto* run = cmd->add_flag("--run", o->run, "Run the detector on every scene's cloud instead");
  pred->excludes(run);
  cmd->add_option("--method", o->method, "With --run: proposed (DAG) or layers (the previous method [20])")
      ->check(CLI::IsMember({"proposed", "layers"}))
      ->needs(run);
  cmd->add_option("--config", o->config_file, "Detector config JSON")->needs(run);
  cmd->add_option("--stats", o->stats_file, "Peduncle statistics JSON")->needs(run);
  cmd->add_option("--svm", o->svm_file, "Colour SVM model")->needs(run);
  cmd->add_option("--jobs", o->jobs, "Worker threads for --run (default: all cores)")
      ->check(CLI::PositiveNumber)
      ->needs(run);
  cmd->add_option("--csv", o->csv_file, "Also write Table 1 as CSV here");
  cmd->add_option("--md", o->md_file, "Also write Table 1 and every scene as Markdown here");
  cmd->add_option("--out-pred", o->out_pred_dir, "With --run: write each scene's detect JSON here")->needs(run);
  cmd->add_flag("--all-scenes", o->all_scenes, "List every scene on stdout, not only those with errors");
  cmd->callback([o, &exit_code] { exit_code = runEval(*o); });
});

}  // namespace
}  // namespace cutpoint::app
