// The GLFW window, its OpenGL 3.2 core context and the Dear ImGui context
// with the GLFW + OpenGL3 backends. It also owns the synthetic input a script
// or test feeds in (mouse position, buttons, wheel, keys), applied after the
// backend's own input so a headless run drives the very same widgets a user
// would, and the read-back of the whole window for screenshots.
#pragma once
#include <array>
#include <deque>
#include <string>
#include <vector>

#include "cutpoint/studio/image.h"

struct GLFWwindow;

namespace cutpoint::studio {

struct WindowOptions {
  int width = 1600, height = 900;
  std::string title = "cutpoint studio";
  std::string ini_file;   // empty: ImGui layout is not saved (scripts, screenshots)
  std::string font_file;  // empty: ImGui's built-in font
  float font_size = 15.f;
  bool visible = true;
  bool vsync = true;
};

// One frame of synthetic input. Mouse coordinates are window pixels from the
// top-left corner.
struct SyntheticInput {
  bool has_mouse = false;
  float x = 0, y = 0;
  std::array<bool, 3> buttons{false, false, false};
  float wheel = 0;
  std::vector<int> keys_pressed;  // GLFW key codes, pressed this frame and released next
  bool ctrl = false, shift = false;
};

class GlWindow {
 public:
  GlWindow() = default;
  ~GlWindow();
  GlWindow(const GlWindow&) = delete;
  GlWindow& operator=(const GlWindow&) = delete;

  // Throws std::runtime_error with one clear line when no window can be made.
  void create(const WindowOptions& options);
  bool shouldClose() const;
  // Sleeps until an input event arrives or `seconds` pass (idle frames).
  void waitEvents(double seconds);
  void requestClose();

  // Polls events, starts the ImGui frame and applies `input` (if any).
  void beginFrame(const SyntheticInput* input);
  // Renders ImGui over a cleared framebuffer. If `capture` is given, the
  // whole window is read back into it before the buffers are swapped.
  void endFrame(const std::array<float, 3>& clear, RgbImage* capture);

  int width() const { return fb_width_; }
  int height() const { return fb_height_; }
  void setSize(int width, int height);
  std::vector<std::string> takeDroppedFiles();
  GLFWwindow* handle() const { return window_; }

 private:
  static void onDrop(GLFWwindow* window, int count, const char** paths);
  void releaseSyntheticKeys();

  GLFWwindow* window_ = nullptr;
  bool imgui_ready_ = false;
  std::string ini_file_;
  int fb_width_ = 0, fb_height_ = 0;
  std::deque<std::string> dropped_;
  std::vector<int> keys_to_release_;
};

}  // namespace cutpoint::studio
