#include "cutpoint/studio/script_runner.h"

#include <GLFW/glfw3.h>
#include <sys/resource.h>

#include <algorithm>
#include <cfloat>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <thread>

#include "cutpoint/io/errors.h"
#include "cutpoint/studio/inspect.h"
#include "cutpoint/studio/studio_app.h"

namespace cutpoint::studio {
namespace fs = std::filesystem;
using scene::PickId;
using scene::PickKind;

namespace {

int keyCode(const std::string& name, const std::string& where) {
  static const std::map<std::string, int> keys = {{"left", GLFW_KEY_LEFT},      {"right", GLFW_KEY_RIGHT},
                                                  {"up", GLFW_KEY_UP},          {"down", GLFW_KEY_DOWN},
                                                  {"pageup", GLFW_KEY_PAGE_UP}, {"pagedown", GLFW_KEY_PAGE_DOWN},
                                                  {"home", GLFW_KEY_HOME},      {"end", GLFW_KEY_END},
                                                  {"escape", GLFW_KEY_ESCAPE},  {"enter", GLFW_KEY_ENTER},
                                                  {"f5", GLFW_KEY_F5},          {"space", GLFW_KEY_SPACE},
                                                  {"delete", GLFW_KEY_DELETE},  {"backspace", GLFW_KEY_BACKSPACE},
                                                  {"tab", GLFW_KEY_TAB}};
  if (auto it = keys.find(name); it != keys.end()) return it->second;
  if (name.size() == 1 && std::isalpha(static_cast<unsigned char>(name[0])))
    return GLFW_KEY_A + (std::tolower(static_cast<unsigned char>(name[0])) - 'a');
  if (name.size() == 1 && std::isdigit(static_cast<unsigned char>(name[0]))) return GLFW_KEY_0 + (name[0] - '0');
  throw InputError(where, "unknown key '" + name + "'");
}

// CPU time of the whole process (all threads: UI, llvmpipe, the detector), ms.
double processCpuMs() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) * 1e3 +
         static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) / 1e3;
}

double loadAverage() {
  double load[1] = {0};
  return getloadavg(load, 1) == 1 ? load[0] : -1;
}

// "fruit-top", "cutting-point", "centreline:I", "width:I:a" (or ":b") of labelled target t.
std::optional<PointRef> labelPointRef(int t, const std::string& what) {
  if (what == "fruit-top") return PointRef{t, PointRole::FruitTop, 0, 0};
  if (what == "cutting-point") return PointRef{t, PointRole::CuttingPoint, 0, 0};
  int item = -1, used = 0;
  char end = 0;
  if ((std::sscanf(what.c_str(), "centreline:%d%n", &item, &used) == 1 ||
       std::sscanf(what.c_str(), "centerline:%d%n", &item, &used) == 1) &&
      used == static_cast<int>(what.size()))
    return PointRef{t, PointRole::Centerline, item, 0};
  if (std::sscanf(what.c_str(), "width:%d:%c%n", &item, &end, &used) == 2 && used == static_cast<int>(what.size()) &&
      (end == 'a' || end == 'b'))
    return PointRef{t, PointRole::WidthEnd, item, end == 'a' ? 0 : 1};
  return std::nullopt;
}

std::string selectionText(const PickId& id) {
  switch (id.kind) {
    case PickKind::None:
      return "none";
    case PickKind::Node:
      return "node " + std::to_string(id.target) + " " + std::to_string(id.direction) + " " + std::to_string(id.index);
    case PickKind::CuttingPoint:
      return "cut " + std::to_string(id.target);
    default:
      return std::string(scene::pickKindName(id.kind)) + " " + std::to_string(id.index);
  }
}

}  // namespace

int StudioApp::runScript(const Script& script) { return ScriptRunner(*this, script).run(); }

