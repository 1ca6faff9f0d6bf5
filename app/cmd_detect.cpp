// `cutpoint detect` (docs/format.md "`cutpoint detect`"): one capture to stdout or a file, or many into
// --out DIR, each result named by its input's path relative to the inputs'
// common folder, so no two inputs ever share an output. Every output path is
// settled and checked before the first capture runs.
#include <algorithm>
#include <charconv>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include "cli_common.h"
#include "command.h"
#include "cutpoint/io/atomic_file.h"
#include "cutpoint/io/cloud_io.h"
#include "cutpoint/io/cloud_writer.h"
#include "cutpoint/io/errors.h"
#include "cutpoint/pipeline/detector.h"

namespace cutpoint::app {
namespace {
namespace fs = std::filesystem;

// Colours of the --ply export: picked to stand out on a greenhouse cloud
// (red fruit, green leaves) in CloudCompare and Open3D alike.
constexpr Rgb kPlyCuttingPoint{0, 160, 255};   // cutting points: blue
constexpr Rgb kPlyFruitTop{255, 230, 0};       // fruit tops of targets with a cut: yellow
constexpr Rgb kPlyRejectedTop{150, 150, 150};  // fruit tops without a cut: grey

struct DetectOptions {
  std::vector<std::string> inputs;
  std::string out, trace, ply, color, depth, intrinsics, format = "json";
  bool recursive = false;
  int jobs = 0;
  DetectorFlags flags;
};

// One capture to run and where its results go ("" = not written, "-" = stdout).
struct Job {
  std::string input;  // as given (or as found in a folder given)
  std::string out, trace, ply;
};

std::string normalKey(const std::string& path) {
  std::error_code ec;
  fs::path p = fs::absolute(path, ec);
  if (ec) p = path;
  return p.lexically_normal().string();
}

std::vector<std::string> capturesIn(const std::string& folder, bool recursive) {
  if (!recursive) return listCaptures(folder);
  std::vector<std::string> files;
  std::error_code ec;
  const auto options = fs::directory_options::skip_permission_denied;
  for (fs::recursive_directory_iterator it(folder, options, ec), end; !ec && it != end; it.increment(ec))
    if (it->is_regular_file(ec) && isCaptureFile(it->path().string())) files.push_back(it->path().string());
  if (ec) throw InputError(folder, "cannot list the folder: " + ec.message());
  std::sort(files.begin(), files.end());
  return files;
}

// "a/b/capture" for "<common>/a/b/capture.rgbd.json": the input's path
// relative to `common`, without the capture's extension.
std::string relativeStem(const std::string& file, const fs::path& common) {
  const fs::path abs = fs::path(normalKey(file));
  const fs::path rel_dir = abs.parent_path().lexically_relative(common);
  const fs::path stem = captureStem(file);
  return (rel_dir.empty() || rel_dir == "." ? stem : rel_dir / stem).string();
}

// The deepest folder holding every anchor: a folder given as INPUT anchors
// itself (its subfolders show in the output names), a file its folder.
fs::path commonFolder(const std::vector<fs::path>& anchors) {
  fs::path common;
  for (std::size_t k = 0; k < anchors.size(); ++k) {
    if (k == 0) {
      common = anchors[k];
      continue;
    }
    fs::path shared;
    for (auto a = common.begin(), b = anchors[k].begin(); a != common.end() && b != anchors[k].end() && *a == *b;
         ++a, ++b)
      shared /= *a;
    common = shared;
  }
  return common;
}

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

// The shortest text that reads back as the same float (as in the JSON).
std::string number(double v, bool is_float) {
  char text[64];
  const auto r = is_float ? std::to_chars(text, text + sizeof text, static_cast<float>(v))
                          : std::to_chars(text, text + sizeof text, v);
  return std::string(text, r.ptr);
}
std::string xyz(const Eigen::Vector3f& v) {
  return number(v.x(), true) + "," + number(v.y(), true) + "," + number(v.z(), true);
}

constexpr const char* kCsvHeader =
    "input,status,cutting_point_x,cutting_point_y,cutting_point_z,direction,search_axis_x,search_axis_y,"
    "search_axis_z,mahalanobis,width_m,distance_m,fruit_top_x,fruit_top_y,fruit_top_z,cluster_voxels,reason\n";

// One row per fruit, targets first, with the fields of the detect JSON.
std::string csvRows(const Trace& trace, const std::string& input) {
  std::ostringstream o;
  for (int pass = 0; pass < 2; ++pass) {
    for (const TargetTrace& t : trace.targets) {
      if (t.accepted != (pass == 0)) continue;
      const std::size_t voxels = trace.clusters[t.cluster].sparse_voxels.size();
      o << csvField(input) << ",";
      if (t.accepted) {
        const DirectionTrace& d = t.directions[t.chosen_direction];
        o << "target," << xyz(t.cutting_point) << ","
          << (d.name.rfind("horizontal", 0) == 0 ? "horizontal" : "vertical") << "," << xyz(d.graph.axis) << ","
          << number(t.mahalanobis, false) << "," << number(t.width, true) << "," << number(t.distance, true) << ",";
      } else {
        o << "rejected,,,,,,,,,,,";
      }
      o << xyz(t.fruit_top) << "," << voxels << "," << (t.accepted ? "" : csvField(t.reason)) << "\n";
    }
  }
  return o.str();
}

// Cutting points and fruit tops as a coloured PLY (docs/format.md "Clouds").
void writePointsPly(const Trace& trace, const std::string& file) {
  Cloud marks;
  marks.source = file;
  auto add = [&](const Eigen::Vector3f& p, const Rgb& c) {
    marks.points.push_back(p);
    marks.colors.push_back(c);
  };
  for (const TargetTrace& t : trace.targets) {
    if (t.accepted) add(t.cutting_point, kPlyCuttingPoint);
    add(t.fruit_top, t.accepted ? kPlyFruitTop : kPlyRejectedTop);
  }
  marks.width = static_cast<int>(marks.points.size());
  marks.height = 1;
  writePly(marks, file, /*binary=*/false, /*write_labels=*/false);
}

std::string extensionFor(const std::string& format) { return format == "csv" ? ".csv" : ".json"; }

// Settles every job's output paths and checks them, before anything runs.
std::vector<Job> planJobs(const DetectOptions& o, const std::vector<std::string>& files,
                          const std::vector<fs::path>& anchors, bool batch) {
  std::vector<Job> jobs;
  const std::string ext = extensionFor(o.format);
  if (!batch) {
    Job job;
    job.input = files.front();
    const std::string stem = captureStem(job.input);
    auto single = [&](const std::string& flag, const std::string& suffix) -> std::string {
      if (flag.empty()) return "";
      if (flag == "-") return "-";
      std::error_code ec;
      if (fs::is_directory(flag, ec) || flag.back() == '/') {
        prepareOutputFolder(flag);
        return (fs::path(flag) / (stem + suffix)).string();
      }
      prepareParentFolder(flag);
      return flag;
    };
    job.out = o.out.empty() ? "-" : single(o.out, ext);
    job.trace = single(o.trace, ".trace.json");
    job.ply = single(o.ply, ".ply");
    jobs.push_back(job);
  } else {
    if (o.out.empty()) throw InputError("--out", "several inputs need --out DIR (or --out - with --format csv)");
    const bool csv_stdout = o.out == "-" && o.format == "csv";
    if (o.out == "-" && !csv_stdout)
      throw InputError("--out", "several JSON results cannot share stdout; give a folder (or use --format csv)");
    for (const auto& [flag, name] : {std::pair{o.trace, "--trace"}, std::pair{o.ply, "--ply"}})
      if (flag == "-") throw InputError(name, "several inputs need a folder here, not '-'");
    const fs::path common = commonFolder(anchors);
    std::map<std::string, std::string> owner;  // relative stem -> input
    for (const std::string& f : files) {
      const std::string rel = relativeStem(f, common);
      auto [it, fresh] = owner.emplace(rel, f);
      if (!fresh)
        throw InputError(f, "would write the same result as " + it->second + " (" + rel + ext +
                                "); rename one or run them separately");
      Job job;
      job.input = f;
      job.out = csv_stdout ? "-" : (fs::path(o.out) / (rel + ext)).string();
      if (!o.trace.empty()) job.trace = (fs::path(o.trace) / (rel + ".trace.json")).string();
      if (!o.ply.empty()) job.ply = (fs::path(o.ply) / (rel + ".ply")).string();
      jobs.push_back(job);
    }
    for (const std::string& root : {csv_stdout ? std::string() : o.out, o.trace, o.ply})
      if (!root.empty()) prepareOutputFolder(root);
    for (const Job& job : jobs)
      for (const std::string* path : {&job.out, &job.trace, &job.ply})
        if (!path->empty() && *path != "-") prepareParentFolder(*path);
  }
  for (const Job& job : jobs)
    for (const std::string* path : {&job.out, &job.trace, &job.ply})
      if (!path->empty() && *path != "-") checkWritableTarget(*path);
  if (jobs.front().out == "-" && jobs.front().trace == "-")
    throw InputError("--trace", "--out and --trace cannot both go to stdout");
  return jobs;
}

struct JobResult {
  std::string stdout_text, log;
};

JobResult runJob(const Job& job, Capture capture, const Detector& detector, const ResolvedDetectorFlags& flags,
                 const std::string& format) {
  const Eigen::Vector3f up = flags.upFor(capture.up);
  auto cloud = std::make_shared<const Cloud>(std::move(capture.cloud));
  const Trace trace = detector.run(cloud, up);
  JobResult r;
  const std::string text = format == "csv" ? csvRows(trace, job.input) : detectionJson(trace, job.input);
  if (job.out == "-")
    r.stdout_text = text;
  else
    writeOutput(job.out, format == "csv" ? kCsvHeader + text : text);
  if (!job.trace.empty()) writeOutput(job.trace, traceJson(trace, job.input));
  if (!job.ply.empty()) writePointsPly(trace, job.ply);
  std::ostringstream log;
  log << job.input << ": " << trace.clusters.size() << " cluster(s), "
      << std::count_if(trace.targets.begin(), trace.targets.end(), [](const TargetTrace& t) { return t.accepted; })
      << " cutting point(s), " << trace.timings.total << " ms\n";
  r.log = log.str();
  return r;
}

int runDetect(const DetectOptions& o) {
  const bool pair = !o.color.empty() || !o.depth.empty() || !o.intrinsics.empty();
  if (pair && (o.color.empty() || o.depth.empty() || o.intrinsics.empty()))
    throw InputError("--color/--depth/--intrinsics", "all three are needed for one RGB-D pair");
  if (pair && !o.inputs.empty())
    throw InputError("INPUT", "give either INPUT files or --color/--depth/--intrinsics, not both");
  if (!pair && o.inputs.empty()) throw InputError("INPUT", "no input given (see cutpoint detect --help)");

  // Inputs: files as given, folders expanded; the same file twice runs once.
  std::vector<std::string> files;
  bool any_folder = false;
  std::vector<fs::path> anchors;
  std::map<std::string, bool> seen;
  auto addFile = [&](const std::string& f) {
    if (seen.emplace(normalKey(f), true).second) files.push_back(f);
  };
  for (const auto& in : o.inputs) {
    std::error_code ec;
    if (fs::is_directory(in, ec)) {
      any_folder = true;
      anchors.push_back(normalKey(in));
      const auto listed = capturesIn(in, o.recursive);
      if (listed.empty())
        throw InputError(in, std::string("folder holds no capture (.pcd, .ply, .rgbd.json)") +
                                 (o.recursive ? "" : "; --recursive searches its subfolders"));
      for (const auto& f : listed) addFile(f);
    } else {
      addFile(in);
      anchors.push_back(fs::path(normalKey(in)).parent_path());
    }
  }
  if (pair) files = {o.color};
  const bool batch = files.size() > 1 || any_folder;
  if (!batch && !pair) {  // before any folder is made for its output
    std::error_code ec;
    if (!fs::exists(files.front(), ec)) throw InputError(files.front(), "no such file");
  }

  const ResolvedDetectorFlags flags = o.flags.resolve();
  const Detector detector = Detector::fromConfig(flags.config);
  const std::vector<Job> jobs = planJobs(o, files, anchors, batch);

  if (!batch) {
    Capture capture;
    if (pair) {
      capture.cloud = loadRgbd(o.color, o.depth, loadIntrinsics(o.intrinsics), o.intrinsics);
    } else {
      capture = loadCapture(jobs.front().input);
    }
    const JobResult r = runJob(jobs.front(), std::move(capture), detector, flags, o.format);
    if (jobs.front().out == "-") writeOutput("-", o.format == "csv" ? kCsvHeader + r.stdout_text : r.stdout_text);
    std::cerr << r.log;
    return kExitOk;
  }

  std::vector<JobResult> results(jobs.size());
  int bad_inputs = 0, failed_runs = 0;
  bool header_written = false;
  runOrdered(
      jobs.size(), resolveJobs(o.jobs),
      [&](std::size_t i) { results[i] = runJob(jobs[i], loadCapture(jobs[i].input), detector, flags, o.format); },
      [&](std::size_t i) {
        if (jobs[i].out == "-") {
          if (!header_written) writeOutput("-", kCsvHeader);
          header_written = true;
          writeOutput("-", results[i].stdout_text);
        }
        std::cerr << results[i].log;
        results[i] = {};
      },
      [&](std::size_t, const std::exception_ptr& error) {
        // Keep going: one bad capture must not cost the others.
        try {
          std::rethrow_exception(error);
        } catch (const InputError& e) {
          std::cerr << "error: " << e.what() << "\n";
          ++bad_inputs;
        } catch (const std::exception& e) {
          std::cerr << "error: " << e.what() << "\n";
          ++failed_runs;
        }
        return true;
      });
  if (bad_inputs + failed_runs > 0)
    std::cerr << "detect: " << bad_inputs + failed_runs << " of " << jobs.size() << " capture(s) failed\n";
  return failed_runs > 0 ? kExitFailed : bad_inputs > 0 ? kExitBadInput : kExitOk;
}

const CommandRegistrar registrar("detect", 10, [](CLI::App& root, int& exit_code) {
  auto o = std::make_shared<DetectOptions>();
  CLI::App* cmd = root.add_subcommand("detect", "Find cutting points in captures (docs/format.md: cutpoint detect)");
  cmd->add_option("INPUT", o->inputs, "Cloud files (.pcd, .ply), RGB-D manifests (.rgbd.json) or folders")
      ->type_name("FILE|DIR");
  cmd->add_option("--out", o->out,
                  "One input: a file, a folder, or - for stdout (the default). Several: a folder that gets "
                  "<path relative to the inputs' common folder>.json per input")
      ->type_name(kPath);
  cmd->add_option("--format", o->format, "json (docs/format.md, default) or csv (one row per fruit)")
      ->type_name("json|csv")
      ->check(CLI::IsMember({"json", "csv"}));
  cmd->add_option("--trace", o->trace, "Write the full trace as JSON (a file, or a folder for several inputs)")
      ->type_name(kPath);
  cmd->add_option("--ply", o->ply,
                  "Write cutting points (blue) and fruit tops (yellow; grey without a cut) as a coloured PLY "
                  "(a file, or a folder for several inputs)")
      ->type_name(kPath);
  cmd->add_flag("--recursive,-r", o->recursive, "Search folders given as INPUT in their subfolders too");
  cmd->add_option("--jobs,-j", o->jobs, "Captures run at once (default: every core)")
      ->type_name(kN)
      ->check(CLI::PositiveNumber);
  cmd->add_option("--color", o->color, "Colour image of one RGB-D pair")->type_name(kFile);
  cmd->add_option("--depth", o->depth, "16-bit depth PNG of one RGB-D pair")->type_name(kFile);
  cmd->add_option("--intrinsics", o->intrinsics, "Intrinsics JSON of one RGB-D pair")->type_name(kFile);
  o->flags.add(*cmd);
  cmd->callback([o, &exit_code] { exit_code = runDetect(*o); });
});

}  // namespace
}  // namespace cutpoint::app
