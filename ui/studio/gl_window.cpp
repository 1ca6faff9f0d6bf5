#include "cutpoint/studio/gl_window.h"

#define GL_GLEXT_PROTOTYPES
#include <GL/gl.h>
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <chrono>
#include <filesystem>
#include <stdexcept>
#include <thread>

namespace cutpoint::studio {
namespace {
// VTK 9.1's OpenGL2 backend needs at least a 3.2 core context.
constexpr int kGlMajor = 3, kGlMinor = 2;
constexpr const char* kGlslVersion = "#version 150";
constexpr int kInitRetries = 40;
constexpr auto kInitRetryDelay = std::chrono::milliseconds(100);

std::string lastGlfwError() {
  const char* description = nullptr;
  glfwGetError(&description);
  return description ? description : "unknown GLFW error";
}
}  // namespace

GlWindow::~GlWindow() {
  if (imgui_ready_) {
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
  }
  if (window_) glfwDestroyWindow(window_);
  if (window_ || imgui_ready_) glfwTerminate();
}

void GlWindow::create(const WindowOptions& options) {
  // An X server resets when its last client leaves (a previous window, the
  // display check), and refuses connections meanwhile: retry for a while.
  bool ready = glfwInit();
  for (int attempt = 0; !ready && attempt < kInitRetries; ++attempt) {
    std::this_thread::sleep_for(kInitRetryDelay);
    ready = glfwInit();
  }
  if (!ready) throw std::runtime_error("cannot initialise GLFW: " + lastGlfwError());
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, kGlMajor);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, kGlMinor);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_VISIBLE, options.visible ? GLFW_TRUE : GLFW_FALSE);
  window_ = glfwCreateWindow(options.width, options.height, options.title.c_str(), nullptr, nullptr);
  if (!window_) {
    const std::string why = lastGlfwError();
    glfwTerminate();
    throw std::runtime_error("cannot open an OpenGL " + std::to_string(kGlMajor) + "." + std::to_string(kGlMinor) +
                             " window: " + why);
  }
  glfwMakeContextCurrent(window_);
  glfwSwapInterval(options.vsync ? 1 : 0);
  glfwSetWindowUserPointer(window_, this);
  glfwSetDropCallback(window_, &GlWindow::onDrop);
  glfwGetFramebufferSize(window_, &fb_width_, &fb_height_);

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  ini_file_ = options.ini_file;
  io.IniFilename = ini_file_.empty() ? nullptr : ini_file_.c_str();
  io.ConfigWindowsMoveFromTitleBarOnly = true;  // dragging in the 3D view orbits, never moves it
  std::error_code ec;
  if (!options.font_file.empty() && std::filesystem::exists(options.font_file, ec))
    io.Fonts->AddFontFromFileTTF(options.font_file.c_str(), options.font_size);
  ImGui::StyleColorsDark();
  ImGui_ImplGlfw_InitForOpenGL(window_, true);  // chains to our drop callback untouched
  ImGui_ImplOpenGL3_Init(kGlslVersion);
  imgui_ready_ = true;
}

void GlWindow::waitEvents(double seconds) { glfwWaitEventsTimeout(seconds); }

bool GlWindow::shouldClose() const { return window_ && glfwWindowShouldClose(window_); }
void GlWindow::requestClose() {
  if (window_) glfwSetWindowShouldClose(window_, GLFW_TRUE);
}

void GlWindow::setSize(int width, int height) {
  glfwSetWindowSize(window_, width, height);
  glfwPollEvents();
  glfwGetFramebufferSize(window_, &fb_width_, &fb_height_);
}

void GlWindow::onDrop(GLFWwindow* window, int count, const char** paths) {
  auto* self = static_cast<GlWindow*>(glfwGetWindowUserPointer(window));
  if (!self) return;
  for (int i = 0; i < count; ++i) self->dropped_.emplace_back(paths[i]);
}

std::vector<std::string> GlWindow::takeDroppedFiles() {
  std::vector<std::string> files(dropped_.begin(), dropped_.end());
  dropped_.clear();
  return files;
}

void GlWindow::releaseSyntheticKeys() {
  ImGuiIO& io = ImGui::GetIO();
  for (int key : keys_to_release_)
    if (key >= 0 && key < IM_ARRAYSIZE(io.KeysDown)) io.KeysDown[key] = false;
  keys_to_release_.clear();
}

void GlWindow::beginFrame(const SyntheticInput* input) {
  glfwPollEvents();
  glfwGetFramebufferSize(window_, &fb_width_, &fb_height_);
  ImGui_ImplOpenGL3_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  releaseSyntheticKeys();
  if (input) {
    // ImGui 1.86 reads these fields directly in NewFrame(); the backend has
    // just filled them from the (absent or idle) real devices.
    ImGuiIO& io = ImGui::GetIO();
    // A focus change of the real window (another window mapped on the same
    // X display, as when GUI tests run side by side under one Xvfb) makes
    // NewFrame() release every key: synthetic input is not the window's
    // devices, so it stands.
    io.AppFocusLost = false;
    if (input->has_mouse) {
      io.MousePos = ImVec2(input->x, input->y);
      for (int b = 0; b < 3; ++b) io.MouseDown[b] = input->buttons[b];
      io.MouseWheel += input->wheel;
    }
    for (int key : input->keys_pressed) {
      if (key < 0 || key >= IM_ARRAYSIZE(io.KeysDown)) continue;
      io.KeysDown[key] = true;
      keys_to_release_.push_back(key);
    }
    io.KeyCtrl = io.KeyCtrl || input->ctrl;
    io.KeyShift = io.KeyShift || input->shift;
  }
  ImGui::NewFrame();
}

void GlWindow::endFrame(const std::array<float, 3>& clear, RgbImage* capture) {
  ImGui::Render();
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glViewport(0, 0, fb_width_, fb_height_);
  glClearColor(clear[0], clear[1], clear[2], 1.f);
  glClear(GL_COLOR_BUFFER_BIT);
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
  if (capture) {
    std::vector<std::uint8_t> rgba(static_cast<std::size_t>(fb_width_) * fb_height_ * 4);
    glReadBuffer(GL_BACK);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, fb_width_, fb_height_, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
    *capture = fromGlRgba(fb_width_, fb_height_, rgba);
  }
  glfwSwapBuffers(window_);
}

}  // namespace cutpoint::studio
