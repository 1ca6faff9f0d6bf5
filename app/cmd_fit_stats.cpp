// `cutpoint fit-stats DATASET... --out FILE [--hist] [--bins N]`: refits mu_w,
// sigma_w, mu_d, sigma_d of eq. (1) from every *.labels.json and *.gt.json
// under DATASET (core/eval/stats_fit.h) and writes the statistics file
// (docs/format.md "Statistics and colour model").
#include <iostream>
#include <memory>

#include "cli_common.h"
#include "command.h"
#include "cutpoint/eval/stats_fit.h"
#include "cutpoint/pipeline/peduncle_stats.h"

namespace cutpoint::app {
namespace {

struct FitStatsOptions {
  std::vector<std::string> datasets;
  std::string out;
  bool histograms = false;
  StatsFitParams params;
};

int runFitStats(const FitStatsOptions& o) {
  const StatsFit fit = fitStatsFromDataset(o.datasets, o.params);
  std::cout << statsFitReport(fit, o.histograms);
  saveStats(fit.stats, o.out);
  std::cout << "Wrote " << o.out << "\n";
  return 0;
}

const CommandRegistrar kRegistrar("fit-stats", 60, [](CLI::App& root, int& exit_code) {
  auto o = std::make_shared<FitStatsOptions>();
  CLI::App* cmd =
      root.add_subcommand("fit-stats", "Refit the peduncle width/distance statistics from labels and ground truth");
  cmd->add_option("DATASET", o->datasets, "Folders (searched recursively) or *.labels.json / *.gt.json files")
      ->type_name("PATH...")
      ->required();
  cmd->add_option("--out", o->out, "Statistics JSON to write (docs/format.md, metres)")->type_name("FILE")->required();
  cmd->add_flag("--hist", o->histograms, "Also print histograms of width, distance and length");
  cmd->add_option("--bins", o->params.histogram_bins, "Histogram bins")
      ->type_name("N")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->callback([o, &exit_code] { exit_code = runFitStats(*o); });
});

}  // namespace
}  // namespace cutpoint::app
