// `<scene>.gt.json` (docs/format.md "Ground truth"): what the generator writes, what
// annotation derives, and what `eval` scores against.
#pragma once
#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

namespace cutpoint {

struct GroundTruthTarget {
  int id = 0;
  std::string bin;  // "short" | "medium" | "long"
  double peduncle_length_m = 0, peduncle_radius_m = 0;
  std::vector<Eigen::Vector3d> peduncle_centerline;  // fruit-top end first
  Eigen::Vector3d cutting_point = Eigen::Vector3d::Zero();
  Eigen::Vector3d fruit_center = Eigen::Vector3d::Zero();
  double fruit_radius_m = 0;
  Eigen::Vector3d fruit_top = Eigen::Vector3d::Zero();
  std::pair<Eigen::Vector3d, Eigen::Vector3d> stem_axis{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  double stem_radius_m = 0;
};

struct GroundTruth {
  std::string cloud;  // file name of the cloud, relative to the gt file
  Eigen::Vector3d up{0, -1, 0};
  std::vector<GroundTruthTarget> targets;
};

GroundTruth loadGroundTruth(const std::string& file);                  // throws InputError
void saveGroundTruth(const GroundTruth& gt, const std::string& file);  // atomic
std::string binForLength(double length_m);                             // Table 1 bins; "" outside 11-42 mm

}  // namespace cutpoint
