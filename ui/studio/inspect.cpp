#include "cutpoint/studio/inspect.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>

namespace cutpoint::studio {
using scene::PickId;
using scene::PickKind;

namespace {

std::string fmt(const char* format, double a) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, a);
  return buf;
}
std::string mm(double metres) { return fmt("%.1f mm", metres * 1000.0); }
std::string vec(const Eigen::Vector3f& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.4f, %.4f, %.4f m", p.x(), p.y(), p.z());
  return buf;
}
std::string rgbText(const Rgb& c) {
  return std::to_string(c[0]) + ", " + std::to_string(c[1]) + ", " + std::to_string(c[2]);
}
bool validTarget(const Trace& t, int i) { return i >= 0 && i < static_cast<int>(t.targets.size()); }
const DirectionTrace* directionOf(const Trace& t, int target, int direction) {
  if (!validTarget(t, target)) return nullptr;
  const auto& dirs = t.targets[target].directions;
  return direction >= 0 && direction < static_cast<int>(dirs.size()) ? &dirs[direction] : nullptr;
}
const std::vector<int>* keptPath(const DirectionTrace& d) {
  const int p = d.choice.path;
  return p >= 0 && p < static_cast<int>(d.paths.paths.size()) ? &d.paths.paths[p] : nullptr;
}

// Targets whose expanded voxels hold dense voxel `v`, and whether it is the
// cluster's own or grown.
void describeDenseMembership(const Trace& trace, int v, SelectionInfo& info, int direction_hint) {
  for (int t = 0; t < static_cast<int>(trace.targets.size()); ++t) {
    const TargetTrace& target = trace.targets[t];
    const auto it = std::find(target.expanded_voxels.begin(), target.expanded_voxels.end(), v);
    if (it == target.expanded_voxels.end()) continue;
    const int k = static_cast<int>(it - target.expanded_voxels.begin());  // cluster's own come first
    const bool own = k < target.expanded_cluster_count;
    info.rows.push_back({"Target", std::to_string(t) + (own ? " (cluster's own voxel)" : " (grown upward)")});
    for (int d = 0; d < static_cast<int>(target.directions.size()); ++d) {
      if (direction_hint >= 0 && d != direction_hint) continue;
      const SliceGraph& g = target.directions[d].graph;
      const auto at = std::find(g.voxels.begin(), g.voxels.end(), v);
      if (at == g.voxels.end()) continue;
      const auto i = static_cast<std::size_t>(at - g.voxels.begin());
      const std::string& name = target.directions[d].name;
      if (i < g.voxel_slice.size()) info.rows.push_back({"Slice (" + name + ")", std::to_string(g.voxel_slice[i])});
      if (i < g.voxel_node.size()) info.rows.push_back({"Node (" + name + ")", std::to_string(g.voxel_node[i])});
    }
    info.why.push_back(own ? "Part of the tomato cluster of target " + std::to_string(t) + "."
                           : "Reached by the upward expansion of target " + std::to_string(t) +
                                 " (steps that never go down, inside the growth box).");
    return;
  }
  info.why.push_back("Not reached by any target's expansion.");
}

void describeSparse(const Trace& trace, int v, SelectionInfo& info) {
  if (v < 0 || v >= trace.sparse.size()) return;
  info.rows.push_back({"Sparse voxel", std::to_string(v)});
  info.rows.push_back({"Points in voxel", std::to_string(trace.sparse.pointCount(v))});
  info.rows.push_back({"Voxel mean colour", rgbText(trace.sparse.meanColor(v))});
  const bool tomato = v < static_cast<int>(trace.sparse_is_tomato.size()) && trace.sparse_is_tomato[v];
  info.rows.push_back({"SVM label", tomato ? "tomato (1)" : "background (0)"});
  const int cluster = v < static_cast<int>(trace.sparse_cluster.size()) ? trace.sparse_cluster[v] : -1;
  info.rows.push_back({"Cluster", cluster >= 0 ? std::to_string(cluster) : "none"});
  if (!tomato)
    info.why.push_back("The SVM classified the voxel's mean colour as background.");
  else if (cluster < 0)
    info.why.push_back("Tomato-coloured, but its connected group had fewer than " +
                       std::to_string(trace.config.min_cluster_voxels) + " voxels and was dropped.");
  else
    info.why.push_back("Tomato voxel in cluster " + std::to_string(cluster) + ".");
}

