// The pipeline: composes the five steps and records everything in a Trace.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "cutpoint/pipeline/color_model.h"
#include "cutpoint/pipeline/config.h"
#include "cutpoint/pipeline/geometry.h"
#include "cutpoint/pipeline/peduncle_stats.h"
#include "cutpoint/pipeline/trace.h"

namespace cutpoint {

class VoxelNeighbours;

class Detector {
 public:
  Detector(DetectorConfig config, PeduncleStats stats, ColorModel color);
  // Loads stats_file and svm_file named by the config (resolved against assets/).
  static Detector fromConfig(const DetectorConfig& config);

  Trace run(std::shared_ptr<const Cloud> cloud, const Eigen::Vector3f& up) const;

  const DetectorConfig& config() const { return config_; }
  const PeduncleStats& stats() const { return stats_; }
  const ColorModel& color() const { return color_; }

 private:
  // Steps 3-5 for one cluster: expansion, then the stem and the traced
  // peduncle (cut_search "trace") or the paper's search along each direction.
  // `dense_neighbours` lists t.dense's neighbours for all the frame's targets.
  TargetTrace detectTarget(Trace& t, VoxelNeighbours& dense_neighbours, int cluster,
                           const Eigen::Vector3f& fruit_top) const;
  // Steps 4-5 of the paper along one search direction.
  DirectionTrace searchDirection(Trace& t, const Eigen::Vector3f& fruit_top, const std::vector<int>& graph_voxels,
                                 const SearchDirection& direction, std::uint32_t seed) const;
  static void chooseDirection(TargetTrace& target);

  DetectorConfig config_;
  PeduncleStats stats_;
  ColorModel color_;
};

}  // namespace cutpoint
