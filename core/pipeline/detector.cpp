#include "cutpoint/pipeline/detector.h"

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "cutpoint/io/assets.h"
#include "cutpoint/pipeline/cut_surroundings.h"
#include "cutpoint/pipeline/depth_smoothing.h"
#include "cutpoint/pipeline/expansion.h"
#include "cutpoint/pipeline/far_cut_depth.h"
#include "cutpoint/pipeline/fruit_tops.h"
#include "cutpoint/pipeline/geometry.h"
#include "cutpoint/pipeline/peduncle_trace.h"
#include "cutpoint/pipeline/stem_model.h"
#include "cutpoint/pipeline/voxel_neighbours.h"

namespace cutpoint {

namespace {

bool beyondTargetRange(const DetectorConfig& c, const Eigen::Vector3f& fruit_top) {
  return c.max_target_range > 0.f && fruit_top.dot(kViewAxis) > c.max_target_range;
}

class StageClock {
 public:
  double lap() {  // milliseconds since the previous lap
    const auto now = std::chrono::steady_clock::now();
    const double ms = std::chrono::duration<double, std::milli>(now - last_).count();
    last_ = now;
    return ms;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

// Points the dense grid needs: those of sparse voxels that are in a cluster
// or close enough to a cluster's growth cylinder to hold a voxel of it, for
// the clusters within max_target_range (a farther one is rejected before
// step 3: on the real frames 65 of 90 clusters, whose surroundings cost
// about 8 ms a frame with the far steps).
std::vector<int> denseRegionPoints(const Trace& t) {
  const DetectorConfig& c = t.config;
  const float margin = t.sparse.voxelSize() * 0.8661f + c.dense_voxel_size;  // half a sparse diagonal + a dense voxel
  std::vector<std::uint8_t> in_range(t.clusters.size(), 1);
  std::vector<Eigen::Vector3f> fruit_tops;
  for (std::size_t k = 0; k < t.clusters.size(); ++k) {
    in_range[k] = !beyondTargetRange(c, t.clusters[k].fruit_top);
    if (in_range[k]) fruit_tops.push_back(t.clusters[k].fruit_top);
    for (int p : t.clusters[k].other_top_points)
      if (!beyondTargetRange(c, t.cloud->points[p])) {
        in_range[k] = 1;
        fruit_tops.push_back(t.cloud->points[p]);
      }
  }
  const GrowthCylinders cylinders(fruit_tops, t.up, c, margin);
  std::vector<int> subset;
  for (int v = 0; v < t.sparse.size(); ++v)
    if ((t.sparse_cluster[v] >= 0 && in_range[t.sparse_cluster[v]]) || cylinders.contain(t.sparse.center(v)))
      subset.insert(subset.end(), t.sparse.pointsBegin(v), t.sparse.pointsEnd(v));
  return subset;
}

// With the far steps a dense voxel farther than far_from keeps a single
// point: there one view's noise leaves a peduncle's voxels a point each.
constexpr int kFarMinPointsPerDenseVoxel = 1;

// `indices` (distinct, each below `count`) in increasing order, through a
// bit per point: a frame's region is tens of thousands of points, a
// comparison sort of them cost more than the grid built from them.
void sortDistinctIndices(std::vector<int>& indices, std::size_t count) {
  std::vector<std::uint64_t> bits((count + 63) / 64, 0);
  for (int i : indices) bits[static_cast<std::size_t>(i) >> 6] |= std::uint64_t(1) << (i & 63);
  indices.clear();
  for (std::size_t w = 0; w < bits.size(); ++w)
    for (std::uint64_t b = bits[w]; b != 0; b &= b - 1)
      indices.push_back(static_cast<int>(w * 64 + static_cast<std::size_t>(__builtin_ctzll(b))));
}

// An accepted cut the far steps judge: beyond far_from on an organized cloud.
bool isFarCut(const Trace& t, const DirectionTrace& traced) {
  return traced.choice.accepted && t.cloud->organized() && beyondFarFrom(t.config, traced.cutting_point);
}

// A far cut inside a surface (cut_surroundings.h) is rejected.
void rejectCutInsideSurface(Trace& t, const TargetTrace& target, const PeduncleStats& stats, DirectionTrace& traced) {
  const DetectorConfig& c = t.config;
  if (!isFarCut(t, traced)) return;
  const float offset = 0.5f * static_cast<float>(stats.mu_w + c.stem_min_width_sigmas * stats.sigma_w);
  if (surfaceBeside(*t.cloud, t.projection, target.stem, traced.cutting_point, traced.graph.axis,
                    traced.graph.width_axis, offset, c)
          .inside_surface) {
    traced.choice.accepted = false;
    traced.choice.reason = "peduncle not visible: the cut lies inside a surface (a leaf's face, not a peduncle)";
  }
}

// A cut that stands is placed at its free part's depth (far_cut_depth.h): a
// far one always, a nearer one where that moves it back and clear of the
// stem.
void placeCutOnAxis(const Trace& t, const StemModel& stem, const PeduncleStats& stats, DirectionTrace& traced) {
  if (!traced.choice.accepted) return;
  if (isFarCut(t, traced)) {
    if (t.config.far_cut_depth_from_free_part) traced.cutting_point = cutOnFreePartAxis(traced, stats);
  } else if (t.config.near_cut_axis_clearance > 0.f) {
    traced.cutting_point = nearCutOnAxis(traced, stem, stats, t.config.near_cut_axis_clearance);
  }
}

std::string combineReasons(const std::vector<DirectionTrace>& directions) {
  std::string out;
  for (const auto& d : directions) {
    if (!out.empty()) out += "; ";
    out += d.name + ": " + d.choice.reason;
  }
  return out;
}

}  // namespace

Detector::Detector(DetectorConfig config, PeduncleStats stats, ColorModel color)
    : config_(std::move(config)), stats_(std::move(stats)), color_(std::move(color)) {}

Detector Detector::fromConfig(const DetectorConfig& config) {
  validateConfig(config, "config");
  return Detector(config, loadStats(resolveAsset(config.stats_file)),
                  ColorModel::load(resolveAsset(config.svm_file), config.color_lut_bits));
}

Trace Detector::run(std::shared_ptr<const Cloud> cloud, const Eigen::Vector3f& up) const {
  Trace t;
  t.cloud = cloud;
  t.config = config_;
  t.stats = stats_;
  t.up = up.normalized();
  StageClock clock, total;

  // Step 1 (sparse half) and step 2.
  t.sparse = VoxelGrid::build(*cloud, config_.sparse_voxel_size, config_.min_points_per_sparse_voxel, nullptr,
                              config_.max_range);
  t.timings.voxelize += clock.lap();
  t.sparse_is_tomato = classifyVoxels(t.sparse, color_);
  t.timings.classify += clock.lap();
  t.clusters = growTomatoClusters(*cloud, t.sparse, t.sparse_is_tomato, color_, t.up, config_.min_cluster_voxels,
                                  &t.sparse_cluster);
  // Further fruit tops only for the traced peduncle: the paper's method makes
  // one target per cluster.
  if (config_.cut_search == "trace")
    for (TomatoCluster& c : t.clusters)
      findOtherFruitTops(*cloud, t.sparse, color_, t.up, config_.second_top_min_distance, config_.second_top_max_drop,
                         c);
  t.timings.cluster += clock.lap();

  // Step 1 (dense half), only where step 3 can reach.
  std::vector<int> region = denseRegionPoints(t);
  const bool far = config_.far_from > 0.f && cloud->organized() && anyFartherThan(*cloud, region, config_.far_from);
  VoxelGrid::MinPoints dense_min_points(config_.min_points_per_dense_voxel);
  if (far) {
    // In index order: the smoothing then reads the image a few rows at a
    // time, and the grid numbers its voxels by their lowest point index.
    sortDistinctIndices(region, cloud->size());
    // The trace reads the points the dense grid holds: from here on the
    // trace's cloud is the smoothed one.
    t.cloud = std::make_shared<const Cloud>(
        smoothFarDepth(*cloud, region, config_.far_from, config_.far_smoothing_tolerance));
    dense_min_points =
        VoxelGrid::MinPoints(config_.min_points_per_dense_voxel, config_.far_from, kFarMinPointsPerDenseVoxel);
    // Only a far dense voxel can hold a far cut, so only here can the
    // surface test need the projection.
    t.projection = PixelProjection::of(*t.cloud);
  }
  t.dense = VoxelGrid::build(*t.cloud, config_.dense_voxel_size, dense_min_points, &region);
  t.timings.voxelize += clock.lap();
  t.dense_is_tomato = classifyVoxels(t.dense, color_);
  t.timings.classify += clock.lap();

  // Steps 3-5, one target per cluster (at its highest point), then one per
  // further fruit top: the first t.clusters.size() targets are the clusters'
  // in order. Each target's time goes to its own stages (expand ... select)
  // inside detectTarget; the loops' lap is not added again. The targets'
  // growths and traces overlap, so the dense voxels' neighbours are listed
  // once for them all (to the growth's reach, the widest a step asks for).
  VoxelNeighbours dense_neighbours(t.dense, config_.occlusionBridgeSteps());
  for (std::size_t k = 0; k < t.clusters.size(); ++k) {
    t.targets.push_back(detectTarget(t, dense_neighbours, static_cast<int>(k), t.clusters[k].fruit_top));
    t.targets.back().fruit_top_point = t.clusters[k].fruit_top_point;
  }
  for (std::size_t k = 0; k < t.clusters.size(); ++k)
    for (int p : t.clusters[k].other_top_points) {
      t.targets.push_back(detectTarget(t, dense_neighbours, static_cast<int>(k), cloud->points[p]));
      t.targets.back().fruit_top_point = p;
      TargetTrace& target = t.targets.back();
      if (target.accepted && leavesNearerAnotherTop(*cloud, t.up, t.clusters[k], target)) {
        target.accepted = false;
        target.chosen_direction = -1;
        target.reason =
            "the traced peduncle leaves the cluster's fruit nearer another of its tops (that top's to trace)";
      }
    }
  t.timings.total = total.lap();
  return t;
}

TargetTrace Detector::detectTarget(Trace& t, VoxelNeighbours& dense_neighbours, int k,
                                   const Eigen::Vector3f& fruit_top) const {
  StageClock clock;
  const TomatoCluster& cluster = t.clusters[k];
  TargetTrace target;
  target.cluster = k;
  target.fruit_top = fruit_top;
  if (beyondTargetRange(config_, fruit_top)) {
    // One wording for every such fruit, so reports group them; the fruit
    // top in the result says how far it is.
    char text[160];
    std::snprintf(text, sizeof(text),
                  "peduncle not visible at this range: the fruit is farther than max_target_range (%.2f m)",
                  config_.max_target_range);
    target.reason = text;
    return target;
  }
  // Step 3.
  target.cluster_dense_voxels = denseVoxelsOfCluster(t.sparse, t.dense, cluster.sparse_voxels);
  const Expansion expansion = expandUpward(dense_neighbours, target.cluster_dense_voxels, fruit_top, t.up, config_);
  target.expanded_voxels = expansion.voxels;
  target.expanded_cluster_count = expansion.cluster_voxel_count;
  t.timings.expand += clock.lap();
  const std::uint32_t target_seed = config_.seed ^ static_cast<std::uint32_t>(0x27D4EB2Fu * (k + 1));

  if (config_.cut_search == "trace") {
    // Beyond the paper: fit the stem, trace the peduncle from fruit to stem.
    std::vector<int> candidates;
    for (int v : target.expanded_voxels)
      if (!t.dense_is_tomato[v]) candidates.push_back(v);
    target.stem = fitStem(t.dense, candidates, t.up, kViewAxis, config_, target_seed);
    t.timings.graph += clock.lap();
    PeduncleTraceInput in;
    in.dense = &t.dense;
    in.dense_neighbours = &dense_neighbours;
    in.cloud = t.cloud.get();
    in.dense_is_tomato = &t.dense_is_tomato;
    in.region = target.expanded_voxels;
    in.cluster_voxel_count = target.expanded_cluster_count;
    in.fruit_top = fruit_top;
    in.up = t.up;
    in.view_axis = kViewAxis;
    in.projection = t.projection;
    target.directions.push_back(tracePeduncle(in, target.stem, stats_, config_, target_seed ^ 0x165667B1u));
    rejectCutInsideSurface(t, target, stats_, target.directions.back());
    placeCutOnAxis(t, target.stem, stats_, target.directions.back());
    t.timings.paths += clock.lap();
  } else {
    // The paper: the graph is built above the fruit top; lower cluster voxels
    // are the fruit's body, which the search must not start inside.
    std::vector<int> graph_voxels;
    for (int v : target.expanded_voxels)
      if ((t.dense.center(v) - fruit_top).dot(t.up) >= -config_.growth_floor_below_top) graph_voxels.push_back(v);
    if (target.cluster_dense_voxels.empty()) {
      target.reason = "cluster has no dense voxels (too few points per dense voxel)";
    } else if (graph_voxels.empty()) {
      target.reason = "no dense voxels at or above the fruit top to slice";
    } else {
      const auto directions = searchDirections(config_, t.up);
      for (std::size_t di = 0; di < directions.size(); ++di) {
        const std::uint32_t seed = config_.seed ^ static_cast<std::uint32_t>(0x27D4EB2Fu * (k + 1) + 0x165667B1u * di);
        target.directions.push_back(searchDirection(t, fruit_top, graph_voxels, directions[di], seed));
      }
      clock.lap();  // searchDirection counted its time in its own stages
    }
  }
  chooseDirection(target);
  if (!target.accepted && target.reason.empty())
    target.reason = target.cluster_dense_voxels.empty() ? "cluster has no dense voxels (too few points per dense voxel)"
                                                        : combineReasons(target.directions);
  t.timings.select += clock.lap();
  return target;
}

DirectionTrace Detector::searchDirection(Trace& t, const Eigen::Vector3f& fruit_top,
                                         const std::vector<int>& graph_voxels, const SearchDirection& direction,
                                         std::uint32_t seed) const {
  StageClock clock;
  DirectionTrace d;
  d.name = direction.name;
  // Step 4.
  d.graph = buildSliceGraph(t.dense, graph_voxels, direction.axis, kViewAxis, config_.effectiveSliceThickness(),
                            config_.occlusionBridgeSteps());
  measureNodes(d.graph, t.dense, *t.cloud, fruit_top, t.up, stats_);
  std::vector<std::uint8_t> node_is_fruit(d.graph.nodes.size(), 0);
  for (std::size_t n = 0; n < d.graph.nodes.size(); ++n)
    for (int v : d.graph.nodes[n].voxels)
      if (t.dense_is_tomato[v]) node_is_fruit[n] = 1;
  d.node_roles = classifyNodes(d.graph, node_is_fruit, stats_, config_);
  t.timings.graph += clock.lap();
  // Step 5.
  d.paths = enumerateLongestPaths(d.graph, config_.max_paths);
  t.timings.paths += clock.lap();
  d.choice = choosePathNode(d.graph, d.paths, d.node_roles, config_, seed, &t.dense);
  if (d.choice.accepted) d.cutting_point = d.graph.nodes[d.choice.node].center;
  t.timings.select += clock.lap();
  return d;
}

// Keep the direction whose candidate has the lower Mahalanobis distance (the
// paper's comparison of the vertical and horizontal candidates).
void Detector::chooseDirection(TargetTrace& target) {
  for (std::size_t di = 0; di < target.directions.size(); ++di) {
    const DirectionTrace& d = target.directions[di];
    if (d.choice.accepted && (target.chosen_direction < 0 ||
                              d.choice.mahalanobis < target.directions[target.chosen_direction].choice.mahalanobis))
      target.chosen_direction = static_cast<int>(di);
  }
  if (target.chosen_direction < 0) return;
  const DirectionTrace& d = target.directions[target.chosen_direction];
  const SliceNode& node = d.graph.nodes[d.choice.node];
  target.accepted = true;
  target.cutting_point = d.cutting_point;
  target.mahalanobis = d.choice.mahalanobis;
  target.width = node.width;
  target.distance = node.distance;
}

}  // namespace cutpoint
