#include "cutpoint/pipeline/fruit_tops.h"

#include <algorithm>
#include <limits>
#include <vector>

namespace cutpoint {

void findOtherFruitTops(const Cloud& cloud, const VoxelGrid& grid, const ColorModel& model, const Eigen::Vector3f& up,
                        float min_distance, float max_drop, TomatoCluster& cluster) {
  cluster.other_top_points.clear();
  if (!(min_distance > 0.f)) return;
  struct Peak {
    float height;
    int point;
  };
  std::vector<Peak> peaks;  // each voxel's highest tomato point
  for (int v : cluster.sparse_voxels) {
    Peak best{-std::numeric_limits<float>::infinity(), -1};
    for (const int* p = grid.pointsBegin(v); p != grid.pointsEnd(v); ++p) {
      const float h = cloud.points[*p].dot(up);
      if (h > best.height && model.isTomato(cloud.colors[*p])) best = {h, *p};
    }
    if (best.point >= 0) peaks.push_back(best);
  }
  std::sort(peaks.begin(), peaks.end(), [](const Peak& a, const Peak& b) {
    return a.height != b.height ? a.height > b.height : a.point < b.point;
  });
  auto across = [&](int a, int b) {
    const Eigen::Vector3f d = cloud.points[a] - cloud.points[b];
    return (d - d.dot(up) * up).norm();
  };
  std::vector<int> taken{cluster.fruit_top_point};
  const float lowest = cluster.fruit_top.dot(up) - max_drop;
  for (std::size_t i = 0; i < peaks.size() && peaks[i].height >= lowest; ++i) {
    const int p = peaks[i].point;
    bool peak = true;
    for (std::size_t j = 0; j < i && peak; ++j) peak = across(p, peaks[j].point) >= min_distance;
    for (std::size_t j = 0; j < taken.size() && peak; ++j) peak = across(p, taken[j]) >= min_distance;
    if (!peak) continue;
    taken.push_back(p);
    cluster.other_top_points.push_back(p);
  }
}

bool leavesNearerAnotherTop(const Cloud& cloud, const Eigen::Vector3f& up, const TomatoCluster& cluster,
                            const TargetTrace& target) {
  if (target.chosen_direction < 0) return false;
  const DirectionTrace& d = target.directions[target.chosen_direction];
  if (d.graph.nodes.empty()) return false;
  const Eigen::Vector3f attachment = d.graph.nodes.front().center;
  auto across = [&](const Eigen::Vector3f& top) {
    const Eigen::Vector3f r = attachment - top;
    return (r - r.dot(up) * up).norm();
  };
  const float own = across(target.fruit_top);
  if (across(cluster.fruit_top) < own) return true;
  for (int p : cluster.other_top_points)
    if (across(cloud.points[p]) < own) return true;
  return false;
}

}  // namespace cutpoint
