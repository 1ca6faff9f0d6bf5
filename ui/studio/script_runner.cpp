// StudioApp::runScript: executes the action scripts of script.h against the
// running application, frame by frame, with synthetic mouse and keys.
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <sys/resource.h>

#include <algorithm>
#include <cfloat>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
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

std::string joined(const ScriptAction& a, std::size_t from) {
  std::string s;
  for (std::size_t i = from; i < a.args.size(); ++i) s += (i > from ? " " : "") + a.args[i];
  return s;
}

// Drives the app with synthetic input; the mouse rests outside every window.
class Driver {
 public:
  explicit Driver(StudioApp& app) : app_(app) { park(); }
  void park() {
    in_.has_mouse = true;
    in_.x = in_.y = -FLT_MAX;
    in_.buttons = {false, false, false};
  }
  void frames(int n, RgbImage* capture = nullptr) {
    for (int i = 0; i < n; ++i) {
      app_.frame(&in_, i + 1 == n ? capture : nullptr);
      in_.keys_pressed.clear();
      in_.wheel = 0;
      in_.ctrl = in_.shift = false;
    }
  }
  void click(float x, float y, int button) {
    in_.x = x;
    in_.y = y;
    frames(1);  // hover first, as a real cursor would
    in_.buttons[button] = true;
    frames(1);
    in_.buttons[button] = false;
    frames(1);
    park();
    frames(1);  // the selection is drawn
  }
  void drag(float x0, float y0, float x1, float y1, int steps, int button) {
    in_.x = x0;
    in_.y = y0;
    frames(1);
    in_.buttons[button] = true;
    frames(1);
    for (int i = 1; i <= steps; ++i) {
      const float t = static_cast<float>(i) / steps;
      in_.x = x0 + (x1 - x0) * t;
      in_.y = y0 + (y1 - y0) * t;
      frames(1);
    }
    in_.buttons[button] = false;
    frames(1);
    park();
  }
  void wheel(float x, float y, float amount) {
    in_.x = x;
    in_.y = y;
    in_.wheel = amount;
    frames(1);
    park();
    frames(1);
  }
  void key(int code, bool ctrl, bool shift) {
    in_.keys_pressed = {code};
    in_.ctrl = ctrl;
    in_.shift = shift;
    frames(1);
    frames(1);
  }

 private:
  StudioApp& app_;
  SyntheticInput in_;
};

// CPU time of the whole process (all threads: UI, llvmpipe, the detector), ms.
double processCpuMs() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return (u.ru_utime.tv_sec + u.ru_stime.tv_sec) * 1e3 + (u.ru_utime.tv_usec + u.ru_stime.tv_usec) / 1e3;
}

