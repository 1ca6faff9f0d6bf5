#include "cutpoint/render/display.h"

#include <X11/Xlib.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <sstream>
#include <vector>

namespace cutpoint::scene {

namespace {
std::mutex g_mutex;
pid_t g_xvfb = -1;
pid_t g_xvfb_owner = -1;  // the process that started it
// An X server resets when its last client disconnects and refuses
// connections meanwhile; VTK then aborts. One connection held for the life
// of the process keeps the server from resetting under us.
Display* g_keepalive = nullptr;

void stopXvfb() {
  if (g_xvfb <= 0 || g_xvfb_owner != getpid()) return;  // a forked child never stops its parent's
  if (g_keepalive) {
    XCloseDisplay(g_keepalive);
    g_keepalive = nullptr;
  }
  kill(g_xvfb, SIGTERM);
  int status = 0;
  waitpid(g_xvfb, &status, 0);
  g_xvfb = -1;
}

std::string findInPath(const char* name) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path && *path ? path : "/usr/local/bin:/usr/bin:/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    const std::string candidate = (dir.empty() ? "." : dir) + "/" + name;
    if (access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return {};
}

bool onMainThread() { return static_cast<pid_t>(syscall(SYS_gettid)) == getpid(); }

// Starts Xvfb with -displayfd and returns ":N" once it accepts connections.
std::string startXvfb(const DisplayOptions& options) {
  const std::string xvfb = findInPath("Xvfb");
  if (xvfb.empty())
    throw DisplayError(
        "no X display: DISPLAY is unset (or unusable) and Xvfb is not installed; install it "
        "(apt-get install xvfb) or run under xvfb-run -a");
  int fds[2];
  if (pipe(fds) != 0) throw DisplayError(std::string("cannot start Xvfb: pipe: ") + std::strerror(errno));
  const std::string screen = std::to_string(options.width) + "x" + std::to_string(options.height) + "x24";
  const std::string fd = std::to_string(fds[1]);
  const bool tie_to_parent = onMainThread();
  const pid_t pid = fork();
  if (pid < 0) {
    close(fds[0]);
    close(fds[1]);
    throw DisplayError(std::string("cannot start Xvfb: fork: ") + std::strerror(errno));
  }
  if (pid == 0) {
    // Child: dies with us (the death signal follows the forking thread, so
    // only when that is the main thread), quiet, never returns.
    if (tie_to_parent) prctl(PR_SET_PDEATHSIG, SIGTERM);
    close(fds[0]);
    const int null = open("/dev/null", O_RDWR);
    if (null >= 0) {
      dup2(null, STDIN_FILENO);
      dup2(null, STDOUT_FILENO);
      dup2(null, STDERR_FILENO);
    }
    execl(xvfb.c_str(), "Xvfb", "-displayfd", fd.c_str(), "-screen", "0", screen.c_str(), "-nolisten", "tcp",
          "-noreset", static_cast<char*>(nullptr));
    _exit(127);
  }
  close(fds[1]);
  g_xvfb = pid;
  g_xvfb_owner = getpid();
  std::atexit(stopXvfb);

  std::string number;
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<long>(options.start_timeout_s * 1000));
  bool done = false;
  while (!done) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()).count();
    if (left <= 0) break;
    pollfd p{fds[0], POLLIN, 0};
    if (poll(&p, 1, static_cast<int>(left)) <= 0) continue;
    char buf[32];
    const ssize_t n = read(fds[0], buf, sizeof buf);
    if (n <= 0) break;  // Xvfb exited before telling its display
    for (ssize_t i = 0; i < n; ++i) {
      if (buf[i] == '\n')
        done = true;
      else if (buf[i] >= '0' && buf[i] <= '9')
        number += buf[i];
    }
  }
  close(fds[0]);
  if (!done || number.empty()) {
    stopXvfb();
    throw DisplayError("no X display: DISPLAY is unset and the Xvfb started at " + xvfb + " did not come up within " +
                       std::to_string(options.start_timeout_s) + " s; run under xvfb-run -a instead");
  }
  return ":" + number;
}
}  // namespace

bool displayUsable() {
  const char* d = std::getenv("DISPLAY");
  if (!d || !*d) return false;
  Display* x = XOpenDisplay(nullptr);
  if (!x) return false;
  XCloseDisplay(x);
  return true;
}

bool ownXvfbRunning() {
  std::lock_guard<std::mutex> lock(g_mutex);
  return g_xvfb > 0 && g_xvfb_owner == getpid();
}

std::string ensureDisplay(const DisplayOptions& options) {
  std::lock_guard<std::mutex> lock(g_mutex);
  if (g_keepalive) {
    const char* d = std::getenv("DISPLAY");
    if (d && std::string(d) == DisplayString(g_keepalive)) return d;
    g_keepalive = nullptr;  // DISPLAY changed (a forked child unset it?): start over, leave theirs alone
  }
  // Probing with the connection we keep: a probe that disconnected could
  // itself make the server reset.
  const char* current = std::getenv("DISPLAY");
  if (current && *current && (g_keepalive = XOpenDisplay(nullptr))) return current;
  const char* previous = std::getenv("DISPLAY");
  const std::string was = previous ? previous : "";
  stopXvfb();  // ours died: start afresh
  const std::string display = startXvfb(options);
  setenv("DISPLAY", display.c_str(), 1);
  g_keepalive = XOpenDisplay(nullptr);
  if (!g_keepalive) {
    stopXvfb();
    if (was.empty())
      unsetenv("DISPLAY");
    else
      setenv("DISPLAY", was.c_str(), 1);
    throw DisplayError("no X display: our Xvfb on " + display + " cannot be opened; run under xvfb-run -a");
  }
  return display;
}

}  // namespace cutpoint::scene
