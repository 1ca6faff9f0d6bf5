// `cutpoint-studio`: the desktop studio (GLFW + Dear ImGui + VTK). Also the
// headless paths the tests and the documentation use: --screenshot saves one
// frame of the whole window at a stage and exits; --script runs an action
// script (ui/studio/script.h) against the real application.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "cutpoint/io/errors.h"
#include "cutpoint/render/display.h"
#include "cutpoint/scene/stage.h"
#include "cutpoint/studio/script.h"
#include "cutpoint/studio/studio_app.h"

namespace {

Eigen::Vector3f parseUp(const std::string& text) {
  std::stringstream ss(text);
  std::string part;
  std::vector<float> v;
  while (std::getline(ss, part, ',')) {
    try {
      std::size_t used = 0;
      v.push_back(std::stof(part, &used));
      if (used != part.size()) throw std::invalid_argument(part);
    } catch (const std::exception&) {
      throw cutpoint::InputError("--up", "'" + text + "' is not X,Y,Z");
    }
  }
  if (v.size() != 3) throw cutpoint::InputError("--up", "'" + text + "' is not X,Y,Z");
  const Eigen::Vector3f up(v[0], v[1], v[2]);
  if (!up.allFinite() || up.norm() < 1e-6f) throw cutpoint::InputError("--up", "must be a finite non-zero vector");
  return up.normalized();
}

void parseSize(const std::string& text, int& w, int& h) {
  char x = 0;
  std::stringstream ss(text);
  if (!(ss >> w >> x >> h) || (x != 'x' && x != 'X') || !ss.eof() || w < 320 || h < 240 || w > 8192 || h > 8192)
    throw cutpoint::InputError("--size", "'" + text + "' is not WIDTHxHEIGHT between 320x240 and 8192x8192");
}

}  // namespace

int main(int argc, char** argv) {
  using namespace cutpoint;
  CLI::App cli{"cutpoint-studio: step through a peduncle detection (raw cloud to cutting point)"};
  std::string input, stage, screenshot, size, script_file, config_file, up, camera;
  cli.add_option("input", input, "capture (.pcd, .ply, .rgbd.json) or a folder of captures");
  cli.add_option("--stage", stage, "stage to show: " + scene::stageNameList());
  cli.add_option("--camera", camera, "view once the capture shows: front side top \"target N\"");
  cli.add_option("--screenshot", screenshot, "save one frame of the whole window (PNG) and exit");
  cli.add_option("--size", size, "window size WxH (default: the saved one; 1600x900 for --screenshot)");
  cli.add_option("--script", script_file, "run an action script (tests, documentation) and exit");
  cli.add_option("--config", config_file, "detector config JSON");
  cli.add_option("--up", up, "up vector X,Y,Z in the camera frame (wins over the manifest)");
  CLI11_PARSE(cli, argc, argv);

  try {
    studio::StudioOptions options;
    options.input = input;
    options.config_file = config_file;
    options.camera = camera;
    if (!up.empty()) options.up = parseUp(up);
    if (!stage.empty()) {
      if (!scene::stageFromName(stage))
        throw InputError("--stage", "unknown stage '" + stage + "' (one of " + scene::stageNameList() + ")");
      options.stage = stage;
    }
    const bool headless = !screenshot.empty() || !script_file.empty();
    if (!screenshot.empty() && !script_file.empty())
      throw InputError("--screenshot", "use either --screenshot or --script, not both");
    if (!screenshot.empty() && input.empty()) throw InputError("--screenshot", "needs a capture to open");
    if (headless) {
      // Scripted runs are reproducible: saved preferences and layout are
      // neither read nor written, and frames are not throttled.
      options.persist = false;
      options.vsync = false;
      options.width = 1600;
      options.height = 900;
      if (options.stage.empty()) options.stage = "raw";
    }
    if (!size.empty()) parseSize(size, options.width, options.height);
    studio::Script script;
    if (!script_file.empty()) script = studio::loadScript(script_file);  // typos fail before a window opens

    scene::ensureDisplay();
    studio::StudioApp app(options);
    app.init();
    if (!screenshot.empty()) {
      // Whatever went wrong with the input (unreadable capture, bad config
      // files, no such target for --camera) is one line and status 2.
      const bool shown = app.lastError().empty() && app.waitForDetection();
      for (int i = 0; shown && i < 3; ++i) app.frame();  // panels settle their sizes, the camera applies
      if (!shown || !app.lastError().empty()) {
        std::cerr << "error: " << app.lastError() << "\n";
        return 2;
      }
      app.saveScreenshot(screenshot);
      return 0;
    }
    if (!script_file.empty()) return app.runScript(script);
    return app.run();
  } catch (const InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const scene::DisplayError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 3;
  }
}
