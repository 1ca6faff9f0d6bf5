// Loads a capture and runs the core's Detector on a worker thread, so the
// window keeps drawing while a frame loads or a parameter change re-runs the
// method. Requests are coalesced: while one runs, only the newest waiting
// request is kept (a slider drag does not queue a hundred runs).
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <future>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "cutpoint/pipeline/color_model.h"
#include "cutpoint/pipeline/config.h"
#include "cutpoint/pipeline/detector.h"
#include "cutpoint/pipeline/peduncle_stats.h"
#include "cutpoint/pipeline/trace.h"

namespace cutpoint::studio {

struct DetectionRequest {
  std::string capture;  // file to load (cached if unchanged)
  DetectorConfig config;
  std::optional<Eigen::Vector3f> up_override;  // --up or the UI; wins over the manifest
};

struct DetectionResult {
  std::uint64_t generation = 0;  // of the request that produced it
  std::string capture;
  std::shared_ptr<const Trace> trace;  // null on error
  std::string error;                   // one line, names the file
  double load_ms = 0, detect_ms = 0;
};

class DetectionRunner {
 public:
  DetectionRunner() = default;
  ~DetectionRunner();
  DetectionRunner(const DetectionRunner&) = delete;
  DetectionRunner& operator=(const DetectionRunner&) = delete;

  // Returns the request's generation; a result with an older generation than
  // the latest submitted one is stale.
  std::uint64_t submit(DetectionRequest request);
  // A finished result, if any; starts the waiting request. Call once a frame.
  std::optional<DetectionResult> poll();
  bool busy() const { return running_.valid(); }
  std::uint64_t latestGeneration() const { return generation_; }
  // Blocks until nothing runs or waits and returns the last result (tests, scripts).
  std::optional<DetectionResult> waitIdle();

 private:
  // What a re-run can reuse: the loaded cloud, and the statistics and SVM
  // model files (keyed by path, modification time and look-up bits), so a
  // parameter change costs the detection alone.
  struct CloudCache {
    std::mutex mutex;
    std::string file;
    std::shared_ptr<const Cloud> cloud;
    std::optional<Eigen::Vector3f> manifest_up;
    std::string stats_key, color_key;
    std::optional<PeduncleStats> stats;
    std::optional<ColorModel> color;
  };
  void start(DetectionRequest request, std::uint64_t generation);
  static DetectionResult work(DetectionRequest request, std::uint64_t generation, std::shared_ptr<CloudCache> cache);
  static Detector cachedDetector(const DetectorConfig& config, CloudCache& cache);

  std::shared_ptr<CloudCache> cache_ = std::make_shared<CloudCache>();
  std::future<DetectionResult> running_;
  std::optional<std::pair<DetectionRequest, std::uint64_t>> waiting_;
  std::uint64_t generation_ = 0;
};

}  // namespace cutpoint::studio