const std::map<std::string, ScriptRunner::Handler>& ScriptRunner::verbTable() {
  static const std::map<std::string, Handler> table = {
      {"open", &ScriptRunner::open},
      {"wait-detection", &ScriptRunner::waitDetection},
      {"stage", &ScriptRunner::stage},
      {"key", &ScriptRunner::key},
      {"click", &ScriptRunner::clickAt},
      {"drag", &ScriptRunner::dragAt},
      {"wheel", &ScriptRunner::wheel},
      {"click-node", &ScriptRunner::clickElement},
      {"click-cut", &ScriptRunner::clickElement},
      {"select-node", &ScriptRunner::selectNode},
      {"select-target", &ScriptRunner::selectTarget},
      {"set", &ScriptRunner::set},
      {"tool", &ScriptRunner::tool},
      {"label-from-detection", &ScriptRunner::fromDetection},
      {"save-labels", &ScriptRunner::saveLabels},
      {"camera", &ScriptRunner::camera},
      {"orbit", &ScriptRunner::orbit},
      {"wait", &ScriptRunner::wait},
      {"screenshot", &ScriptRunner::screenshot},
      {"view-screenshot", &ScriptRunner::viewScreenshot},
      {"reset-timer", &ScriptRunner::resetTimer},
      {"print-timer", &ScriptRunner::printTimer},
      {"print-scene", &ScriptRunner::printScene},
      {"image-layout", &ScriptRunner::imageLayout},
      {"image-tab", &ScriptRunner::imageTab},
      {"image-click", &ScriptRunner::imageClick},
      {"image-drag", &ScriptRunner::imageDrag},
      {"image-zoom", &ScriptRunner::imageZoom},
      {"image-fit", &ScriptRunner::imageFit},
      {"image-layer", &ScriptRunner::imageLayer},
      {"image-stretch", &ScriptRunner::imageStretch},
      {"new-label-target", &ScriptRunner::newLabelTarget},
      {"label-target", &ScriptRunner::labelTarget},
      {"peduncle-visible", &ScriptRunner::peduncleVisible},
      {"refit-open", &ScriptRunner::refit},
      {"refit-stats", &ScriptRunner::refit},
      {"refit-svm", &ScriptRunner::refit},
      {"refit-compare", &ScriptRunner::refit},
      {"refit-write-stats", &ScriptRunner::refit},
      {"refit-write-svm", &ScriptRunner::refit},
      {"expect", &ScriptRunner::expect},
      {"quit", &ScriptRunner::quit},
  };
  return table;
}

const std::map<std::string, ScriptRunner::Handler>& ScriptRunner::expectTable() {
  static const std::map<std::string, Handler> table = {
      {"stage", &ScriptRunner::expectStage},
      {"selection", &ScriptRunner::expectSelection},
      {"targets", &ScriptRunner::expectTargets},
      {"pixel", &ScriptRunner::expectPixel},
      {"labels", &ScriptRunner::expectLabels},
      {"image-selection", &ScriptRunner::expectImageSelection},
      {"label-width", &ScriptRunner::expectLabelWidth},
      {"label-point", &ScriptRunner::expectLabelPoint},
      {"status-contains", &ScriptRunner::expectStatus},
      {"refit-stats", &ScriptRunner::expectRefitStats},
      {"refit-table", &ScriptRunner::expectRefitTable},
  };
  return table;
}

ScriptRunner::ScriptRunner(StudioApp& app, const Script& script)
    : app_(app), script_(script), base_(fs::path(script.file).parent_path()) {
  park();
}

int ScriptRunner::run() {
  cpu_at_reset_ = processCpuMs();
  for (const ScriptAction& a : script_.actions) {
    action_ = &a;
    where_ = script_.file + ":" + std::to_string(a.line);
    try {
      const auto it = verbTable().find(a.verb);
      if (it == verbTable().end()) error("the studio cannot run '" + a.verb + "'");
      (this->*(it->second))();
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      return 2;
    }
    if (quit_ || app_.windowClosing()) break;
  }
  return failures_ == 0 ? 0 : 1;
}

std::string ScriptRunner::joined(std::size_t from) const {
  std::string s;
  for (std::size_t i = from; i < argCount(); ++i) s += (i > from ? " " : "") + arg(i);
  return s;
}

std::string ScriptRunner::path(const std::string& p) const {
  return fs::path(p).is_absolute() || base_.empty() ? p : (base_ / p).string();
}

void ScriptRunner::error(const std::string& what) const { throw InputError(where_, what); }

void ScriptRunner::fail(const std::string& what) {
  std::cerr << where_ << ": expectation failed: " << action_->text() << " (" << what << ")\n";
  ++failures_;
}

// ---------------------------------------------------------------- synthetic input

void ScriptRunner::park() {
  input_.has_mouse = true;
  input_.x = input_.y = -FLT_MAX;
  input_.buttons = {false, false, false};
}

void ScriptRunner::frames(int n, RgbImage* capture) {
  for (int i = 0; i < n; ++i) {
    app_.frame(&input_, i + 1 == n ? capture : nullptr);
    input_.keys_pressed.clear();
    input_.wheel = 0;
    input_.ctrl = input_.shift = false;
  }
}

