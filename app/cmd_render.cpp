// `cutpoint render`: figures of every pipeline stage, off-screen, from the
// same scene builder the studio shows (ui/scene). One capture to one file,
// several stages into a folder or onto a figure sheet, or a whole dataset
// folder with a progress bar. Starts its own Xvfb when there is no display.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "cli_common.h"
#include "command.h"
#include "cutpoint/io/cloud_io.h"
#include "cutpoint/io/errors.h"
#include "cutpoint/io/ground_truth.h"
#include "cutpoint/labels/annotation.h"
#include "cutpoint/pipeline/detector.h"
#include "cutpoint/render/figure.h"
#include "cutpoint/scene/image_overlay.h"

namespace cutpoint::app {
namespace {
namespace fs = std::filesystem;
using namespace cutpoint::scene;

constexpr int kDefaultWidth = 1280, kDefaultHeight = 720;
// Without --size, a capture the front camera frames taller than wide (a
// rolled camera, up = -x) is rendered in portrait so the cloud fills it.
constexpr double kPortraitBelowAspect = 0.95;

std::pair<int, int> autoSize(const Trace& trace) {
  Scene raw = buildScene(trace, Stage::Raw);
  const double aspect = framedAspect(raw);
  if (aspect <= 0 || aspect >= kPortraitBelowAspect) return {kDefaultWidth, kDefaultHeight};
  const double wide = std::max(aspect, double(kDefaultHeight) / kDefaultWidth);
  return {2 * static_cast<int>(std::lround(kDefaultWidth * wide / 2)), kDefaultWidth};
}
constexpr int kSheetColumns = 3;

struct RenderOptions {
  std::string input, stages = "cut", out, size, camera = "front", sheet, format = "png";
  std::string background = "white", dag_color = "role", with, direction, target;
  float point_size = 2.f;
  bool labels = false, svm_voxels = false, no_caption = false, no_raw = false;
  DetectorFlags flags;
};

class Progress {
 public:
  explicit Progress(std::size_t total) : total_(total), tty_(isatty(fileno(stderr)) != 0) {}
  void step(const std::string& what) {
    ++done_;
    if (tty_) {
      const int filled = static_cast<int>(kBar * done_ / std::max<std::size_t>(1, total_));
      std::fprintf(stderr, "\r[%s%s] %zu/%zu %-32.32s", std::string(filled, '#').c_str(),
                   std::string(kBar - filled, '.').c_str(), done_, total_, what.c_str());
      if (done_ == total_) std::fputc('\n', stderr);
    } else {
      std::fprintf(stderr, "render: %zu/%zu %s\n", done_, total_, what.c_str());
    }
    std::fflush(stderr);
  }

 private:
  static constexpr int kBar = 32;
  std::size_t total_, done_ = 0;
  bool tty_;
};

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

std::vector<FigureSpec> parseFigures(const std::string& text) {
  std::vector<FigureSpec> out;
  for (const std::string& name : split(text)) {
    if (name == "all") {
      const auto all = allFigures();
      out.insert(out.end(), all.begin(), all.end());
      continue;
    }
    const auto spec = figureFromName(name);
    if (!spec) throw InputError("--stage", "unknown stage '" + name + "' (one of: " + figureNameList() + ", all)");
    out.push_back(*spec);
  }
  if (out.empty()) throw InputError("--stage", "no stage given (one of: " + figureNameList() + ", all)");
  return out;
}

std::pair<int, int> parseSize(const std::string& text) {
  if (text.empty()) return {kDefaultWidth, kDefaultHeight};
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X') || w < 16 || h < 16 ||
      w > 16384 || h > 16384)
    throw InputError("--size", "expected WxH with 16..16384 pixels per side, got '" + text + "'");
  return {w, h};
}

Color parseBackground(const std::string& text) {
  if (text == "white") return {1.f, 1.f, 1.f};
  if (text == "black") return {0.f, 0.f, 0.f};
  if (text == "dark") return {0.12f, 0.12f, 0.14f};  // the studio's default
  float r, g, b;
  char c1 = 0, c2 = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%f%c%f%c%f%c", &r, &c1, &g, &c2, &b, &extra) == 5 && c1 == ',' && c2 == ',' &&
      r >= 0 && g >= 0 && b >= 0 && r <= 1 && g <= 1 && b <= 1)
    return {r, g, b};
  throw InputError("--background", "expected white, black, dark or R,G,B in 0..1, got '" + text + "'");
}

