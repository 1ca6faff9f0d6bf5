// `cutpoint detect` (SPEC): one capture to stdout, or many into --out DIR.
#include <algorithm>
#include <filesystem>
#include <iostream>

#include "cli_common.h"
#include "command.h"
#include "cutpoint/io/atomic_file.h"
#include "cutpoint/io/cloud_io.h"
#include "cutpoint/io/errors.h"
#include "cutpoint/pipeline/detector.h"

namespace cutpoint::app {
namespace {
namespace fs = std::filesystem;

struct DetectOptions {
  std::vector<std::string> inputs;
  std::string out, trace, color, depth, intrinsics;
  DetectorFlags flags;
};

int runDetect(const DetectOptions& o) {
  const ResolvedDetectorFlags flags = o.flags.resolve();
  const Detector detector = Detector::fromConfig(flags.config);

  std::vector<std::string> files;
  for (const auto& in : o.inputs) {
    std::error_code ec;
    if (fs::is_directory(in, ec)) {
      const auto listed = listCaptures(in);
      if (listed.empty()) throw InputError(in, "folder holds no capture (.pcd, .ply, .rgbd.json)");
      files.insert(files.end(), listed.begin(), listed.end());
    } else {
      files.push_back(in);
    }
  }
  const bool pair = !o.color.empty() || !o.depth.empty() || !o.intrinsics.empty();
  if (pair && (o.color.empty() || o.depth.empty() || o.intrinsics.empty()))
    throw InputError("--color/--depth/--intrinsics", "all three are needed for one RGB-D pair");
  if (pair && !files.empty())
    throw InputError("INPUT", "give either INPUT files or --color/--depth/--intrinsics, not both");
  if (!pair && files.empty()) throw InputError("INPUT", "no input given (see --help)");
  const bool batch = files.size() > 1 || (!o.inputs.empty() && fs::is_directory(o.inputs.front()));
  if (batch && o.out.empty()) throw InputError("--out", "several inputs need --out DIR");
  if (batch) fs::create_directories(o.out);

  auto detectOne = [&](const std::string& name, Capture capture) {
    const Eigen::Vector3f up = flags.upFor(capture.up);
    auto cloud = std::make_shared<const Cloud>(std::move(capture.cloud));
    const Trace trace = detector.run(cloud, up);
    const std::string json = detectionJson(trace, fs::path(name).filename().string());
    const std::string stem = captureStem(name);
    if (batch) {
      writeFileAtomic((fs::path(o.out) / (stem + ".json")).string(), json);
    } else if (!o.out.empty()) {
      const bool into_dir = fs::is_directory(o.out) || o.out.back() == '/';
      if (into_dir) fs::create_directories(o.out);
      writeFileAtomic(into_dir ? (fs::path(o.out) / (stem + ".json")).string() : o.out, json);
    } else {
      std::cout << json;
    }
    if (!o.trace.empty()) {
      const std::string path = batch ? (fs::path(o.trace) / (stem + ".trace.json")).string() : o.trace;
      if (batch) fs::create_directories(o.trace);
      writeFileAtomic(path, traceJson(trace, fs::path(name).filename().string()));
    }
    std::cerr << name << ": " << trace.targets.size() << " cluster(s), "
              << std::count_if(trace.targets.begin(), trace.targets.end(),
                               [](const TargetTrace& t) { return t.accepted; })
              << " cutting point(s), " << trace.timings.total << " ms\n";
  };

  if (pair) {
    Capture capture;
    capture.cloud = loadRgbd(o.color, o.depth, loadIntrinsics(o.intrinsics), o.intrinsics);
    detectOne(o.color, std::move(capture));
    return 0;
  }
  int failures = 0;
  for (const auto& file : files) {
    try {
      detectOne(file, loadCapture(file));
    } catch (const InputError& e) {
      if (!batch) throw;
      std::cerr << "error: " << e.what() << "\n";  // keep going: one bad file must not cost the others
      ++failures;
    }
  }
  return failures == 0 ? 0 : 2;
}

const CommandRegistrar registrar("detect", 10, [](CLI::App& root, int& exit_code) {
  auto o = std::make_shared<DetectOptions>();
  CLI::App* cmd = root.add_subcommand("detect", "Find cutting points in captures (SPEC: cutpoint detect)");
  cmd->add_option("INPUT", o->inputs, "Cloud files (.pcd, .ply), RGB-D manifests (.rgbd.json) or folders");
  cmd->add_option("--out", o->out, "Output file (one input) or folder (<stem>.json per input)");
  cmd->add_option("--trace", o->trace, "Write the full trace as JSON (file, or folder in batch mode)");
  cmd->add_option("--color", o->color, "Colour image of one RGB-D pair");
  cmd->add_option("--depth", o->depth, "16-bit depth PNG of one RGB-D pair");
  cmd->add_option("--intrinsics", o->intrinsics, "Intrinsics JSON of one RGB-D pair");
  o->flags.add(*cmd);
  cmd->callback([o, &exit_code] { exit_code = runDetect(*o); });
});

}  // namespace
}  // namespace cutpoint::app
