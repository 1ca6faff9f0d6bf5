// `cutpoint eval GT_DIR [--pred DIR | --run]`: scores detections against
// ground truth as the paper's Table 1 (core/eval/evaluation.h has the rules):
// one table with a row per method, a short summary of the misses by reason,
// and the full per-scene list in --csv. With --run it runs the methods itself
// over the set, every scene loaded once, --jobs scenes at a time.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include "cli_common.h"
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
  std::string gt_dir, pred_dir, methods = "all", config_file, stats_file, svm_file;
  std::string csv_file, md_file, out_pred_dir;
  bool run = false, all_scenes = false;
  int jobs = 0;
  std::size_t examples = 3;
};

// A bar redrawn in place when stderr is a terminal; otherwise a plain line
// every `kPlainLineEvery`-th of the set, so logs stay short.
class Progress {
 public:
  explicit Progress(std::size_t total) : total_(total), tty_(isatty(userStderrFd()) != 0) {}
  void done(const std::string& scene) {
    ++done_;
    char line[160];
    if (tty_) {
      const int filled = static_cast<int>(kBarWidth * done_ / total_);
      std::snprintf(line, sizeof line, "\r[%s%s] %zu/%zu %-24.24s", std::string(filled, '#').c_str(),
                    std::string(kBarWidth - filled, '.').c_str(), done_, total_, scene.c_str());
      std::cerr << line << (done_ == total_ ? "\n" : "") << std::flush;
    } else {
      const std::size_t step = std::max<std::size_t>(1, total_ / kPlainLineEvery);
      if (done_ % step == 0 || done_ == total_)
        std::cerr << "eval: " << done_ << "/" << total_ << " scenes (last " << scene << ")\n";
    }
  }

 private:
  static constexpr int kBarWidth = 40;
  static constexpr std::size_t kPlainLineEvery = 10;
  std::size_t total_, done_ = 0;
  bool tty_;
};

// A method Table 1 has a row for.
struct Method {
  std::string name;   // as in --method
  std::string label;  // the row's title
};

const std::vector<std::string> kMethodNames{"proposed", "paper", "layers"};

std::string methodLabel(const std::string& name) {
  return name == "layers" ? "layers [20]" : name == "paper" ? "paper" : "proposed";
}

// --method: a comma list, or "all" = proposed, paper when its settings differ
// from proposed, layers.
std::vector<Method> parseMethods(const std::string& text, bool paper_differs) {
  std::vector<Method> methods;
  if (text == "all") {
    for (const std::string& name : kMethodNames)
      if (name != "paper" || paper_differs) methods.push_back({name, methodLabel(name)});
    return methods;
  }
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (std::find(kMethodNames.begin(), kMethodNames.end(), item) == kMethodNames.end())
      throw InputError("--method", "unknown method '" + item + "' (a comma list of proposed, paper, layers; or all)");
    if (std::none_of(methods.begin(), methods.end(), [&](const Method& m) { return m.name == item; }))
      methods.push_back({item, methodLabel(item)});
  }
  if (methods.empty()) throw InputError("--method", "names no method");
  return methods;
}

std::string rejection(const Eigen::Vector3f& top, const std::string& reason) {
  char where[96];
  std::snprintf(where, sizeof where, "rejected fruit top (%.3f, %.3f, %.3f): ", top.x(), top.y(), top.z());
  return where + reason;
}

// One method's result on one scene, as SceneScore wants it.
struct MethodRun {
  std::vector<Eigen::Vector3d> points;
  std::vector<SceneScore::Rejection> rejections;
  std::vector<SceneScore::FoundCluster> clusters;
  std::vector<std::string> notes;
  std::string written;  // detect JSON written to --out-pred, if any
};

template <class Targets>
MethodRun collect(const Targets& targets) {
  MethodRun run;
  for (const auto& t : targets) {
    if (t.accepted) {
      run.points.push_back(t.cutting_point.template cast<double>());
    } else {
      run.rejections.push_back({t.fruit_top.template cast<double>(), t.reason});
      run.notes.push_back(rejection(t.fruit_top, t.reason));
    }
  }
  return run;
}

// What each of the trace's fruit clusters holds: its top and its sparse
// voxels' centres, for missReason.
std::vector<SceneScore::FoundCluster> foundClusters(const Trace& trace) {
  std::vector<SceneScore::FoundCluster> out;
  for (const TomatoCluster& cluster : trace.clusters) {
    SceneScore::FoundCluster c;
    c.fruit_top = cluster.fruit_top.cast<double>();
    c.voxel_size = trace.sparse.voxelSize();
    for (int v : cluster.sparse_voxels) c.voxel_centers.push_back(trace.sparse.center(v).cast<double>());
    out.push_back(std::move(c));
  }
  return out;
}

struct Detectors {
  std::unique_ptr<Detector> proposed, paper;
  bool paper_same = false;  // paper settings equal proposed's: reuse its trace
};

