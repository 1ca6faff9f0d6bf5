// The pipeline: composes the five steps and records everything in a Trace.
#pragma once
#include <Eigen/Core>
#include <memory>

#include "cutpoint/pipeline/colour_model.h"
#include "cutpoint/pipeline/config.h"
#include "cutpoint/pipeline/peduncle_stats.h"
#include "cutpoint/pipeline/trace.h"

namespace cutpoint {

class Detector {
 public:
  Detector(DetectorConfig config, PeduncleStats stats, ColourModel colour);
  // Loads stats_file and svm_file named by the config (resolved against assets/).
  static Detector fromConfig(const DetectorConfig& config);

  Trace run(std::shared_ptr<const Cloud> cloud, const Eigen::Vector3f& up) const;

  const DetectorConfig& config() const { return config_; }
  const PeduncleStats& stats() const { return stats_; }
  const ColourModel& colour() const { return colour_; }

 private:
  DetectorConfig config_;
  PeduncleStats stats_;
  ColourModel colour_;
};

}  // namespace cutpoint
