// Debian's VTK is GLX only and aborts without an X display. Every program
// that renders calls ensureDisplay() first: with no usable DISPLAY it starts
// its own Xvfb (killed at exit), and if Xvfb is not installed it throws one
// clear line instead of letting VTK SIGABRT.
#pragma once
#include <stdexcept>
#include <string>

namespace cutpoint::scene {

class DisplayError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct DisplayOptions {
  int width = 1920, height = 1080;  // Xvfb screen size
  double start_timeout_s = 10;      // waiting for Xvfb to report its display
};

// Returns the DISPLAY in use (":0", or ":N" of our own Xvfb). Idempotent and
// thread safe; throws DisplayError when no display can be had.
std::string ensureDisplay(const DisplayOptions& options = {});
// True if the current DISPLAY can be opened.
bool displayUsable();
// True if ensureDisplay() started an Xvfb of its own.
bool ownXvfbRunning();

}  // namespace cutpoint::scene
