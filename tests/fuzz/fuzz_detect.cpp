// The whole detector on small clouds. Input: 4 bytes choosing knobs among
// valid values (the config target covers invalid ones), then 9 bytes a
// point: int16 x, y, z in quarter millimetres (z about 0.4 m ahead) and
// 8-bit r, g, b. The run must end with a result whose JSON parses and whose
// accepted cut points are finite; the path caps keep it bounded.
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

#include "cutpoint/io/assets.h"
#include "cutpoint/pipeline/detector.h"
#include "cutpoint/pipeline/peduncle_stats.h"
#include "fuzz_target.h"

namespace {

using namespace cutpoint;

struct Defaults {
  DetectorConfig config;
  PeduncleStats stats = loadStats(resolveAsset(config.stats_file));
  ColorModel color = ColorModel::load(resolveAsset(config.svm_file), config.color_lut_bits);
};

float coordinate(const std::uint8_t* p) {
  std::int16_t v;
  std::memcpy(&v, p, 2);
  return static_cast<float>(v) * 0.00025f;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const Defaults defaults;
  constexpr std::size_t kHeader = 4, kPoint = 9;
  if (size < kHeader) return 0;

  // Bit 7 picks the cut search: clear, the paper's method (the seed corpus);
  // set, the default traced peduncle.
  DetectorConfig config = (data[0] & 0x80) ? defaults.config : paperMethodConfig();
  const float sparse[] = {0.008f, 0.010f, 0.012f, 0.016f}, dense[] = {0.002f, 0.003f, 0.004f, 0.005f};
  config.sparse_voxel_size = sparse[data[0] & 3];
  config.dense_voxel_size = dense[(data[0] >> 2) & 3];
  config.growth_steps_never_down = data[0] & 0x10;
  config.search_horizontal = !(data[0] & 0x20);
  config.occlusion_bridge_depth = (data[0] & 0x40) ? 0.009f : 0.f;
  config.end_effector_angle_deg = static_cast<float>(static_cast<std::int8_t>(data[1])) * 0.7f;
  config.max_paths = 50 + data[2];
  config.seed = data[3] >> 2;
  const Eigen::Vector3f ups[] = {{0, -1, 0}, {-1, 0, 0}, {0, 1, 0}, {0.f, -0.6f, -0.8f}};
  const Eigen::Vector3f up = ups[data[3] & 3];

  auto cloud = std::make_shared<Cloud>();
  for (std::size_t off = kHeader; off + kPoint <= size; off += kPoint) {
    const std::uint8_t* p = data + off;
    cloud->points.emplace_back(coordinate(p), coordinate(p + 2), 0.4f + coordinate(p + 4));
    cloud->colors.push_back({p[6], p[7], p[8]});
  }
  cloud->width = static_cast<int>(cloud->points.size());
  cloud->source = "fuzz";

  const Detector detector(config, defaults.stats, defaults.color);
  const Trace trace = detector.run(cloud, up);
  if (trace.targets.size() != trace.clusters.size()) fuzz::contractBroken("one target per cluster");
  bool any_accepted = false;
  for (const auto& target : trace.targets) {
    any_accepted = any_accepted || target.accepted;
    if (!target.accepted && target.reason.empty()) fuzz::contractBroken("a target rejected without a reason");
    if (target.accepted && (!target.cutting_point.allFinite() || !std::isfinite(target.mahalanobis)))
      fuzz::contractBroken("an accepted cutting point is not finite");
  }
  if (!nlohmann::json::accept(detectionJson(trace, "fuzz")) || !nlohmann::json::accept(traceJson(trace, "fuzz")))
    fuzz::contractBroken("detection or trace JSON does not parse");
  if (any_accepted) ++fuzz::acceptedInputs();
  return 0;
}