void ScriptRunner::click(float x, float y, int button) {
  input_.x = x;
  input_.y = y;
  frames(1);  // hover first, as a real cursor would
  input_.buttons[button] = true;
  frames(1);
  input_.buttons[button] = false;
  frames(1);
  park();
  frames(1);  // the selection is drawn
}

void ScriptRunner::drag(float x0, float y0, float x1, float y1, int steps, int button) {
  input_.x = x0;
  input_.y = y0;
  frames(1);
  input_.buttons[button] = true;
  frames(1);
  for (int i = 1; i <= steps; ++i) {
    const float t = static_cast<float>(i) / static_cast<float>(steps);
    input_.x = x0 + (x1 - x0) * t;
    input_.y = y0 + (y1 - y0) * t;
    frames(1);
  }
  input_.buttons[button] = false;
  frames(1);
  park();
}

Eigen::Vector2f ScriptRunner::imageToWindow(float x, float y) const {
  if (!app_.imageShown() || !app_.imageView().available()) error("no image shown (image-tab image?)");
  const auto w = app_.windowPixelOfImage(Eigen::Vector2d(x, y));
  if (!w || !app_.imageRect().contains(w->x(), w->y()))
    error("image pixel " + arg(0) + " " + arg(1) + " is outside the image panel");
  return *w;
}

// ---------------------------------------------------------------- documents, stage, selection

void ScriptRunner::open() {
  app_.open(path(arg(0)));
  frames(1);
  if (!app_.lastError().empty()) error(app_.lastError());
}

void ScriptRunner::waitDetection() {
  if (!app_.waitForDetection())
    error("detection failed: " + (app_.lastError().empty() ? std::string("no capture") : app_.lastError()));
  frames(1);
}

void ScriptRunner::stage() {
  const auto s = scene::stageFromName(arg(0));
  if (!s) error("unknown stage '" + arg(0) + "' (one of " + scene::stageNameList() + ")");
  app_.setStage(*s);
  frames(1);
}

void ScriptRunner::key() {
  bool ctrl = false, shift = false;
  for (std::size_t i = 1; i < argCount(); ++i) {
    if (arg(i) == "ctrl")
      ctrl = true;
    else if (arg(i) == "shift")
      shift = true;
    else
      error("unknown modifier '" + arg(i) + "'");
  }
  input_.keys_pressed = {keyCode(arg(0), where_)};
  input_.ctrl = ctrl;
  input_.shift = shift;
  frames(1);
  frames(1);
}

void ScriptRunner::clickAt() { click(num(0), num(1), argCount() > 2 && arg(2) == "right" ? 1 : 0); }

void ScriptRunner::dragAt() {
  const int steps = argCount() > 4 && arg(4) != "right" ? integer(4) : 10;
  const bool right = action_->args.back() == "right";
  drag(num(0), num(1), num(2), num(3), std::max(1, steps), right ? 1 : 0);
}

void ScriptRunner::wheel() {
  input_.x = num(0);
  input_.y = num(1);
  input_.wheel = num(2);
  frames(1);
  park();
  frames(1);
}

void ScriptRunner::clickElement() {
  const Trace* trace = app_.trace();
  if (!trace) error("no trace shown");
  PickId id;
  if (action_->verb == "click-node") {
    id.kind = PickKind::Node;
    id.target = integer(0);
    id.direction = integer(1);
    id.index = integer(2);
  } else {
    id.kind = PickKind::CuttingPoint;
    id.target = id.index = integer(0);
  }
  const auto world = pickPosition(*trace, id);
  if (!world) error("no such element in the trace");
  const auto pixel = app_.windowPixelOf(*world);
  if (!pixel || !app_.viewRect().contains(pixel->x(), pixel->y())) error("the element is not inside the view");
  click(pixel->x(), pixel->y(), 0);
}

void ScriptRunner::selectNode() {
  PickId id;
  id.kind = PickKind::Node;
  id.target = integer(0);
  id.direction = integer(1);
  id.index = integer(2);
  app_.select(id);
  frames(1);
}

void ScriptRunner::selectTarget() {
  app_.selectTarget(integer(0));
  frames(1);
}

void ScriptRunner::set() {
  app_.setParameter(arg(0), arg(1));
  frames(1);
}

// ---------------------------------------------------------------- labels