// Steps from the fruit end of the searched stretch (the path's start if unknown).
int fromFruit(const PathChoice& choice, int pos) {
  return choice.segment_begin >= 0 ? std::abs(pos - choice.segment_begin) : pos;
}

void describeNode(const Trace& trace, const PickId& id, SelectionInfo& info) {
  const DirectionTrace* dir = directionOf(trace, id.target, id.direction);
  if (!dir || id.index < 0 || id.index >= static_cast<int>(dir->graph.nodes.size())) {
    info.title = "Node (no longer in the trace)";
    return;
  }
  const TargetTrace& target = trace.targets[id.target];
  const SliceNode& node = dir->graph.nodes[id.index];
  const NodeRole role =
      id.index < static_cast<int>(dir->node_roles.size()) ? dir->node_roles[id.index] : NodeRole::Other;
  const double threshold = trace.config.peduncle_max_mahalanobis;
  info.title = "Node " + std::to_string(id.index) + " (target " + std::to_string(id.target) + ", " + dir->name + ")";
  info.position = node.center;
  info.rows.push_back({"Centre", vec(node.center)});
  info.rows.push_back({"Slice", std::to_string(node.slice) + " of " + std::to_string(dir->graph.slice_count)});
  info.rows.push_back({"Voxels", std::to_string(node.voxels.size())});
  info.rows.push_back({"Width w", mm(node.width)});
  info.rows.push_back({"Distance d", mm(node.distance)});
  info.rows.push_back({"Mahalanobis D", fmt("%.3f", node.mahalanobis)});
  info.rows.push_back({"Role", roleName(role)});

  const std::vector<int>* kept = keptPath(*dir);
  const int pos = positionOnKeptPath(*dir, id.index);
  const PathChoice& choice = dir->choice;
  if (kept)
    info.rows.push_back({"Kept path", std::to_string(choice.path) + " (" + std::to_string(kept->size()) + " nodes)"});
  if (pos >= 0) info.rows.push_back({"Position on path", std::to_string(pos)});
  if (choice.segment_begin >= 0)
    info.rows.push_back(
        {"Searched stretch", std::to_string(choice.segment_begin) + " .. " + std::to_string(choice.segment_end)});
  const bool in_segment = pos >= 0 && choice.segment_begin >= 0 &&
                          pos >= std::min(choice.segment_begin, choice.segment_end) &&
                          pos <= std::max(choice.segment_begin, choice.segment_end);
  const bool is_minimum =
      pos >= 0 && std::find(choice.local_minima.begin(), choice.local_minima.end(), pos) != choice.local_minima.end();
  if (pos >= 0) info.rows.push_back({"Local minimum reached", is_minimum ? "yes" : "no"});

  if (id.index == choice.node) {
    if (choice.accepted && target.chosen_direction == id.direction)
      info.why.push_back(
          "Chosen: the first local minimum of D along the kept path that hill climbing reached; "
          "this is target " +
          std::to_string(id.target) + "'s cutting point.");
    else if (choice.accepted)
      info.why.push_back(
          "Best node of this direction, but the target's cut was taken in direction " +
          (target.chosen_direction >= 0 ? target.directions[target.chosen_direction].name : std::string("none")) + ".");
    else
      info.why.push_back("Hill climbing stopped here, but the direction was rejected: " + choice.reason + ".");
  } else if (pos >= 0) {
    if (choice.segment_begin >= 0 && !in_segment)
      info.why.push_back("Not chosen: outside the fruit-to-stem stretch of the path (positions " +
                         std::to_string(choice.segment_begin) + " .. " + std::to_string(choice.segment_end) +
                         "), where the cut is searched.");
    else if (choice.position >= 0 && fromFruit(choice, pos) > fromFruit(choice, choice.position))
      info.why.push_back("Not chosen: it lies beyond the chosen node (position " + std::to_string(choice.position) +
                         ") seen from the fruit; the search keeps the first local minimum from the fruit side.");
    else if (!is_minimum)
      info.why.push_back("Not chosen: D is not a local minimum that the randomized hill climbing reached here.");
    else
      info.why.push_back("Not chosen although a local minimum was reached here; see the direction's verdict.");
  } else if (kept) {
    info.why.push_back("Not on the kept path (path " + std::to_string(choice.path) +
                       "): only its nodes are candidates.");
  } else {
    info.why.push_back("No path was kept in this direction" +
                       (choice.reason.empty() ? std::string(".") : ": " + choice.reason + "."));
  }
  if (role == NodeRole::Fruit)
    info.why.push_back("Holds tomato-coloured voxels: a fruit node, never cut.");
  else if (role == NodeRole::Stem)
    info.why.push_back("Wider than mu_w + " + fmt("%.1f", trace.config.stem_min_width_sigmas) +
                       " sigma_w: a stem node.");
  else if (role == NodeRole::Peduncle)
    info.why.push_back("D below the peduncle threshold " + fmt("%.2f", threshold) + ": a peduncle node.");
  else if (node.mahalanobis > threshold)
    info.why.push_back("D above the peduncle threshold " + fmt("%.2f", threshold) + ".");
}