int parseDirection(const std::string& text) {
  if (text.empty() || text == "all" || text == "chosen") return -1;
  static const char* const names[] = {"vertical", "horizontal+", "horizontal-"};
  for (int i = 0; i < 3; ++i)
    if (text == names[i]) return i;
  try {
    std::size_t used = 0;
    const int d = std::stoi(text, &used);
    if (used == text.size() && d >= 0) return d;
  } catch (const std::exception&) {
  }
  throw InputError("--direction",
                   "expected chosen, all, a direction index or vertical/horizontal+/horizontal-, got '" + text + "'");
}

constexpr int kFirstAccepted = -2;
int parseTarget(const std::string& text) {
  if (text.empty()) return -1;
  if (text == "accepted") return kFirstAccepted;
  try {
    std::size_t used = 0;
    const int t = std::stoi(text, &used);
    if (used == text.size() && t >= 0) return t;
  } catch (const std::exception&) {
  }
  throw InputError("--target", "expected a target index >= 0 or 'accepted', got '" + text + "'");
}

std::string besideCapture(const std::string& capture, const std::string& suffix) {
  return (fs::path(capture).parent_path() / (captureStem(capture) + suffix)).string();
}

struct Job {
  std::string capture;
  std::vector<FigureSpec> figures;
  std::vector<std::string> outputs;  // per figure; empty = sheet only
  std::string sheet;
};

// `--with` for the image stage: image layer names, or the stage names that
// stand for them (svm, clusters, expanded, dag, paths, cut).
ImageLayerSettings imageLayers(const std::string& with) {
  ImageLayerSettings layers;
  for (const std::string& name : split(with)) {
    std::optional<ImageLayer> l = imageLayerFromName(name);
    if (!l && name == "dag") l = ImageLayer::DagNodes;
    if (!l && name == "paths") l = ImageLayer::KeptPath;
    if (!l) {
      std::string names;
      for (int i = 0; i < kImageLayerCount; ++i) names += (i ? ", " : "") + std::string(imageLayerName(ImageLayer(i)));
      throw InputError("--with", "unknown image layer '" + name + "' (one of: " + names + ")");
    }
    layers.enabled(*l) = true;
  }
  return layers;
}

// `--stage image`: the capture's colour image (no 3D, no display), its
// accepted cutting points as markers with their target id, rejected fruit
// tops dimmed; --labels overlays ground truth and labels; --with adds layers.
int runImageRender(const RenderOptions& o) {
  if (o.out.empty()) throw InputError("--out", "give --out FILE.png for --stage image");
  if (!o.sheet.empty()) throw InputError("--sheet", "--stage image writes one PNG (--out), not a sheet");
  std::error_code ec;
  if (fs::is_directory(o.input, ec)) throw InputError(o.input, "--stage image renders one capture, not a folder");
  if (!fs::exists(o.input, ec)) throw InputError(o.input, "no such file or folder");
  ImageLayerSettings layers = imageLayers(o.with);
  ImageFigureOptions figure;
  if (!o.size.empty()) std::tie(figure.width, figure.height) = parseSize(o.size);
  figure.legend = !o.no_caption;

  Capture capture = loadCapture(o.input);
  auto cloud = std::make_shared<const Cloud>(std::move(capture.cloud));
  std::optional<CaptureImage> image = captureImageOf(cloud);
  if (!image)
    throw InputError(o.input,
                     "has no image: it is an unorganized cloud (--stage image needs an RGB-D pair "
                     "or an organized PCD/PLY)");
  if (const std::string organs = organLabelsFileFor(o.input); !organs.empty() && layers.enabled(ImageLayer::Organs))
    loadOrganLabels(*image, organs);
  const ResolvedDetectorFlags flags = o.flags.resolve();
  const Detector detector = Detector::fromConfig(flags.config);
  const Trace trace = detector.run(cloud, flags.upFor(capture.up));
  GroundTruth gt;
  CaptureLabels labels;
  const GroundTruth* gt_ptr = nullptr;
  const CaptureLabels* labels_ptr = nullptr;
  layers.enabled(ImageLayer::Labels) = layers.enabled(ImageLayer::GroundTruth) = o.labels;
  if (o.labels) {
    const std::string gt_file = besideCapture(o.input, ".gt.json"), labels_file = labelsPathForCapture(o.input);
    if (fs::exists(gt_file, ec)) gt_ptr = &(gt = loadGroundTruth(gt_file));
    if (fs::exists(labels_file, ec)) labels_ptr = &(labels = loadLabels(labels_file));
    if (!gt_ptr && !labels_ptr)
      std::cerr << o.input << ": --labels: no " << fs::path(gt_file).filename().string() << " or "
                << fs::path(labels_file).filename().string() << " beside it\n";
  }
  const RgbBuffer out = renderImageFigure(*image, &trace, labels_ptr, gt_ptr, layers, figure);
  Image png;
  png.width = out.width;
  png.height = out.height;
  png.rgb = out.pixels;
  writePng(png, o.out);
  int accepted = 0;
  for (const auto& t : trace.targets) accepted += t.accepted ? 1 : 0;
  std::cerr << o.out << ": image " << out.width << "x" << out.height << ", " << accepted << " of "
            << trace.targets.size() << " targets accepted\n";
  return 0;
}