void ScriptRunner::tool() {
  static const std::map<std::string, LabelTool> tools = {
      {"inspect", LabelTool::None},          {"fruit-top", LabelTool::FruitTop},
      {"centreline", LabelTool::Centerline}, {"centerline", LabelTool::Centerline},
      {"width", LabelTool::Width},           {"cutting-point", LabelTool::CuttingPoint},
      {"brush", LabelTool::Brush},           {"rectangle", LabelTool::Rectangle}};
  const auto it = tools.find(arg(0));
  if (it == tools.end()) error("unknown tool '" + arg(0) + "'");
  app_.labels().setTool(it->second);
  frames(2);
}

void ScriptRunner::fromDetection() {
  LabelSession& labels = app_.labels();
  const Trace* trace = app_.trace();
  if (!trace || !labels.document()) error("no capture with labels open");
  const int t = integer(0);
  if (t < 0 || t >= static_cast<int>(trace->targets.size())) error("no detection target " + arg(0));
  labels.addTarget(labelFromDetection(*trace, t));
  frames(1);
}

void ScriptRunner::saveLabels() {
  app_.saveLabels();
  const AnnotationDocument* doc = app_.labels().document();
  if (!doc || doc->dirty()) error("labels not saved: " + app_.status());
}

void ScriptRunner::newLabelTarget() {
  LabelSession& labels = app_.labels();
  if (!labels.document()) error("no capture with labels open");
  labels.addTarget(LabelledTarget{});
  frames(1);
}

void ScriptRunner::labelTarget() {
  LabelSession& labels = app_.labels();
  const int t = integer(0);
  if (!labels.document() || t < 0 || t >= labels.targetCount()) error("no labelled target " + arg(0));
  labels.setActiveTarget(t);
  frames(1);
}

void ScriptRunner::peduncleVisible() {
  if (arg(0) != "yes" && arg(0) != "no") error("peduncle-visible yes|no");
  LabelSession& labels = app_.labels();
  if (!labels.document() || labels.activeTarget() < 0) error("no active labelled target");
  labels.setPeduncleVisible(labels.activeTarget(), arg(0) == "yes");
  frames(1);
}

// ---------------------------------------------------------------- view, frames, timing

void ScriptRunner::camera() {
  app_.cameraPreset(joined(0));
  frames(1);
}

void ScriptRunner::orbit() {
  const int steps = std::max(1, integer(1));
  const double step = num(0) / static_cast<float>(steps);
  for (int i = 0; i < steps; ++i) {
    app_.orbit(step, 0);
    frames(1);
  }
}

void ScriptRunner::wait() { frames(std::max(0, integer(0))); }

void ScriptRunner::screenshot() {
  RgbImage image;
  frames(1, &image);
  savePng(image, path(arg(0)));
}

void ScriptRunner::viewScreenshot() {
  frames(1);
  app_.saveViewScreenshot(path(arg(0)));
}

void ScriptRunner::resetTimer() {
  app_.frameTimer().reset();
  app_.view().resetRenderTimes();
  cpu_at_reset_ = processCpuMs();
}

void ScriptRunner::printTimer() {
  const FrameStats s = app_.frameTimer().stats();
  const auto& renders = app_.view().renderTimes();
  double render_sum = 0;
  for (double r : renders) render_sum += r;
  std::printf(
      "%s: %d frames, mean %.1f ms, median %.1f ms, p95 %.1f ms, max %.1f ms (%.1f fps); "
      "VTK renders %zu, mean %.1f ms; CPU %.1f ms per frame (all threads); last stage step %.1f ms, "
      "last re-run %.1f ms (detect %.1f ms), scene build %.1f ms; load average %.2f\n",
      arg(0).c_str(), s.frames, s.mean_ms, s.median_ms, s.p95_ms, s.max_ms, s.fps(), renders.size(),
      renders.empty() ? 0.0 : render_sum / static_cast<double>(renders.size()),
      s.frames > 0 ? (processCpuMs() - cpu_at_reset_) / (s.frames + 1) : 0.0, app_.lastStageLatencyMs(),
      app_.lastRerunLatencyMs(), app_.lastDetectMs(), app_.view().lastBuildMs(), loadAverage());
  std::fflush(stdout);
}

void ScriptRunner::printScene() {
  std::printf("stage %s:\n%s", scene::stageName(app_.stage()), app_.view().describeStage(app_.stage()).c_str());
  std::fflush(stdout);
}

