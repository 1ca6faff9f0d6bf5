#include "cutpoint/labels/annotation_detection.h"

namespace cutpoint {

std::optional<LabelledTarget> labelFromDetection(const TargetTrace& target) {
  if (!target.accepted || target.chosen_direction < 0 ||
      target.chosen_direction >= static_cast<int>(target.directions.size()))
    return std::nullopt;
  const DirectionTrace& d = target.directions[target.chosen_direction];
  if (d.choice.path < 0 || d.choice.path >= static_cast<int>(d.paths.paths.size()) || d.choice.node < 0 ||
      d.choice.node >= static_cast<int>(d.graph.nodes.size()))
    return std::nullopt;
  auto free = [](const Eigen::Vector3f& p) { return LabelPoint{p.cast<double>(), -1}; };

  LabelledTarget label;
  label.fruit_top = free(target.fruit_top);
  label.centerline.push_back(free(target.fruit_top));
  for (int node : d.paths.paths[d.choice.path]) {
    const NodeRole role = node < static_cast<int>(d.node_roles.size()) ? d.node_roles[node] : NodeRole::Other;
    if (role == NodeRole::Peduncle || node == d.choice.node)
      label.centerline.push_back(free(d.graph.nodes[node].center));
    if (role == NodeRole::Stem) {
      label.centerline.push_back(free(d.graph.nodes[node].center));
      break;
    }
  }
  const SliceNode& cut = d.graph.nodes[d.choice.node];
  const Eigen::Vector3f half = 0.5f * cut.width * d.graph.width_axis;
  label.widths.push_back({free(cut.center - half), free(cut.center + half)});
  label.cutting_point = free(target.cutting_point);
  label.note = "from detection";
  return label;
}

}  // namespace cutpoint