void describeCut(const Trace& trace, const PickId& id, SelectionInfo& info) {
  if (!validTarget(trace, id.target)) return;
  const TargetTrace& t = trace.targets[id.target];
  info.title = "Target " + std::to_string(id.target) + (t.accepted ? " cutting point" : " (rejected)");
  info.rows.push_back({"Cluster", std::to_string(t.cluster)});
  info.rows.push_back({"Fruit top", vec(t.fruit_top)});
  if (t.accepted) {
    info.position = t.cutting_point;
    info.rows.push_back({"Cutting point", vec(t.cutting_point)});
    if (t.chosen_direction >= 0 && t.chosen_direction < static_cast<int>(t.directions.size()))
      info.rows.push_back({"Direction", t.directions[t.chosen_direction].name});
    info.rows.push_back({"Width w", mm(t.width)});
    info.rows.push_back({"Distance d", mm(t.distance)});
    info.rows.push_back({"Mahalanobis D", fmt("%.3f", t.mahalanobis)});
    info.why.push_back(
        "Accepted: the path runs from a peduncle node to a stem node and its first local minimum of D was kept.");
  } else {
    info.position = t.fruit_top;
    info.why.push_back("Rejected: " + (t.reason.empty() ? std::string("no reason recorded") : t.reason) + ".");
  }
  for (const DirectionTrace& d : t.directions)
    info.rows.push_back({"  " + d.name, d.choice.accepted ? "accepted, D " + fmt("%.3f", d.choice.mahalanobis)
                                                          : "rejected: " + d.choice.reason});
}

}  // namespace

int positionOnKeptPath(const DirectionTrace& direction, int node) {
  const std::vector<int>* kept = keptPath(direction);
  if (!kept) return -1;
  const auto it = std::find(kept->begin(), kept->end(), node);
  return it == kept->end() ? -1 : static_cast<int>(it - kept->begin());
}

std::optional<Eigen::Vector3f> pickPosition(const Trace& trace, const PickId& id) {
  switch (id.kind) {
    case PickKind::Point:
      if (trace.cloud && id.index >= 0 && id.index < static_cast<int>(trace.cloud->size()) &&
          isFinitePoint(trace.cloud->points[id.index]))
        return trace.cloud->points[id.index];
      return std::nullopt;
    case PickKind::SparseVoxel:
      if (id.index >= 0 && id.index < trace.sparse.size()) return trace.sparse.center(id.index);
      return std::nullopt;
    case PickKind::DenseVoxel:
      if (id.index >= 0 && id.index < trace.dense.size()) return trace.dense.center(id.index);
      return std::nullopt;
    case PickKind::Node: {
      const DirectionTrace* d = directionOf(trace, id.target, id.direction);
      if (d && id.index >= 0 && id.index < static_cast<int>(d->graph.nodes.size()))
        return d->graph.nodes[id.index].center;
      return std::nullopt;
    }
    case PickKind::CuttingPoint:
      if (!validTarget(trace, id.target)) return std::nullopt;
      return trace.targets[id.target].accepted ? trace.targets[id.target].cutting_point
                                               : trace.targets[id.target].fruit_top;
    default:
      return std::nullopt;
  }
}