std::vector<SceneScore> runScene(const EvalScene& scene, const std::vector<Method>& methods, const Detectors& d,
                                 const EvalOptions& o) {
  Capture capture = loadCapture(scene.cloud_file);
  auto cloud = std::make_shared<const Cloud>(std::move(capture.cloud));
  const Eigen::Vector3f up = scene.gt.up.cast<float>();
  const std::string input = fs::path(scene.cloud_file).filename().string();
  std::optional<Trace> proposed, paper;
  auto proposedTrace = [&]() -> const Trace& {
    if (!proposed) proposed = d.proposed->run(cloud, up);
    return *proposed;
  };
  auto paperTrace = [&]() -> const Trace& {
    if (d.paper_same) return proposedTrace();
    if (!paper) paper = d.paper->run(cloud, up);
    return *paper;
  };
  const std::vector<int> fruit_points = fruitPointsInView(scene.gt, cloud->points);
  const std::vector<double> window_seen = peduncleWindowSeen(scene.gt, *cloud);
  std::vector<SceneScore> scores;
  for (const Method& m : methods) {
    MethodRun run;
    std::string json;
    if (m.name == "layers") {
      // The previous method [20] shares steps 1-3 with the paper's method.
      const Trace& trace = paperTrace();
      const LayersResult layers = runLayersBaseline(trace);
      run = collect(layers.targets);
      run.clusters = foundClusters(trace);
      if (!o.out_pred_dir.empty()) json = layersDetectionJson(trace, layers, input);
    } else {
      const Trace& trace = m.name == "paper" ? paperTrace() : proposedTrace();
      run = collect(trace.targets);
      run.clusters = foundClusters(trace);
      if (!o.out_pred_dir.empty()) json = detectionJson(trace, input);
    }
    SceneScore s = scoreScene(scene.gt, run.points);
    if (!o.out_pred_dir.empty()) {
      s.prediction_file = (fs::path(o.out_pred_dir) / m.name / (scene.name + ".json")).string();
      writeFileAtomic(s.prediction_file, json);
    }
    s.rejections = std::move(run.rejections);
    s.clusters = std::move(run.clusters);
    s.target_fruit_points = fruit_points;
    s.target_window_seen = window_seen;
    s.notes = std::move(run.notes);
    scores.push_back(std::move(s));
  }
  return scores;
}

// scores[method][scene]
std::vector<std::vector<SceneScore>> runAll(const std::vector<EvalScene>& scenes, const std::vector<Method>& methods,
                                            const Detectors& detectors, const EvalOptions& o) {
  std::vector<std::vector<SceneScore>> per_scene(scenes.size());
  Progress progress(scenes.size());
  runOrdered(
      scenes.size(), resolveJobs(o.jobs),
      [&](std::size_t i) { per_scene[i] = runScene(scenes[i], methods, detectors, o); },
      [&](std::size_t i) { progress.done(scenes[i].name); },
      [](std::size_t, const std::exception_ptr&) { return false; });
  std::vector<std::vector<SceneScore>> scores(methods.size());
  for (auto& scene : per_scene)
    for (std::size_t m = 0; m < methods.size(); ++m) scores[m].push_back(std::move(scene[m]));
  return scores;
}

std::vector<SceneScore> scorePredictions(const std::vector<EvalScene>& scenes, const std::string& pred_dir) {
  std::error_code ec;
  if (!fs::exists(pred_dir, ec)) throw InputError(pred_dir, "no such folder");
  if (!fs::is_directory(pred_dir, ec)) throw InputError(pred_dir, "not a folder");
  bool any_json = false;
  for (const auto& entry : fs::directory_iterator(pred_dir, ec))
    if (entry.path().extension() == ".json") any_json = true;
  if (ec) throw InputError(pred_dir, "cannot list the folder: " + ec.message());
  if (!any_json) throw InputError(pred_dir, "holds no prediction (<scene>.json from `cutpoint detect`)");
  std::vector<SceneScore> scores;
  std::size_t found = 0;
  for (const EvalScene& scene : scenes) {
    const std::string file = (fs::path(pred_dir) / (scene.name + ".json")).string();
    const bool missing = !fs::exists(file, ec);
    scores.push_back(scoreScene(scene.gt, missing ? std::vector<Eigen::Vector3d>{} : loadPredictedPoints(file)));
    scores.back().prediction_file = file;
    scores.back().prediction_missing = missing;
    if (!missing) ++found;
  }
  if (found == 0)
    throw InputError(pred_dir, "holds a prediction for none of the " + std::to_string(scenes.size()) +
                                   " scenes (expected e.g. " + scenes.front().name + ".json)");
  for (const SceneScore& s : scores)
    if (s.prediction_missing) std::cerr << "warning: " << s.prediction_file << ": no prediction file; scored as none\n";
  return scores;
}