void ScriptRunner::quit() { quit_ = true; }

// ---------------------------------------------------------------- image panel

void ScriptRunner::imageLayout() {
  if (arg(0) != "side" && arg(0) != "tabbed") error("image-layout side|tabbed");
  app_.setImageSideBySide(arg(0) == "side");
  frames(2);
}

void ScriptRunner::imageTab() {
  if (arg(0) != "3d" && arg(0) != "image") error("image-tab 3d|image");
  app_.showImageTab(arg(0) == "image");
  frames(2);
}

void ScriptRunner::imageClick() {
  const auto w = imageToWindow(num(0), num(1));
  click(w.x(), w.y(), argCount() > 2 && arg(2) == "right" ? 1 : 0);
}

void ScriptRunner::imageDrag() {
  const auto w0 = imageToWindow(num(0), num(1)), w1 = imageToWindow(num(2), num(3));
  drag(w0.x(), w0.y(), w1.x(), w1.y(), argCount() > 4 ? std::max(1, integer(4)) : 10, 0);
}

void ScriptRunner::imageZoom() {
  app_.imageView().setZoom(num(0), Eigen::Vector2d(num(1), num(2)));
  frames(1);
}

void ScriptRunner::imageFit() {
  app_.imageView().fit();
  frames(1);
}

void ScriptRunner::imageLayer() {
  const auto layer = scene::imageLayerFromName(arg(0));
  if (!layer) error("unknown image layer '" + arg(0) + "'");
  if (arg(1) != "on" && arg(1) != "off") error("image-layer NAME on|off [OPACITY]");
  ImageView& view = app_.imageView();
  view.layers().enabled(*layer) = arg(1) == "on";
  if (argCount() > 2) view.layers().alpha(*layer) = std::clamp(num(2), 0.f, 1.f);
  view.layersChanged();
  frames(1);
}

void ScriptRunner::imageStretch() {
  if (arg(0) != "on" && arg(0) != "off") error("image-stretch on|off");
  ImageView& view = app_.imageView();
  view.layers().stretch_color = arg(0) == "on";
  view.layersChanged();
  frames(1);
}

// ---------------------------------------------------------------- refit

void ScriptRunner::refit() {
  constexpr auto kPollPause = std::chrono::milliseconds(10);  // frames while a refit job runs
  const std::string& v = action_->verb;
  RefitSession& session = app_.refit();
  app_.refitView().open = true;
  frames(1);  // the window binds itself to the open dataset
  bool ok = true;
  if (v == "refit-stats") {
    ok = session.fitStats();
  } else if (v == "refit-svm" || v == "refit-compare") {
    if (v == "refit-svm")
      session.startSvm();
    else
      session.startCompare(app_.config());
    while (session.svmBusy() || session.compareBusy()) {
      frames(1);
      std::this_thread::sleep_for(kPollPause);
    }
    ok = session.error().empty() && (v == "refit-svm" ? session.svm().has_value() : session.comparison().has_value());
  } else if (v == "refit-write-stats") {
    ok = session.writeStats(path(arg(0)));
  } else if (v == "refit-write-svm") {
    ok = session.writeSvm(path(arg(0)));
  }
  if (!ok) fail(session.error().empty() ? "no result" : session.error());
  frames(1);
}

// ---------------------------------------------------------------- expectations

void ScriptRunner::expect() {
  const std::string& what = arg(0);
  const auto it = expectTable().find(what);
  if (it != expectTable().end())
    (this->*(it->second))();
  else if (what.rfind("refit-", 0) == 0)
    fail("unknown refit expectation");
  else
    error("unknown expectation '" + what + "'");
}

void ScriptRunner::expectStage() {
  const char* shown = scene::stageName(app_.stage());
  if (argCount() < 2 || shown != arg(1)) fail(std::string("stage is ") + shown);
}

void ScriptRunner::expectSelection() {
  const std::string want = joined(1), have = selectionText(app_.selection());
  const bool kind_only = argCount() == 2 && want != "none";
  if (kind_only ? have.rfind(want, 0) != 0 : have != want) fail("selection is " + have);
}

void ScriptRunner::expectTargets() {
  const Trace* trace = app_.trace();
  if (!trace) {
    fail("no trace");
    return;
  }
  const int n = static_cast<int>(trace->targets.size());
  int accepted = 0;
  for (const auto& t : trace->targets) accepted += t.accepted;
  if (n != integer(1)) fail(std::to_string(n) + " targets");
  if (argCount() >= 4 && arg(2) == "accepted" && accepted != integer(3)) fail(std::to_string(accepted) + " accepted");
}

