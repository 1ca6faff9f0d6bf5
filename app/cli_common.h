// Flags every command that runs the detector shares: --config, --stats,
// --svm, --up. The command line wins over the config file, and an explicit
// --up wins over a manifest's own up (SPEC).
#pragma once
#include <CLI/CLI.hpp>
#include <optional>
#include <sstream>
#include <string>

#include "cutpoint/io/errors.h"
#include "cutpoint/pipeline/config.h"

namespace cutpoint::app {

inline Eigen::Vector3f parseUp(const std::string& text) {
  std::stringstream ss(text);
  Eigen::Vector3f v;
  char c1 = 0, c2 = 0;
  if (!(ss >> v.x() >> c1 >> v.y() >> c2 >> v.z()) || c1 != ',' || c2 != ',' || !v.allFinite() || v.norm() < 1e-6f)
    throw InputError("--up", "expected three numbers X,Y,Z of a non-zero vector, got '" + text + "'");
  return v.normalized();
}

// The flags once resolved: the config (file + overrides) and an explicit up.
struct ResolvedDetectorFlags {
  DetectorConfig config;
  std::optional<Eigen::Vector3f> up_override;
  // The up vector for one capture: --up, else the capture's own, else the config's.
  Eigen::Vector3f upFor(const std::optional<Eigen::Vector3f>& capture_up) const {
    if (up_override) return *up_override;
    if (capture_up) return *capture_up;
    return config.up.normalized();
  }
};

struct DetectorFlags {
  std::string config_file, stats, svm, up;

  void add(CLI::App& cmd) {
    cmd.add_option("--config", config_file, "Detector config JSON (keys as in DetectorConfig)");
    cmd.add_option("--stats", stats, "Peduncle statistics file (SPEC); default assets/stats.json");
    cmd.add_option("--svm", svm, "OpenCV SVM colour model; default assets/svm.yml");
    cmd.add_option("--up", up, "Up vector X,Y,Z in the camera frame; default 0,-1,0 or the manifest's");
  }
  ResolvedDetectorFlags resolve() const {
    ResolvedDetectorFlags r;
    r.config = config_file.empty() ? DetectorConfig{} : loadConfig(config_file);
    if (!stats.empty()) r.config.stats_file = stats;
    if (!svm.empty()) r.config.svm_file = svm;
    if (!up.empty()) r.up_override = parseUp(up);
    if (r.up_override) r.config.up = *r.up_override;
    return r;
  }
};

}  // namespace cutpoint::app