double loadAverage() {
  double load[1] = {0};
  return getloadavg(load, 1) == 1 ? load[0] : -1;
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

// The image-* actions and the image labelling helpers (issue 11).
template <typename Num, typename Integer, typename DriverT>
void StudioApp::runImageAction(const ScriptAction& a, const std::string& where, Num num, Integer integer,
                               DriverT& driver) {
  const std::string& v = a.verb;
  auto imageToWindow = [&](float x, float y) {
    if (!image_shown_ || !image_view_.available()) throw InputError(where, "no image shown (image-tab image?)");
    const auto w = windowPixelOfImage(Eigen::Vector2d(x, y));
    if (!w || !image_rect_.contains(w->x(), w->y()))
      throw InputError(where, "image pixel " + a.args[0] + " " + a.args[1] + " is outside the image panel");
    return *w;
  };
  if (v == "image-layout") {
    if (a.args[0] != "side" && a.args[0] != "tabbed") throw InputError(where, "image-layout side|tabbed");
    setImageSideBySide(a.args[0] == "side");
    driver.frames(2);
  } else if (v == "image-tab") {
    if (a.args[0] != "3d" && a.args[0] != "image") throw InputError(where, "image-tab 3d|image");
    showImageTab(a.args[0] == "image");
    driver.frames(2);
  } else if (v == "image-click") {
    const auto w = imageToWindow(num(0), num(1));
    driver.click(w.x(), w.y(), a.args.size() > 2 && a.args[2] == "right" ? 1 : 0);
  } else if (v == "image-drag") {
    const auto w0 = imageToWindow(num(0), num(1)), w1 = imageToWindow(num(2), num(3));
    driver.drag(w0.x(), w0.y(), w1.x(), w1.y(), a.args.size() > 4 ? std::max(1, integer(4)) : 10, 0);
  } else if (v == "image-zoom") {
    image_view_.setZoom(num(0), Eigen::Vector2d(num(1), num(2)));
    driver.frames(1);
  } else if (v == "image-fit") {
    image_view_.fit();
    driver.frames(1);
  } else if (v == "image-layer") {
    const auto layer = scene::imageLayerFromName(a.args[0]);
    if (!layer) throw InputError(where, "unknown image layer '" + a.args[0] + "'");
    if (a.args[1] != "on" && a.args[1] != "off") throw InputError(where, "image-layer NAME on|off [OPACITY]");
    image_view_.layers().enabled(*layer) = a.args[1] == "on";
    if (a.args.size() > 2) image_view_.layers().alpha(*layer) = std::clamp(num(2), 0.f, 1.f);
    image_view_.layersChanged();
    driver.frames(1);
  } else if (v == "new-label-target") {
    if (!labels_doc_) throw InputError(where, "no capture with labels open");
    if (applyLabelEdit(edits::AddTarget{LabelledTarget{}, -1}))
      label_target_ = static_cast<int>(labels_doc_->labels().targets.size()) - 1;
    driver.frames(1);
  } else if (v == "label-target") {
    const int t = integer(0);
    if (!labels_doc_ || t < 0 || t >= static_cast<int>(labels_doc_->labels().targets.size()))
      throw InputError(where, "no labelled target " + a.args[0]);
    label_target_ = t;
    driver.frames(1);
  } else if (v == "peduncle-visible") {
    if (a.args[0] != "yes" && a.args[0] != "no") throw InputError(where, "peduncle-visible yes|no");
    if (!labels_doc_ || label_target_ < 0) throw InputError(where, "no active labelled target");
    setPeduncleVisible(label_target_, a.args[0] == "yes");
    driver.frames(1);
  }
}

// The refit-* actions and expectations (issue 5 items 3-5).
template <typename Path, typename Fail, typename Frame>
void StudioApp::runRefitAction(const ScriptAction& a, Path path, Fail fail, Frame frame) {
  constexpr auto kPollPause = std::chrono::milliseconds(10);  // frames while a refit job runs
  const std::string& v = a.verb;
  refit_view_.open = true;
  frame();  // the window binds itself to the open dataset
  bool ok = true;
  if (v == "refit-stats") {
    ok = refit_.fitStats();
  } else if (v == "refit-svm" || v == "refit-compare") {
    if (v == "refit-svm")
      refit_.startSvm();
    else
      refit_.startCompare(config_);
    while (refit_.svmBusy() || refit_.compareBusy()) {
      frame();
      std::this_thread::sleep_for(kPollPause);
    }
    ok = refit_.error().empty() && (v == "refit-svm" ? refit_.svm().has_value() : refit_.comparison().has_value());
  } else if (v == "refit-write-stats") {
    ok = refit_.writeStats(path(a.args[0]));
  } else if (v == "refit-write-svm") {
    ok = refit_.writeSvm(path(a.args[0]));
  }
  if (!ok) fail(refit_.error().empty() ? "no result" : refit_.error());
  frame();
}

template <typename Integer, typename Fail>
void StudioApp::expectRefit(const ScriptAction& a, Integer integer, Fail fail) {
  const std::string& what = a.args[0];
  if (what == "refit-stats") {
    const int n = refit_.stats() ? refit_.stats()->stats.samples : -1;
    if (a.args.size() != 2 || n != integer(1)) fail(std::to_string(n) + " peduncles");
  } else if (what == "refit-table") {
    const auto& c = refit_.comparison();
    const auto bin = std::find(EvalReport::kBins.begin(), EvalReport::kBins.end(), a.args.size() > 1 ? a.args[1] : "");
    if (!c || a.args.size() != 3 || bin == EvalReport::kBins.end()) {
      fail(c ? "expect refit-table BIN N" : "no comparison");
    } else {
      const std::size_t i = static_cast<std::size_t>(bin - EvalReport::kBins.begin());
      if (c->before.bins[i].samples != integer(2) || c->after.bins[i].samples != integer(2))
        fail(std::to_string(c->before.bins[i].samples) + " / " + std::to_string(c->after.bins[i].samples) + " samples");
    }
  } else {
    fail("unknown refit expectation");
  }
}

int StudioApp::runScript(const Script& script) {
  Driver driver(*this);
  const fs::path base = fs::path(script.file).parent_path();
  auto path = [&](const std::string& p) { return fs::path(p).is_absolute() || base.empty() ? p : (base / p).string(); };
  int failures = 0;
  double cpu_at_reset = processCpuMs();
  for (const ScriptAction& a : script.actions) {
    const std::string where = script.file + ":" + std::to_string(a.line);
    auto fail = [&](const std::string& what) {
      std::cerr << where << ": expectation failed: " << a.text() << " (" << what << ")\n";
      ++failures;
    };
    auto num = [&](std::size_t i) { return scriptFloat(script, a, i); };
    auto integer = [&](std::size_t i) { return scriptInt(script, a, i); };
    try {
      const std::string& v = a.verb;
      if (v == "open") {
        open(path(a.args[0]));
        driver.frames(1);
        if (!error_.empty()) throw InputError(where, error_);
      } else if (v == "wait-detection") {
        if (!waitForDetection())
          throw InputError(where, "detection failed: " + (error_.empty() ? std::string("no capture") : error_));
        driver.frames(1);
      } else if (v == "stage") {
        const auto s = scene::stageFromName(a.args[0]);
        if (!s) throw InputError(where, "unknown stage '" + a.args[0] + "' (one of " + scene::stageNameList() + ")");
        setStage(*s);
        driver.frames(1);
      } else if (v == "key") {
        bool ctrl = false, shift = false;
        for (std::size_t i = 1; i < a.args.size(); ++i) {
          if (a.args[i] == "ctrl")
            ctrl = true;
          else if (a.args[i] == "shift")
            shift = true;
          else
            throw InputError(where, "unknown modifier '" + a.args[i] + "'");
        }
        driver.key(keyCode(a.args[0], where), ctrl, shift);
      } else if (v == "click") {
        driver.click(num(0), num(1), a.args.size() > 2 && a.args[2] == "right" ? 1 : 0);
      } else if (v == "drag") {
        const int steps = a.args.size() > 4 && a.args[4] != "right" ? integer(4) : 10;
        const bool right = a.args.back() == "right";
        driver.drag(num(0), num(1), num(2), num(3), std::max(1, steps), right ? 1 : 0);
      } else if (v == "wheel") {
        driver.wheel(num(0), num(1), num(2));
      } else if (v == "click-node" || v == "click-cut") {
        if (!trace_) throw InputError(where, "no trace shown");
        PickId id;
        if (v == "click-node") {
          id.kind = PickKind::Node;
          id.target = integer(0);
          id.direction = integer(1);
          id.index = integer(2);
        } else {
          id.kind = PickKind::CuttingPoint;
          id.target = id.index = integer(0);
        }
        const auto world = pickPosition(*trace_, id);
        if (!world) throw InputError(where, "no such element in the trace");
        const auto pixel = windowPixelOf(*world);
        if (!pixel || !view_rect_.contains(pixel->x(), pixel->y()))
          throw InputError(where, "the element is not inside the view");
        driver.click(pixel->x(), pixel->y(), 0);
      } else if (v == "select-node") {
        PickId id;
        id.kind = PickKind::Node;
        id.target = integer(0);
        id.direction = integer(1);
        id.index = integer(2);
        select(id);
        driver.frames(1);
      } else if (v == "select-target") {
        selectTarget(integer(0));
        driver.frames(1);
      } else if (v == "set") {
        setParameter(a.args[0], a.args[1]);
        driver.frames(1);
      } else if (v == "tool") {
        static const std::map<std::string, LabelTool> tools = {
            {"inspect", LabelTool::None},          {"fruit-top", LabelTool::FruitTop},
            {"centreline", LabelTool::Centerline}, {"centerline", LabelTool::Centerline},
            {"width", LabelTool::Width},           {"cutting-point", LabelTool::CuttingPoint},
            {"brush", LabelTool::Brush},           {"rectangle", LabelTool::Rectangle}};
        const auto it = tools.find(a.args[0]);
        if (it == tools.end()) throw InputError(where, "unknown tool '" + a.args[0] + "'");
        setLabelTool(it->second);
        driver.frames(2);
      } else if (v == "label-from-detection") {
        if (!trace_ || !labels_doc_) throw InputError(where, "no capture with labels open");
        const int t = integer(0);
        if (t < 0 || t >= static_cast<int>(trace_->targets.size()))
          throw InputError(where, "no detection target " + a.args[0]);
        if (applyLabelEdit(edits::AddTarget{labelFromDetection(*trace_, t), -1}))
          label_target_ = static_cast<int>(labels_doc_->labels().targets.size()) - 1;
        driver.frames(1);
      } else if (v == "save-labels") {
        saveLabels();
        if (!labels_doc_ || labels_doc_->dirty()) throw InputError(where, "labels not saved: " + status_);
      } else if (v == "camera") {
        cameraPreset(joined(a, 0));
        driver.frames(1);
      } else if (v == "orbit") {
        const int steps = std::max(1, integer(1));
        const double step = num(0) / steps;
        for (int i = 0; i < steps; ++i) {
          orbit(step, 0);
          driver.frames(1);
        }
      } else if (v == "wait") {
        driver.frames(std::max(0, integer(0)));
      } else if (v == "screenshot") {
        RgbImage image;
        driver.frames(1, &image);
        savePng(image, path(a.args[0]));
      } else if (v == "view-screenshot") {
        driver.frames(1);
        saveViewScreenshot(path(a.args[0]));
      } else if (v == "reset-timer") {
        timer_.reset();
        view_.resetRenderTimes();
        cpu_at_reset = processCpuMs();
      } else if (v == "print-timer") {
        const FrameStats s = timer_.stats();
        const auto& renders = view_.renderTimes();
        double render_sum = 0;
        for (double r : renders) render_sum += r;
        std::printf(
            "%s: %d frames, mean %.1f ms, median %.1f ms, p95 %.1f ms, max %.1f ms (%.1f fps); "
            "VTK renders %zu, mean %.1f ms; CPU %.1f ms per frame (all threads); last stage step %.1f ms, "
            "last re-run %.1f ms (detect %.1f ms), scene build %.1f ms; load average %.2f\n",
            a.args[0].c_str(), s.frames, s.mean_ms, s.median_ms, s.p95_ms, s.max_ms, s.fps(), renders.size(),
            renders.empty() ? 0.0 : render_sum / renders.size(),
            s.frames > 0 ? (processCpuMs() - cpu_at_reset) / (s.frames + 1) : 0.0, stage_latency_ms_, rerun_latency_ms_,
            last_detect_ms_, view_.lastBuildMs(), loadAverage());
        std::fflush(stdout);
      } else if (v == "print-scene") {
        std::printf("stage %s:\n%s", scene::stageName(stage_), view_.describeStage(stage_).c_str());
        std::fflush(stdout);
      } else if (v.rfind("image-", 0) == 0 || v == "new-label-target" || v == "label-target" ||
                 v == "peduncle-visible") {
        runImageAction(a, where, num, integer, driver);
      } else if (v.rfind("refit-", 0) == 0) {
        runRefitAction(a, path, fail, [&] { driver.frames(1); });
      } else if (v == "expect") {
        const std::string& what = a.args[0];
        if (what.rfind("refit-", 0) == 0) {
          expectRefit(a, integer, fail);
        } else if (what == "stage") {
          if (a.args.size() < 2 || scene::stageName(stage_) != a.args[1])
            fail(std::string("stage is ") + scene::stageName(stage_));
        } else if (what == "selection") {
          const std::string want = joined(a, 1), have = selectionText(selection_);
          const bool kind_only = a.args.size() == 2 && want != "none";
          if (kind_only ? have.rfind(want, 0) != 0 : have != want) fail("selection is " + have);
        } else if (what == "targets") {
          if (!trace_) {
            fail("no trace");
          } else {
            const int n = static_cast<int>(trace_->targets.size());
            int accepted = 0;
            for (const auto& t : trace_->targets) accepted += t.accepted;
            if (n != integer(1)) fail(std::to_string(n) + " targets");
            if (a.args.size() >= 4 && a.args[2] == "accepted" && accepted != integer(3))
              fail(std::to_string(accepted) + " accepted");
          }
        } else if (what == "pixel") {
          if (a.args.size() != 7) throw InputError(where, "expect pixel X Y R G B TOLERANCE");
          RgbImage image;
          driver.frames(1, &image);
          const int x = integer(1), y = integer(2), tol = integer(6);
          if (x < 0 || y < 0 || x >= image.width || y >= image.height) {
            fail("outside the window");
          } else {
            const auto px = image.at(x, y);
            if (std::abs(px[0] - integer(3)) > tol || std::abs(px[1] - integer(4)) > tol ||
                std::abs(px[2] - integer(5)) > tol)
              fail("pixel is " + std::to_string(px[0]) + " " + std::to_string(px[1]) + " " + std::to_string(px[2]));
          }
        } else if (what == "labels") {
          const int n = labels_doc_ ? static_cast<int>(labels_doc_->labels().targets.size()) : -1;
          if (a.args.size() < 2 || n != integer(1)) fail(std::to_string(n) + " labelled targets");
        } else if (what == "image-selection") {
          const auto px = imageSelectionPixel();
          if (a.args.size() != 4) throw InputError(where, "expect image-selection X Y TOL");
          if (!px)
            fail("nothing selected on the image");
          else if ((*px - Eigen::Vector2d(num(1), num(2))).norm() > num(3))
            fail("selection is at " + std::to_string(px->x()) + ", " + std::to_string(px->y()));
        } else if (what == "label-width") {
          if (a.args.size() != 4) throw InputError(where, "expect label-width T MM TOL");
          const int t = integer(1);
          const auto* doc = labels();
          std::optional<double> w;
          if (doc && t >= 0 && t < static_cast<int>(doc->labels().targets.size()))
            w = doc->labels().targets[t].meanWidth();
          if (!w)
            fail("no width on labelled target " + a.args[1]);
          else if (std::abs(*w * 1e3 - num(2)) > num(3))
            fail("width is " + std::to_string(*w * 1e3) + " mm");
        } else if (what == "status-contains") {
          const std::string text = joined(a, 1);
          if (status_.find(text) == std::string::npos) fail("status is '" + status_ + "'");
        } else {
          throw InputError(where, "unknown expectation '" + what + "'");
        }
      } else if (v == "quit") {
        break;
      }
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      return 2;
    }
    if (window_.shouldClose()) break;
  }
  return failures == 0 ? 0 : 1;
}

}  // namespace cutpoint::studio