SelectionInfo describeSelection(const Trace& trace, const PickId& id) {
  SelectionInfo info;
  info.position = pickPosition(trace, id);
  switch (id.kind) {
    case PickKind::Point: {
      info.title = "Point " + std::to_string(id.index);
      if (!info.position) break;
      const Rgb c = trace.cloud->colors[id.index];
      info.color = c;
      info.rows.push_back({"Position", vec(*info.position)});
      info.rows.push_back({"Colour", rgbText(c)});
      const int v = trace.sparse.findPoint(*info.position);
      if (v >= 0)
        describeSparse(trace, v, info);
      else
        info.why.push_back("Its sparse voxel had fewer than " +
                           std::to_string(trace.config.min_points_per_sparse_voxel) + " points and was dropped.");
      const int dv = trace.dense.findPoint(*info.position);
      if (dv >= 0) {
        info.rows.push_back({"Dense voxel", std::to_string(dv)});
        describeDenseMembership(trace, dv, info, id.direction);
      }
      break;
    }
    case PickKind::SparseVoxel:
      info.title = "Sparse voxel " + std::to_string(id.index);
      if (info.position) {
        info.rows.push_back({"Centre", vec(*info.position)});
        info.color = trace.sparse.meanColor(id.index);
      }
      describeSparse(trace, id.index, info);
      break;
    case PickKind::DenseVoxel:
      info.title = "Dense voxel " + std::to_string(id.index);
      if (!info.position) break;
      info.color = trace.dense.meanColor(id.index);
      info.rows.push_back({"Centre", vec(*info.position)});
      info.rows.push_back({"Points", std::to_string(trace.dense.pointCount(id.index))});
      info.rows.push_back({"Mean colour", rgbText(trace.dense.meanColor(id.index))});
      describeDenseMembership(trace, id.index, info, id.direction);
      break;
    case PickKind::Node:
      describeNode(trace, id, info);
      break;
    case PickKind::Path: {
      const DirectionTrace* d = directionOf(trace, id.target, id.direction);
      info.title = "Path " + std::to_string(id.index);
      if (!d || id.index < 0 || id.index >= static_cast<int>(d->paths.paths.size())) break;
      info.rows.push_back({"Target", std::to_string(id.target)});
      info.rows.push_back({"Direction", d->name});
      info.rows.push_back({"Nodes", std::to_string(d->paths.paths[id.index].size())});
      info.why.push_back(id.index == d->choice.path ? "The kept path: the cut was searched along it."
                                                    : "An enumerated longest path, not the kept one.");
      break;
    }
    case PickKind::CuttingPoint:
      describeCut(trace, id, info);
      break;
    case PickKind::GroundTruth:
      info.title = "Ground-truth target " + std::to_string(id.index);
      break;
    case PickKind::None:
      break;
  }
  return info;
}

std::string targetSummary(const Trace& trace, int target) {
  if (!validTarget(trace, target)) return {};
  const TargetTrace& t = trace.targets[target];
  std::string s = "T" + std::to_string(target) + " ";
  if (t.accepted) {
    const bool has_dir = t.chosen_direction >= 0 && t.chosen_direction < static_cast<int>(t.directions.size());
    char buf[160];
    std::snprintf(buf, sizeof buf, "accepted %s  D %.2f  w %.1f mm  d %.1f mm",
                  has_dir ? t.directions[t.chosen_direction].name.c_str() : "?", t.mahalanobis, t.width * 1000.0,
                  t.distance * 1000.0);
    s += buf;
  } else {
    s += "rejected: " + t.reason;
  }
  return s;
}

}  // namespace cutpoint::studio