int runRender(const RenderOptions& o) {
  if (o.stages == "image") return runImageRender(o);
  // Everything that can be checked is checked before detecting or opening a display.
  const std::vector<FigureSpec> figures = parseFigures(o.stages);
  const auto [width, height] = parseSize(o.size);
  FigureOptions fo;
  fo.camera = parseCameraSpec(o.camera);
  fo.scene.background = parseBackground(o.background);
  fo.scene.point_size = o.point_size;
  fo.scene.svm_as_voxels = o.svm_voxels;
  fo.scene.caption = !o.no_caption;
  fo.scene.raw_under = !o.no_raw;
  const int target = parseTarget(o.target);  // -2: the first accepted target of each capture
  fo.scene.target = fo.curve_target = target;
  fo.scene.direction = parseDirection(o.direction);
  fo.curve_direction = fo.scene.direction;
  if (o.dag_color == "d" || o.dag_color == "mahalanobis")
    fo.scene.dag_coloring = DagColoring::Mahalanobis;
  else if (o.dag_color != "role")
    throw InputError("--dag-colour", "expected role or d, got '" + o.dag_color + "'");
  for (const std::string& name : split(o.with)) {
    const auto stage = stageFromName(name);
    if (!stage) throw InputError("--with", "unknown stage '" + name + "' (one of: " + stageNameList() + ")");
    fo.scene.overlays.push_back(*stage);
  }
  if (o.format != "png" && o.format != "svg" && o.format != "pdf" && o.format != "eps")
    throw InputError("--format", "expected png, svg, pdf or eps, got '" + o.format + "'");
  if (o.point_size <= 0 || o.point_size > 64) throw InputError("--point-size", "expected 0 < pixels <= 64");

  std::error_code ec;
  const bool dataset = fs::is_directory(o.input, ec);
  std::vector<std::string> captures;
  if (dataset) {
    captures = listCaptures(o.input);
    if (captures.empty()) throw InputError(o.input, "folder holds no capture (.pcd, .ply, .rgbd.json)");
  } else {
    if (!fs::exists(o.input, ec)) throw InputError(o.input, "no such file or folder");
    captures = {o.input};
  }
  const bool into_folder = dataset || figures.size() > 1;
  if (o.out.empty() && o.sheet.empty()) throw InputError("--out", "give --out FILE (or DIR) and/or --sheet FILE");
  if (dataset && o.out.empty() && !o.sheet.empty() && !fs::is_directory(o.sheet, ec) && o.sheet.back() != '/')
    throw InputError("--sheet", "with a dataset folder, --sheet names a folder for <stem>_sheet.png");

  std::vector<Job> jobs;
  for (const std::string& capture : captures) {
    Job job{capture, figures, {}, {}};
    const std::string stem = captureStem(capture);
    if (!o.out.empty()) {
      const bool out_dir = into_folder || fs::is_directory(o.out, ec) || o.out.back() == '/';
      for (const FigureSpec& f : figures)
        job.outputs.push_back(out_dir ? (fs::path(o.out) / (stem + "_" + f.name + "." + o.format)).string() : o.out);
    }
    if (!o.sheet.empty())
      job.sheet = dataset || fs::is_directory(o.sheet, ec) || o.sheet.back() == '/'
                      ? (fs::path(o.sheet) / (stem + "_sheet.png")).string()
                      : o.sheet;
    jobs.push_back(std::move(job));
  }
  if (!o.out.empty() && (into_folder || o.out.back() == '/')) fs::create_directories(o.out);
  if (!o.sheet.empty() && (dataset || o.sheet.back() == '/')) fs::create_directories(o.sheet);

  const ResolvedDetectorFlags flags = o.flags.resolve();
  const Detector detector = Detector::fromConfig(flags.config);
  OffscreenRenderer renderer(width, height);
  const std::size_t images = captures.size() * (figures.size() + (o.sheet.empty() ? 0 : 1));
  Progress progress(dataset ? images : 0);
  int failures = 0;

  for (const Job& job : jobs) {
    try {
      using Clock = std::chrono::steady_clock;
      const auto t0 = Clock::now();
      Capture capture = loadCapture(job.capture);
      const Eigen::Vector3f up = flags.upFor(capture.up);
      const Trace trace = detector.run(std::make_shared<const Cloud>(std::move(capture.cloud)), up);
      const double detect_s = std::chrono::duration<double>(Clock::now() - t0).count();
      GroundTruth gt;
      CaptureLabels labels;
      FigureOptions jo = fo;
      jo.title = captureTitle(job.capture);
      const bool all_3d_stages = std::all_of(job.figures.begin(), job.figures.end(),
                                             [](const FigureSpec& f) { return f.kind == FigureKind::Stage; });
      if (o.size.empty() && fo.camera.preset == CameraPreset::Front && all_3d_stages && !job.outputs.empty()) {
        const auto [w, h] = autoSize(trace);
        if (w != renderer.width() || h != renderer.height()) renderer.resize(w, h);
      }
      if (target == kFirstAccepted) {  // the first accepted target, else the first one
        int first = 0;
        for (int t = static_cast<int>(trace.targets.size()) - 1; t >= 0; --t)
          if (trace.targets[t].accepted) first = t;
        jo.scene.target = jo.curve_target = first;
      }
      if (o.labels) {
        const std::string gt_file = besideCapture(job.capture, ".gt.json"),
                          labels_file = labelsPathForCapture(job.capture);
        if (fs::exists(gt_file, ec)) jo.ground_truth = &(gt = loadGroundTruth(gt_file));
        if (fs::exists(labels_file, ec)) jo.labels = &(labels = loadLabels(labels_file));
        if (!jo.ground_truth && !jo.labels)
          std::cerr << job.capture << ": --labels: no " << fs::path(gt_file).filename().string() << " or "
                    << fs::path(labels_file).filename().string() << " beside it\n";
      }
      std::vector<Image> tiles;
      std::vector<std::string> captions;
      for (std::size_t i = 0; i < job.figures.size(); ++i) {
        const FigureSpec& f = job.figures[i];
        const auto r0 = Clock::now();
        if (!job.outputs.empty()) renderFigureToFile(renderer, trace, f, jo, &detector.color(), job.outputs[i]);
        if (!job.sheet.empty()) {
          FigureOptions tile = jo;  // the sheet captions each tile below it
          tile.scene.caption = false;
          tiles.push_back(renderFigure(renderer, trace, f, tile, &detector.color()));
          captions.push_back(f.kind == FigureKind::Stage ? stageTitle(f.stage) : f.name);
        }
        const double render_s = std::chrono::duration<double>(Clock::now() - r0).count();
        if (dataset)
          progress.step(captureStem(job.capture) + " " + f.name);
        else
          std::cerr << (job.outputs.empty() ? job.sheet : job.outputs[i]) << ": " << f.name << " " << renderer.width()
                    << "x" << renderer.height() << " rendered in " << render_s << " s (detection " << detect_s
                    << " s)\n";
      }
      if (!job.sheet.empty()) {
        SheetOptions so;
        so.columns = std::min<int>(kSheetColumns, static_cast<int>(tiles.size()));
        so.background = fo.scene.background;
        writePng(tileImages(tiles, captions, so), job.sheet);
        if (dataset)
          progress.step(captureStem(job.capture) + " sheet");
        else
          std::cerr << job.sheet << ": sheet of " << tiles.size() << " figures\n";
      }
    } catch (const InputError& e) {
      if (!dataset) throw;
      std::cerr << "\nerror: " << e.what() << "\n";  // one bad capture must not cost the others
      ++failures;
    }
  }
  return failures == 0 ? 0 : 2;
}

