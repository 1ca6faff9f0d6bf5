// `cutpoint generate`: synthetic greenhouse captures with ground truth.
// Scenes are independent, so they are made in parallel; each is
// seeded from (--seed, index), so the output does not depend on --jobs.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "cli_common.h"
#include "command.h"
#include "cutpoint/io/atomic_file.h"
#include "cutpoint/io/errors.h"
#include "cutpoint/synth/synth.h"

namespace cutpoint::app {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

struct GenerateOptions {
  std::string out;
  synth::PlanRequest request;
  int jobs = 1;
  bool quiet = false;
};

int runGenerate(const GenerateOptions& o) {
  const std::vector<synth::ScenePlan> plans = synth::planScenes(o.request);
  std::error_code ec;
  fs::create_directories(o.out, ec);
  if (ec || !fs::is_directory(o.out))
    throw InputError(o.out, "cannot create output folder" + (ec ? ": " + ec.message() : ""));

  const auto start = std::chrono::steady_clock::now();
  std::vector<json> summary(plans.size());
  std::atomic<std::size_t> next{0}, done{0};
  std::mutex mutex;
  std::exception_ptr failure;
  double render_ms = 0, build_ms = 0;
  auto worker = [&] {
    for (;;) {
      const std::size_t i = next++;
      if (i >= plans.size()) return;
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (failure) return;
      }
      try {
        const synth::ScenePlan& plan = plans[i];
        const synth::GeneratedScene scene = synth::generateScene(plan);
        const std::vector<std::string> files = synth::writeScene(scene, plan, o.out);
        const synth::TrussInfo& primary = scene.trusses.front();
        // Peduncle points with depth of every ripe truss, targets or not.
        json ripe = json::array();
        for (const synth::TrussInfo& t : scene.trusses)
          if (t.ripe) ripe.push_back({{"visible_peduncle_points", t.visible_peduncle_points}, {"target", t.target}});
        json entry{{"name", plan.name},
                   {"bin", plan.bin},
                   {"peduncle_length_m", plan.peduncle_length_m},
                   {"kind_requested", synth::kindName(plan.kind)},
                   {"kind", synth::kindName(primary.kind)},
                   {"format", cloudFormatName(plan.format)},
                   {"targets", scene.gt.targets.size()},
                   {"camera_distance_m", scene.camera_distance},
                   {"roll_deg", scene.roll_deg},
                   {"pitch_deg", scene.pitch_deg},
                   {"ripe_trusses", ripe},
                   {"files", files.size()}};
        std::lock_guard<std::mutex> lock(mutex);
        summary[i] = entry;
        render_ms += scene.render_ms;
        build_ms += scene.build_ms;
        const std::size_t k = ++done;
        if (!o.quiet) {
          char line[256];
          std::snprintf(line, sizeof line,
                        "[%zu/%zu] %s  %-6s %4.1f mm  %-10s %-14s targets %zu  (build %.0f ms, render %.0f ms)\n", k,
                        plans.size(), plan.name.c_str(), plan.bin.c_str(), plan.peduncle_length_m * 1000,
                        synth::kindName(primary.kind).c_str(), cloudFormatName(plan.format).c_str(),
                        scene.gt.targets.size(), scene.build_ms, scene.render_ms);
          std::cout << line << std::flush;
        }
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!failure) failure = std::current_exception();
      }
    }
  };
  std::vector<std::thread> threads;
  const int jobs = std::clamp(o.jobs, 1, int(plans.size()));
  for (int t = 0; t < jobs; ++t) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  if (failure) std::rethrow_exception(failure);

  // What was asked for and what came out, for eval reports and reproduction.
  json manifest{{"generator", "cutpoint generate"},
                {"preset", o.request.preset},
                {"seed", o.request.seed},
                {"count", plans.size()},
                {"scenes", summary}};
  writeFileAtomic((fs::path(o.out) / "generate.json").string(), manifest.dump(2) + "\n");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << "wrote " << plans.size() << " scene(s) to " << o.out << " in " << seconds << " s (mean build "
            << build_ms / static_cast<double>(plans.size()) << " ms, render "
            << render_ms / static_cast<double>(plans.size()) << " ms per scene, " << jobs << " thread(s))\n";
  return 0;
}

const CommandRegistrar kRegistrar("generate", 30, [](CLI::App& root, int& exit_code) {
  auto o = std::make_shared<GenerateOptions>();
  o->jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  CLI::App* cmd = root.add_subcommand("generate", "Make synthetic greenhouse RGB-D captures with ground truth");
  cmd->add_option("--out", o->out, "Output folder (created if missing)")->type_name("DIR")->required();
  cmd->add_option("--preset", o->request.preset,
                  "table1: 150 scenes, 50 per Table 1 bin (RGB-D); sample: the 4 bundled scenes (one per format)")
      ->type_name("NAME");
  cmd->add_option("--count", o->request.count, "Number of scenes (default: the preset's, else 10)")->type_name("N");
  cmd->add_option("--seed", o->request.seed, "Seed; scene i is seeded from (seed, i)")
      ->type_name("N")
      ->capture_default_str();
  cmd->add_option("--format", o->request.format,
                  "pcd-ascii | pcd-binary | pcd-compressed | ply-ascii | ply-binary | rgbd | mixed "
                  "(default: the preset's, else pcd-binary)")
      ->type_name("NAME");
  cmd->add_option("--size", o->request.size, "Image size WxH (default 640x480)")->type_name("WxH");
  cmd->add_option("--bin", o->request.bin,
                  "Peduncle length bin: short (11-23 mm) | medium (23-26) | long (27-42) | any "
                  "(default: presets cycle through the three)")
      ->type_name("NAME");
  cmd->add_option("--kind", o->request.kind, "Peduncle kind: vertical | horizontal | adjacent | mixed (default mixed)")
      ->type_name("NAME");
  cmd->add_flag("--unorganized", o->request.unorganized, "PCD: write only points with depth (no NaN grid)");
  cmd->add_option("--jobs", o->jobs, "Worker threads (default: all cores)")->type_name("N")->check(CLI::PositiveNumber);
  cmd->add_flag("--quiet", o->quiet, "No per-scene progress lines");
  cmd->callback([o, &exit_code] { exit_code = runGenerate(*o); });
});

}  // namespace
}  // namespace cutpoint::app
