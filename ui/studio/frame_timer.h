// The studio's own frame timer: wall time from one frame's start to the
// next (event polling, panels, the VTK render and the buffer swap), kept over
// a window of recent frames so the numbers reported are the app's own.
#pragma once
#include <algorithm>
#include <chrono>
#include <string>
#include <vector>

namespace cutpoint::studio {

struct FrameStats {
  int frames = 0;
  double mean_ms = 0, median_ms = 0, p95_ms = 0, max_ms = 0;
  double fps() const { return mean_ms > 0 ? 1000.0 / mean_ms : 0; }
};

class FrameTimer {
 public:
  explicit FrameTimer(std::size_t capacity = 240) : capacity_(capacity) {}

  void frameStart() {
    const auto now = std::chrono::steady_clock::now();
    if (started_) push(std::chrono::duration<double, std::milli>(now - last_).count());
    last_ = now;
    started_ = true;
  }
  void reset() {
    samples_.clear();
    next_ = 0;
    started_ = false;
  }
  double lastMs() const { return last_ms_; }
  FrameStats stats() const {
    FrameStats s;
    s.frames = static_cast<int>(samples_.size());
    if (samples_.empty()) return s;
    std::vector<double> sorted = samples_;
    std::sort(sorted.begin(), sorted.end());
    double sum = 0;
    for (double v : sorted) sum += v;
    s.mean_ms = sum / static_cast<double>(sorted.size());
    s.median_ms = sorted[sorted.size() / 2];
    s.p95_ms = sorted[std::min(sorted.size() - 1, (sorted.size() * 95) / 100)];
    s.max_ms = sorted.back();
    return s;
  }
  const std::vector<double>& samples() const { return samples_; }

 private:
  void push(double ms) {
    last_ms_ = ms;
    if (samples_.size() < capacity_) {
      samples_.push_back(ms);
    } else {
      samples_[next_] = ms;
      next_ = (next_ + 1) % capacity_;
    }
  }
  std::size_t capacity_;
  std::vector<double> samples_;
  std::size_t next_ = 0;
  bool started_ = false;
  double last_ms_ = 0;
  std::chrono::steady_clock::time_point last_;
};

}  // namespace cutpoint::studio
