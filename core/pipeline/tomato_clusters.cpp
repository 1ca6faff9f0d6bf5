#include "cutpoint/pipeline/tomato_clusters.h"

#include <limits>

namespace cutpoint {

std::vector<std::uint8_t> classifyVoxels(const VoxelGrid& grid, const ColorModel& model) {
  std::vector<std::uint8_t> labels(grid.size());
  model.classify(grid.meanColors().data(), labels.size(), labels.data());
  return labels;
}

namespace {

// The highest point along up. A cluster's top voxel also holds calyx and
// peduncle points, so points whose own colour is tomato are preferred; a
// cluster with none (dark, mixed voxels) falls back to all its points.
void locateFruitTop(const Cloud& cloud, const VoxelGrid& grid, const ColorModel& model, const Eigen::Vector3f& up,
                    TomatoCluster& cluster) {
  float best_tomato = -std::numeric_limits<float>::infinity(), best_any = best_tomato;
  int tomato_point = -1, any_point = -1;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  std::size_t count = 0;
  for (int v : cluster.sparse_voxels) {
    sum += grid.centroid(v).cast<double>() * grid.pointCount(v);
    count += grid.pointCount(v);
    for (const int* p = grid.pointsBegin(v); p != grid.pointsEnd(v); ++p) {
      const float h = cloud.points[*p].dot(up);
      if (h > best_any) {
        best_any = h;
        any_point = *p;
      }
      if (h > best_tomato && model.isTomato(cloud.colors[*p])) {
        best_tomato = h;
        tomato_point = *p;
      }
    }
  }
  cluster.centroid = (sum / static_cast<double>(count)).cast<float>();
  cluster.fruit_top_point = tomato_point >= 0 ? tomato_point : any_point;
  cluster.fruit_top = cloud.points[cluster.fruit_top_point];
}

}  // namespace

std::vector<TomatoCluster> growTomatoClusters(const Cloud& cloud, const VoxelGrid& grid,
                                              const std::vector<std::uint8_t>& is_tomato, const ColorModel& model,
                                              const Eigen::Vector3f& up, int min_cluster_voxels,
                                              std::vector<int>* voxel_cluster) {
  std::vector<std::uint8_t> visited(grid.size(), 0);
  std::vector<int> cluster_of(grid.size(), -1);
  std::vector<TomatoCluster> clusters;
  std::vector<int> frontier;
  for (int seed = 0; seed < grid.size(); ++seed) {
    if (!is_tomato[seed] || visited[seed]) continue;
    // Region growing: every tomato voxel reached becomes a new seed.
    TomatoCluster cluster;
    frontier.assign(1, seed);
    visited[seed] = 1;
    while (!frontier.empty()) {
      const int v = frontier.back();
      frontier.pop_back();
      cluster.sparse_voxels.push_back(v);
      grid.forEachNeighbour(v, [&](int n) {
        if (is_tomato[n] && !visited[n]) {
          visited[n] = 1;
          frontier.push_back(n);
        }
      });
    }
    if (static_cast<int>(cluster.sparse_voxels.size()) < min_cluster_voxels) continue;
    locateFruitTop(cloud, grid, model, up, cluster);
    for (int v : cluster.sparse_voxels) cluster_of[v] = static_cast<int>(clusters.size());
    clusters.push_back(std::move(cluster));
  }
  if (voxel_cluster) *voxel_cluster = std::move(cluster_of);
  return clusters;
}

}  // namespace cutpoint