int runEval(const EvalOptions& o) {
  if (o.run == !o.pred_dir.empty()) throw InputError("eval", "give exactly one of --pred DIR and --run");
  if (!o.run && o.methods != "all") throw InputError("--method", "needs --run (--pred scores one folder)");
  const std::vector<EvalScene> scenes = loadEvalScenes(o.gt_dir);
  std::vector<Method> methods;
  std::vector<std::vector<SceneScore>> scores;
  if (o.run) {
    for (const EvalScene& scene : scenes) {  // fail before a long run, not in the middle of it
      std::error_code ec;
      if (scene.cloud_file.empty()) throw InputError(scene.gt_file, "names no 'cloud' to run on");
      if (!fs::exists(scene.cloud_file, ec))
        throw InputError(scene.cloud_file, "no such file (named by " + scene.gt_file + ")");
    }
    DetectorConfig proposed = o.config_file.empty() ? DetectorConfig{} : loadConfig(o.config_file);
    DetectorConfig paper = paperMethodConfig();
    for (DetectorConfig* c : {&proposed, &paper}) {
      if (!o.stats_file.empty()) c->stats_file = o.stats_file;
      if (!o.svm_file.empty()) c->svm_file = o.svm_file;
    }
    Detectors detectors;
    detectors.paper_same = configToJsonText(proposed) == configToJsonText(paper);
    methods = parseMethods(o.methods, !detectors.paper_same);
    detectors.proposed = std::make_unique<Detector>(Detector::fromConfig(proposed));
    if (!detectors.paper_same) detectors.paper = std::make_unique<Detector>(Detector::fromConfig(paper));
    if (!o.out_pred_dir.empty())
      for (const Method& m : methods) prepareOutputFolder((fs::path(o.out_pred_dir) / m.name).string());
    for (const std::string& f : {o.csv_file, o.md_file})
      if (!f.empty()) prepareParentFolder(f);
    scores = runAll(scenes, methods, detectors, o);
  } else {
    for (const std::string& f : {o.csv_file, o.md_file})
      if (!f.empty()) prepareParentFolder(f);
    methods.push_back({"pred", "predictions in " + o.pred_dir});
    scores.push_back(scorePredictions(scenes, o.pred_dir));
  }
  std::vector<EvalReport> reports;
  for (std::size_t m = 0; m < methods.size(); ++m) {
    for (std::size_t i = 0; i < scenes.size(); ++i) {
      scores[m][i].name = scenes[i].name;
      scores[m][i].gt_file = scenes[i].gt_file;
    }
    reports.push_back(tallyScenes(std::move(scores[m]), MatchRules{}, methods[m].label));
  }
  const std::string title = std::to_string(scenes.size()) + " scenes in " + o.gt_dir + (o.run ? " (--run)" : "");
  if (!o.csv_file.empty()) writeFileAtomic(o.csv_file, sceneListCsv(reports));
  if (!o.md_file.empty()) writeFileAtomic(o.md_file, table1Markdown(reports, title, o.examples));
  std::cout << table1Text(reports, title, o.examples);
  if (o.all_scenes)
    for (const EvalReport& r : reports) std::cout << "\n" << reportText(r, true);
  return kExitOk;
}

const CommandRegistrar kRegistrar("eval", 40, [](CLI::App& root, int& exit_code) {
  auto o = std::make_shared<EvalOptions>();
  CLI::App* cmd = root.add_subcommand("eval", "Score detections against ground truth as the paper's Table 1");
  cmd->add_option("GT_DIR", o->gt_dir, "Folder of <scene>.gt.json files beside their clouds")
      ->type_name(kDir)
      ->required();
  auto* pred =
      cmd->add_option("--pred", o->pred_dir, "Folder of <scene>.json outputs of `cutpoint detect`")->type_name(kDir);
  auto* run = cmd->add_flag("--run", o->run, "Run the methods on every scene's cloud instead");
  pred->excludes(run);
  cmd->add_option("--method", o->methods,
                  "With --run: comma list of proposed, paper (the paper's settings), layers (the previous "
                  "method [20]); default all (paper only when it differs from proposed)")
      ->type_name("LIST")
      ->needs(run);
  cmd->add_option("--config", o->config_file, "Detector config JSON for the proposed method")
      ->type_name(kFile)
      ->needs(run);
  cmd->add_option("--stats", o->stats_file, "Peduncle statistics JSON (every method)")->type_name(kFile)->needs(run);
  cmd->add_option("--svm", o->svm_file, "Colour SVM model (every method)")->type_name(kFile)->needs(run);
  cmd->add_option("--jobs,-j", o->jobs, "Scenes run at once with --run (default: every core)")
      ->type_name(kN)
      ->check(CLI::PositiveNumber)
      ->needs(run);
  cmd->add_option("--csv", o->csv_file, "Write every scene of every method here (a row per target and per point)")
      ->type_name(kFile);
  cmd->add_option("--md", o->md_file, "Also write the table and the miss summary as Markdown here")->type_name(kFile);
  cmd->add_option("--out-pred", o->out_pred_dir, "With --run: write each scene's detect JSON to DIR/<method>/")
      ->type_name(kDir)
      ->needs(run);
  cmd->add_option("--examples", o->examples, "Example scenes listed per miss reason")
      ->type_name(kN)
      ->capture_default_str();
  cmd->add_flag("--all-scenes", o->all_scenes, "Also list every scene of every method on stdout");
  cmd->callback([o, &exit_code] { exit_code = runEval(*o); });
});

}  // namespace
}  // namespace cutpoint::app
