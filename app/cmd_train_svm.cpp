// `cutpoint train-svm DATASET... --out FILE [--folds K] [--max-samples N]
// [--seed S] [--c C] [--gamma G]`: gathers colour samples (core/labels/color_samples.h),
// reports k-fold accuracy and the confusion matrix, trains the RGB SVM on all
// of them and writes the OpenCV model the detector reads (docs/format.md "Statistics and colour model").
// `cutpoint score-svm DATASET... [--svm FILE]`: how a model (the shipped one
// by default) separates ripe fruit from unripe fruit and everything else.
#include <array>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "cli_common.h"
#include "command.h"
#include "cutpoint/eval/color_validation.h"
#include "cutpoint/io/assets.h"
#include "cutpoint/labels/color_samples.h"
#include "cutpoint/pipeline/color_model.h"

namespace cutpoint::app {
namespace {

struct TrainSvmOptions {
  std::vector<std::string> datasets;
  std::string out;
  int folds = 5;
  std::size_t max_samples = 6000;  // both classes together; SVM training is O(n^2)
  std::uint64_t seed = 1;
  SvmTrainParams svm;
  GatherOptions gather;
  bool verbose = false;
};

std::string percent(double x) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(2) << 100.0 * x << " %";
  return o.str();
}

int runTrainSvm(TrainSvmOptions o) {
  o.gather.seed = o.seed;
  const GatheredSamples gathered = gatherColorSamples(o.datasets, o.gather);
  std::size_t tomato = 0;
  for (const auto& s : gathered.samples) tomato += s.tomato ? 1 : 0;
  std::cout << "Gathered " << gathered.samples.size() << " colour samples (" << tomato << " tomato, "
            << gathered.samples.size() - tomato << " background) from " << gathered.sources.size() << " sources\n";
  if (o.verbose) {
    for (const auto& s : gathered.sources)
      std::cout << "  " << s.file << " [" << s.kind << "]: " << s.tomato << " tomato, " << s.background
                << " background\n";
    for (const auto& n : gathered.notes) std::cout << "  skipped " << n << "\n";
  }
  // Balanced: half of the budget per class, so a frame that is 95 % leaves
  // does not teach the SVM to answer "background" everywhere.
  const std::vector<ColorSample> samples = subsamplePerClass(gathered.samples, o.max_samples / 2, o.seed);
  std::size_t used_tomato = 0;
  for (const auto& s : samples) used_tomato += s.tomato ? 1 : 0;
  std::cout << "Training on " << samples.size() << " (" << used_tomato << " tomato, " << samples.size() - used_tomato
            << " background; seed " << o.seed << "), C = " << o.svm.c << ", gamma = " << o.svm.gamma << "\n";

  const CrossValidation cv = crossValidate(samples, o.svm, o.folds, o.seed);
  std::cout << o.folds << "-fold cross-validation: accuracy " << percent(cv.confusion.accuracy()) << " (folds:";
  for (double a : cv.fold_accuracy) std::cout << " " << percent(a);
  std::cout << ")\n" << confusionText(cv.confusion);

  const ColorModel model = ColorModel::train(samples, o.svm, 0);
  const ConfusionMatrix all = scoreColorModel(model, gathered.samples);
  std::cout << "Final model on all " << gathered.samples.size() << " gathered samples (not held out):\n"
            << confusionText(all);
  model.save(o.out);
  std::cout << "Wrote " << o.out << "\n";
  return 0;
}

std::vector<int> parseLabelList(const std::string& text) {
  std::vector<int> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    std::size_t used = 0;
    int v = -1;
    try {
      v = std::stoi(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != item.size() || v < 0 || v > 65535)
      throw CLI::ValidationError("label list", "'" + item + "' is not a label number 0..65535");
    out.push_back(v);
  }
  return out;
}

// The options that say what a sample is, shared by train-svm and score-svm.
struct SampleClassOptions {
  std::array<std::string, 4> lists{"2", "", "2", ""};  // point tomato/skip, image tomato/skip
  void add(CLI::App* cmd, GatherOptions& gather) {
    cmd->add_option("--max-per-source", gather.max_per_source_per_class,
                    "Samples kept per class from each file before balancing (0 = all)")
        ->type_name("N")
        ->capture_default_str();
    cmd->add_option("--tomato-labels", lists[0], "Per-point cloud labels that are tomato (comma list)")
        ->type_name("LIST")
        ->capture_default_str();
    cmd->add_option("--skip-labels", lists[1], "Per-point cloud labels used as neither class")->type_name("LIST");
    cmd->add_option("--image-tomato-labels", lists[2], "label.png values that are tomato")
        ->type_name("LIST")
        ->capture_default_str();
    cmd->add_option("--image-skip-labels", lists[3], "label.png values used as neither class")->type_name("LIST");
    cmd->add_option("--ripe-red-excess", gather.ripe.min_red_excess,
                    "Only fruit samples with R - max(G,B) >= N (0..255) are tomato, the other fruit are background "
                    "(ripe fruit is what a harvester wants; 40 suits the real frames); -1 = every fruit sample")
        ->type_name("N")
        ->check(CLI::Range(-1, 255))
        ->capture_default_str();
  }
  void apply(GatherOptions& gather) const {
    gather.point_classes.tomato = parseLabelList(lists[0]);
    gather.point_classes.skip = parseLabelList(lists[1]);
    gather.image_classes.tomato = parseLabelList(lists[2]);
    gather.image_classes.skip = parseLabelList(lists[3]);
  }
};

struct ScoreSvmOptions {
  std::vector<std::string> datasets;
  std::string svm = "svm.yml";
  GatherOptions gather;
};

// One row per kind of sample: how many the model calls tomato.
int runScoreSvm(ScoreSvmOptions o) {
  const std::string model_file = resolveAsset(o.svm);
  const ColorModel model = ColorModel::load(model_file, 0);
  const GatheredSamples gathered = gatherColorSamples(o.datasets, o.gather);
  struct Row {
    const char* name;
    std::size_t samples = 0, called_tomato = 0;
  } rows[3] = {
      {o.gather.ripe.enabled() ? "tomato (ripe fruit)" : "tomato (all fruit)"}, {"unripe fruit"}, {"everything else"}};
  for (const ColorSample& c : gathered.samples) {
    Row& r = rows[c.tomato ? 0 : c.unripe_fruit ? 1 : 2];
    ++r.samples;
    r.called_tomato += model.predictExact(c.rgb) ? 1 : 0;
  }
  std::cout << "Model " << model_file << " on " << gathered.samples.size() << " samples from "
            << gathered.sources.size() << " sources";
  if (o.gather.ripe.enabled()) std::cout << "; fruit is ripe when R - max(G,B) >= " << o.gather.ripe.min_red_excess;
  std::cout << "\n"
            << std::left << std::setw(22) << "samples" << std::right << std::setw(10) << "count" << std::setw(16)
            << "called tomato\n";
  for (const Row& r : rows) {
    if (r.samples == 0 && &r == &rows[1]) continue;  // no ripe rule: no unripe class
    std::cout << std::left << std::setw(22) << r.name << std::right << std::setw(10) << r.samples << std::setw(15)
              << (r.samples ? percent(double(r.called_tomato) / double(r.samples)) : std::string("-")) << "\n";
  }
  const ConfusionMatrix m = scoreColorModel(model, gathered.samples);
  std::cout << confusionText(m);
  return 0;
}

const CommandRegistrar kRegistrar("train-svm", 61, [](CLI::App& root, int& exit_code) {
  auto o = std::make_shared<TrainSvmOptions>();
  auto classes = std::make_shared<SampleClassOptions>();
  CLI::App* cmd = root.add_subcommand("train-svm", "Train the RGB colour SVM from labelled colour samples");
  cmd->add_option("DATASET", o->datasets,
                  "Folders (recursive), *.labels.json, labelled clouds, or colour images with a label image")
      ->type_name("PATH...")
      ->required();
  cmd->add_option("--out", o->out, "OpenCV SVM model to write (YAML/XML)")->type_name("FILE")->required();
  cmd->add_option("--folds", o->folds, "Cross-validation folds")
      ->type_name("N")
      ->check(CLI::Range(2, 100))
      ->capture_default_str();
  cmd->add_option("--max-samples", o->max_samples, "Training samples, split evenly between the classes")
      ->type_name("N")
      ->check(CLI::Range(std::size_t{4}, std::size_t{1000000}))
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "Seed of every random draw")->type_name("N")->capture_default_str();
  cmd->add_option("--c", o->svm.c, "SVM soft-margin penalty C")
      ->type_name("C")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--gamma", o->svm.gamma, "RBF kernel gamma, in (0..255 RGB)^-2")
      ->type_name("GAMMA")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  classes->add(cmd, o->gather);
  cmd->add_flag("-v,--verbose", o->verbose, "List every source and every skipped input");
  cmd->callback([o, classes, &exit_code] {
    classes->apply(o->gather);
    exit_code = runTrainSvm(*o);
  });
});

const CommandRegistrar kScoreRegistrar("score-svm", 62, [](CLI::App& root, int& exit_code) {
  auto o = std::make_shared<ScoreSvmOptions>();
  auto classes = std::make_shared<SampleClassOptions>();
  CLI::App* cmd =
      root.add_subcommand("score-svm", "How a colour model separates ripe fruit from unripe fruit and the rest");
  cmd->add_option("DATASET", o->datasets,
                  "Folders (recursive), *.labels.json, labelled clouds, or colour images with a label image")
      ->type_name("PATH...")
      ->required();
  cmd->add_option("--svm", o->svm, "OpenCV SVM model to score (relative names resolve against assets/)")
      ->type_name("FILE")
      ->capture_default_str();
  classes->add(cmd, o->gather);
  cmd->callback([o, classes, &exit_code] {
    classes->apply(o->gather);
    exit_code = runScoreSvm(*o);
  });
});

}  // namespace
}  // namespace cutpoint::app