const CommandRegistrar registrar("render", 50, [](CLI::App& root, int& exit_code) {
  auto o = std::make_shared<RenderOptions>();
  CLI::App* cmd =
      root.add_subcommand("render", "Render pipeline stages off-screen to PNG/SVG/PDF (same scenes as the studio)");
  cmd->add_option("CAPTURE", o->input, "Capture (.pcd, .ply, .rgbd.json) or a dataset folder")->required();
  cmd->add_option("--stage", o->stages,
                  "Stage(s), comma separated: " + figureNameList() +
                      ", or all (default cut); or image alone: the capture's colour image with the detections");
  cmd->add_option("--out", o->out,
                  "Output file (one capture, one stage; .png/.svg/.pdf/.eps) or folder (<stem>_<stage>.<format>)");
  cmd->add_option("--sheet", o->sheet, "Figure sheet PNG tiling the stages with captions (a folder for datasets)");
  cmd->add_option("--size", o->size,
                  "Image (or sheet tile) size WxH; default 1280x720, or portrait (about 720x1280) when the front "
                  "camera frames a cloud taller than wide (a rolled capture)");
  cmd->add_option("--camera", o->camera,
                  "front | side | top | target (the first accepted) | 'target N' | camera JSON file (default front)");
  cmd->add_option("--format", o->format, "Format of files written into a folder: png, svg, pdf, eps (default png)");
  cmd->add_option("--target", o->target,
                  "Show only target N, or 'accepted' (the first accepted one), and plot its curve; default all");
  cmd->add_option("--direction", o->direction,
                  "chosen (default) / all, an index, or vertical, horizontal+, horizontal-");
  cmd->add_option("--with", o->with,
                  "Extra stage layers drawn under the stage, comma separated (--stage image: depth, organs, svm, "
                  "clusters, expanded, fruit-tops, dag, path, cut)");
  cmd->add_option("--dag-colour", o->dag_color, "DAG node colours: role (default) or d (Mahalanobis)");
  cmd->add_option("--background", o->background, "white (default), black, dark (the studio's) or R,G,B in 0..1");
  cmd->add_option("--point-size", o->point_size, "Cloud point size in pixels (default 2)");
  cmd->add_flag("--labels", o->labels, "Overlay <stem>.gt.json and <stem>.labels.json found beside the capture");
  cmd->add_flag("--svm-voxels", o->svm_voxels, "svm stage: sparse voxel cubes instead of labelled points");
  cmd->add_flag("--no-caption", o->no_caption, "No stage title in the image");
  cmd->add_flag("--no-raw", o->no_raw, "No raw cloud under the stage's layer (smaller SVG files)");
  // Placeholders that say what goes there (CLI11 shows TEXT otherwise).
  const std::pair<const char*, const char*> placeholders[] = {{"CAPTURE", "FILE|DIR"},
                                                              {"--stage", "STAGE[,STAGE...]"},
                                                              {"--out", "FILE|DIR"},
                                                              {"--sheet", "FILE|DIR"},
                                                              {"--size", "WxH"},
                                                              {"--camera", "CAMERA"},
                                                              {"--format", "png|svg|pdf|eps"},
                                                              {"--target", "N|accepted"},
                                                              {"--direction", "DIRECTION"},
                                                              {"--with", "LAYER[,LAYER...]"},
                                                              {"--dag-colour", "role|d"},
                                                              {"--background", "COLOUR"},
                                                              {"--point-size", "PIXELS"}};
  for (const auto& [name, type] : placeholders) cmd->get_option(name)->type_name(type);
  o->flags.add(*cmd);
  cmd->callback([o, &exit_code] { exit_code = runRender(*o); });
});

}  // namespace
}  // namespace cutpoint::app
