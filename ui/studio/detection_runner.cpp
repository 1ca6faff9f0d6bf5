#include "cutpoint/studio/detection_runner.h"

#include <chrono>
#include <filesystem>

#include "cutpoint/io/assets.h"
#include "cutpoint/io/cloud_io.h"
#include "cutpoint/io/errors.h"
#include "cutpoint/pipeline/detector.h"

namespace cutpoint::studio {
namespace {
double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

namespace {
// "path|mtime[|extra]": a cache key that changes when the file does.
std::string fileKey(const std::string& path, const std::string& extra = "") {
  std::error_code ec;
  const auto time = std::filesystem::last_write_time(path, ec);
  return path + "|" + (ec ? std::string("?") : std::to_string(time.time_since_epoch().count())) + "|" + extra;
}
}  // namespace

// Detector::fromConfig, with the stats and SVM files loaded once per change.
Detector DetectionRunner::cachedDetector(const DetectorConfig& config, CloudCache& cache) {
  const std::string stats_file = resolveAsset(config.stats_file), svm_file = resolveAsset(config.svm_file);
  const std::string stats_key = fileKey(stats_file),
                    color_key = fileKey(svm_file, std::to_string(config.color_lut_bits));
  std::optional<PeduncleStats> stats;
  std::optional<ColorModel> color;
  {
    std::lock_guard<std::mutex> lock(cache.mutex);
    if (cache.stats && cache.stats_key == stats_key) stats = cache.stats;
    if (cache.color && cache.color_key == color_key) color = cache.color;
  }
  if (!stats) stats = loadStats(stats_file);
  if (!color) color = ColorModel::load(svm_file, config.color_lut_bits);
  {
    std::lock_guard<std::mutex> lock(cache.mutex);
    cache.stats_key = stats_key;
    cache.stats = stats;
    cache.color_key = color_key;
    cache.color = color;
  }
  return Detector(config, *stats, *color);
}

DetectionRunner::~DetectionRunner() {
  waiting_.reset();
  if (running_.valid()) running_.wait();  // the worker holds no reference to *this
}

std::uint64_t DetectionRunner::submit(DetectionRequest request) {
  const std::uint64_t generation = ++generation_;
  if (running_.valid())
    waiting_.emplace(std::move(request), generation);
  else
    start(std::move(request), generation);
  return generation;
}

void DetectionRunner::start(DetectionRequest request, std::uint64_t generation) {
  running_ = std::async(std::launch::async, &DetectionRunner::work, std::move(request), generation, cache_);
}

std::optional<DetectionResult> DetectionRunner::poll() {
  if (!running_.valid()) return std::nullopt;
  if (running_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return std::nullopt;
  DetectionResult result = running_.get();
  if (waiting_) {
    auto next = std::move(*waiting_);
    waiting_.reset();
    start(std::move(next.first), next.second);
  }
  return result;
}

std::optional<DetectionResult> DetectionRunner::waitIdle() {
  std::optional<DetectionResult> last;
  while (running_.valid()) {
    running_.wait();
    last = poll();
  }
  return last;
}

DetectionResult DetectionRunner::work(DetectionRequest request, std::uint64_t generation,
                                      std::shared_ptr<CloudCache> cache) {
  DetectionResult result;
  result.generation = generation;
  result.capture = request.capture;
  try {
    const auto t_load = std::chrono::steady_clock::now();
    std::shared_ptr<const Cloud> cloud;
    std::optional<Eigen::Vector3f> manifest_up;
    {
      std::lock_guard<std::mutex> lock(cache->mutex);
      if (cache->file == request.capture && cache->cloud) {
        cloud = cache->cloud;
        manifest_up = cache->manifest_up;
      }
    }
    if (!cloud) {
      Capture capture = loadCapture(request.capture);
      manifest_up = capture.up;
      cloud = std::make_shared<const Cloud>(std::move(capture.cloud));
      std::lock_guard<std::mutex> lock(cache->mutex);
      cache->file = request.capture;
      cache->cloud = cloud;
      cache->manifest_up = manifest_up;
    }
    result.load_ms = msSince(t_load);

    // --up (or the UI) beats the manifest, which beats the config file (docs/format.md "Frames and units").
    Eigen::Vector3f up = request.config.up;
    if (manifest_up) up = *manifest_up;
    if (request.up_override) up = *request.up_override;
    if (!(up.allFinite() && up.norm() > 0.f))
      throw InputError(request.capture, "up vector must be finite and non-zero");
    up.normalize();
    request.config.up = up;

    const auto t_detect = std::chrono::steady_clock::now();
    validateConfig(request.config, "parameters");
    const Detector detector = cachedDetector(request.config, *cache);
    result.trace = std::make_shared<const Trace>(detector.run(cloud, up));
    result.detect_ms = msSince(t_detect);
  } catch (const std::exception& e) {
    result.trace.reset();
    result.error = e.what();
  }
  return result;
}

}  // namespace cutpoint::studio
