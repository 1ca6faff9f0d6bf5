// Executes the action scripts of script.h against a running StudioApp, frame
// by frame, with synthetic mouse and keys. It uses only the application's
// public API (and its sessions'), so it drives what a user could do; each
// verb and each expectation is one entry of a table.
#pragma once
#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <string>

#include "cutpoint/studio/gl_window.h"
#include "cutpoint/studio/image.h"
#include "cutpoint/studio/script.h"

namespace cutpoint::studio {

class StudioApp;

class ScriptRunner {
 public:
  ScriptRunner(StudioApp& app, const Script& script);
  // 0 when every expectation held, 1 when one failed, 2 when an action could
  // not be carried out (the error is printed to stderr).
  int run();
  static bool runs(const std::string& verb) { return verbTable().count(verb) != 0; }

 private:
  using Handler = void (ScriptRunner::*)();
  static const std::map<std::string, Handler>& verbTable();
  static const std::map<std::string, Handler>& expectTable();

  // The action being run.
  const std::string& arg(std::size_t i) const { return action_->args[i]; }
  std::size_t argCount() const { return action_->args.size(); }
  float num(std::size_t i) const { return scriptFloat(script_, *action_, i); }
  int integer(std::size_t i) const { return scriptInt(script_, *action_, i); }
  std::string joined(std::size_t from) const;
  std::string path(const std::string& p) const;  // relative to the script's folder
  [[noreturn]] void error(const std::string& what) const;
  void fail(const std::string& what);  // an expectation that did not hold

  // Synthetic input; the mouse rests outside every window.
  void park();
  void frames(int n, RgbImage* capture = nullptr);
  void click(float x, float y, int button);
  void drag(float x0, float y0, float x1, float y1, int steps, int button);
  Eigen::Vector2f imageToWindow(float x, float y) const;  // an image pixel, as the image panel lays it out

  // Verbs.
  void open();
  void waitDetection();
  void stage();
  void key();
  void clickAt();
  void dragAt();
  void wheel();
  void clickElement();  // click-node, click-cut
  void selectNode();
  void selectTarget();
  void set();
  void tool();
  void fromDetection();  // label-from-detection
  void saveLabels();
  void camera();
  void orbit();
  void wait();
  void screenshot();
  void viewScreenshot();
  void resetTimer();
  void printTimer();
  void printScene();
  void imageLayout();
  void imageTab();
  void imageClick();
  void imageDrag();
  void imageZoom();
  void imageFit();
  void imageLayer();
  void imageStretch();
  void newLabelTarget();
  void labelTarget();
  void peduncleVisible();
  void refit();  // refit-open, refit-stats, refit-svm, refit-compare, refit-write-*
  void expect();
  void quit();

  // Expectations (`expect WHAT ...`).
  void expectStage();
  void expectSelection();
  void expectTargets();
  void expectPixel();
  void expectLabels();
  void expectImageSelection();
  void expectLabelWidth();
  void expectLabelPoint();
  void expectStatus();
  void expectRefitStats();
  void expectRefitTable();

  StudioApp& app_;
  const Script& script_;
  std::filesystem::path base_;
  SyntheticInput input_;
  const ScriptAction* action_ = nullptr;
  std::string where_;  // file:line of the action
  int failures_ = 0;
  double cpu_at_reset_ = 0;
  bool quit_ = false;
};

}  // namespace cutpoint::studio