void ScriptRunner::expectPixel() {
  if (argCount() != 7) error("expect pixel X Y R G B TOLERANCE");
  RgbImage image;
  frames(1, &image);
  const int x = integer(1), y = integer(2), tol = integer(6);
  if (x < 0 || y < 0 || x >= image.width || y >= image.height) {
    fail("outside the window");
    return;
  }
  const auto px = image.at(x, y);
  if (std::abs(px[0] - integer(3)) > tol || std::abs(px[1] - integer(4)) > tol || std::abs(px[2] - integer(5)) > tol)
    fail("pixel is " + std::to_string(px[0]) + " " + std::to_string(px[1]) + " " + std::to_string(px[2]));
}

void ScriptRunner::expectLabels() {
  const LabelSession& labels = app_.labels();
  const int n = labels.document() ? labels.targetCount() : -1;
  if (argCount() < 2 || n != integer(1)) fail(std::to_string(n) + " labelled targets");
}

void ScriptRunner::expectImageSelection() {
  const auto px = app_.imageSelectionPixel();
  if (argCount() != 4) error("expect image-selection X Y TOL");
  if (!px)
    fail("nothing selected on the image");
  else if ((*px - Eigen::Vector2d(num(1), num(2))).norm() > num(3))
    fail("selection is at " + std::to_string(px->x()) + ", " + std::to_string(px->y()));
}

void ScriptRunner::expectLabelWidth() {
  if (argCount() != 4) error("expect label-width T MM TOL");
  const int t = integer(1);
  const AnnotationDocument* doc = app_.labels().document();
  std::optional<double> w;
  if (doc && t >= 0 && t < static_cast<int>(doc->labels().targets.size())) w = doc->labels().targets[t].meanWidth();
  if (!w)
    fail("no width on labelled target " + arg(1));
  else if (std::abs(*w * 1e3 - num(2)) > num(3))
    fail("width is " + std::to_string(*w * 1e3) + " mm");
}

void ScriptRunner::expectLabelPoint() {
  if (argCount() != 6 && argCount() != 7) error("expect label-point T WHAT X Y TOL [estimated|measured]");
  const auto ref = labelPointRef(integer(1), arg(2));
  if (!ref) error("label point is fruit-top, cutting-point, centreline:I or width:I:a|b, not '" + arg(2) + "'");
  const AnnotationDocument* doc = app_.labels().document();
  const LabelPoint* p = doc ? findPoint(doc->labels(), *ref) : nullptr;
  const scene::CaptureImage* image = app_.imageView().image();
  const auto px = p && image ? image->project(p->position) : std::nullopt;
  if (!px) {
    fail("no " + arg(2) + " on labelled target " + arg(1) + " shown on the image");
    return;
  }
  if ((*px - Eigen::Vector2d(num(3), num(4))).norm() > num(5))
    fail(arg(2) + " is at " + std::to_string(px->x()) + ", " + std::to_string(px->y()));
  if (argCount() == 7 && (arg(6) == "estimated") != p->estimated)
    fail(arg(2) + (p->estimated ? " is estimated" : " is measured"));
}

void ScriptRunner::expectStatus() {
  const std::string text = joined(1);
  if (app_.status().find(text) == std::string::npos) fail("status is '" + app_.status() + "'");
}

void ScriptRunner::expectRefitStats() {
  const RefitSession& session = app_.refit();
  const int n = session.stats() ? session.stats()->stats.samples : -1;
  if (argCount() != 2 || n != integer(1)) fail(std::to_string(n) + " peduncles");
}

void ScriptRunner::expectRefitTable() {
  const auto& c = app_.refit().comparison();
  const auto bin = std::find(EvalReport::kBins.begin(), EvalReport::kBins.end(), argCount() > 1 ? arg(1) : "");
  if (!c || argCount() != 3 || bin == EvalReport::kBins.end()) {
    fail(c ? "expect refit-table BIN N" : "no comparison");
    return;
  }
  const std::size_t i = static_cast<std::size_t>(bin - EvalReport::kBins.begin());
  if (c->before.bins[i].samples != integer(2) || c->after.bins[i].samples != integer(2))
    fail(std::to_string(c->before.bins[i].samples) + " / " + std::to_string(c->after.bins[i].samples) + " samples");
}

}  // namespace cutpoint::studio
