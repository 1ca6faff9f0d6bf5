#include "cutpoint/pipeline/peduncle_trace.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <optional>
#include <queue>

#include "cutpoint/pipeline/peduncle_chain.h"
#include "cutpoint/pipeline/voxel_chroma.h"

namespace cutpoint {

namespace {

using Kind = TraceVoxelKind;

}  // namespace

DirectionTrace tracePeduncle(const PeduncleTraceInput& in, const StemModel& stem, const PeduncleStats& stats,
                             const DetectorConfig& config, std::uint32_t seed) {
  DirectionTrace d = emptyTracedDirection(in);
  const VoxelGrid& grid = *in.dense;
  const float voxel = grid.voxelSize();
  if (!stem.found) {
    d.choice.reason = "peduncle not visible: " + stem.reason;
    return d;
  }
  // A stem's visible voxels lie on its surface, about a radius from the
  // axis. A path reaches the stem where it comes within trace_stem_contact
  // of that surface (or, with 0, touches a stem voxel; 26-adjacent either
  // way: a peduncle in front of the stem is beside it in the image, not
  // joined).
  const float stem_core = stem.radius + 0.5f * voxel;

  std::optional<VoxelNeighbours> own_neighbours;
  VoxelNeighbours& neighbours = in.dense_neighbours != nullptr
                                    ? *in.dense_neighbours
                                    : own_neighbours.emplace(grid, config.occlusionBridgeSteps());
  // The 26 neighbours where only which of them matters, not their order.
  auto forEachAdjacent = [&](int v, auto&& f) { neighbours.forEachBridged(v, 0, f); };

  const int n = static_cast<int>(in.region.size());
  VoxelScratch local(grid.size(), -1);
  std::vector<Kind> kind(n);
  for (int i = 0; i < n; ++i) {
    const int v = in.region[i];
    local.set(v, i);
    if ((*in.dense_is_tomato)[v])
      kind[i] = i < in.cluster_voxel_count ? Kind::Fruit : Kind::OtherFruit;
    else
      kind[i] = stem.distance(grid.centroid(v)) <= stem_core ? Kind::Stem : Kind::Free;
  }
  // Tomato-coloured voxels the expansion found touching the cluster's own
  // (its fruit's top, above the sparse cluster's reach) are that fruit:
  // every other-fruit voxel joined to a fruit voxel through other-fruit
  // voxels. Grown from the other-fruit voxels beside the fruit, not from
  // the fruit's voxels: there are far fewer of them.
  auto touchesFruit = [&](int i) {  // a fruit voxel, or one beside a fruit voxel
    bool touches = kind[i] == Kind::Fruit;
    forEachAdjacent(in.region[i], [&](int nb) {
      const int j = local.get(nb);
      if (j >= 0 && kind[j] == Kind::Fruit) touches = true;
    });
    return touches;
  };
  std::vector<int> grow;
  for (int i = 0; i < n; ++i)
    if (kind[i] == Kind::OtherFruit && touchesFruit(i)) {
      kind[i] = Kind::Fruit;
      grow.push_back(i);
    }
  while (!grow.empty()) {
    const int i = grow.back();
    grow.pop_back();
    forEachAdjacent(in.region[i], [&](int nb) {
      const int j = local.get(nb);
      if (j >= 0 && kind[j] == Kind::OtherFruit) {
        kind[j] = Kind::Fruit;
        grow.push_back(j);
      }
    });
  }

  // The stem's colour, which a cut must share (trace_max_stem_chroma_gap),
  // read once for all the chains tried.
  Eigen::Vector3f stem_chromaticity = Eigen::Vector3f::Zero();
  if (config.trace_max_stem_chroma_gap > 0.f) {
    std::vector<int> stem_voxels;
    for (int i = 0; i < n; ++i)
      if (kind[i] == Kind::Stem) stem_voxels.push_back(in.region[i]);
    stem_chromaticity = voxelChromaticity(grid, stem_voxels);
  }

  // Shortest paths of free voxels from the fruit to the stem's surface. A
  // voxel at the stem ends a path (the search does not go on from it), so no
  // path runs along the stem's surface to another junction. A path that
  // never comes within trace_stem_contact of the surface (a peduncle joining
  // the stem's front, where the fitted surface lies behind its last free
  // voxel) ends where it touches a stem voxel instead.
  std::vector<float> dist(n);
  std::vector<int> prev(n), touching;
  std::vector<char> barred(n, 0);  // free voxels of a contact, out of the search
  // Where no path exists, steps may jump up to trace_gap_voxels missing
  // voxels (a peduncle 3 to 5 pixels wide loses a voxel to noise or a thin
  // occluder): the voxels beyond the 26-neighbourhood, up to that reach
  // along each axis; set only once no path exists (0, the search jumps
  // nothing).
  int gap_reach = 0;
  std::vector<int> gap_neighbours;  // of the voxel being expanded
  // Whether a free voxel is where the rest of its peduncle is hidden behind
  // the stem (trace_hidden_contact): the last search, where no other finds
  // the stem.
  auto behindTheStemsSilhouette = [&](const Eigen::Vector3f& c, float surface_distance) {
    return surface_distance < config.trace_hidden_contact && !stem.inFrontOfAxis(c) &&
           stem.silhouetteDistance(c) < config.trace_stem_contact;
  };
  auto searchJunctions = [&](bool by_contact, bool behind_silhouette) {
    dist.assign(n, std::numeric_limits<float>::infinity());
    prev.assign(n, -1);
    touching.clear();
    using Entry = std::pair<float, int>;
    std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
    for (int i = 0; i < n; ++i)
      if (kind[i] == Kind::Fruit) {
        dist[i] = 0.f;
        queue.push({0.f, i});
      }
    while (!queue.empty()) {
      // Plain names, not a structured binding: the lambda below captures them.
      const float cost = queue.top().first;
      const int i = queue.top().second;
      queue.pop();
      if (cost > dist[i]) continue;
      const int v = in.region[i];
      // The voxels a jump over missing ones reaches (none outside the gap
      // pass): looked up once, for the stem test and the steps below.
      // The box's voxels in order of z, y, x, its columns looked up once
      // each (a look-up per offset was most of the gap pass's time).
      gap_neighbours.clear();
      if (gap_reach > 0) {
        const Eigen::Vector3i c = grid.coord(v), r = Eigen::Vector3i::Constant(gap_reach);
        grid.forEachInBox(c - r, c + r + Eigen::Vector3i::Ones(), [&](int nb) {
          if ((grid.coord(nb) - c).cwiseAbs().maxCoeff() > 1) gap_neighbours.push_back(nb);
        });
      }
      bool at_stem = false;
      if (kind[i] == Kind::Free && by_contact) {
        const Eigen::Vector3f c = grid.centroid(v);
        const float surface_distance = stem.surfaceDistance(c);
        at_stem = surface_distance < config.trace_stem_contact ||
                  (behind_silhouette && behindTheStemsSilhouette(c, surface_distance));
      } else if (kind[i] == Kind::Free) {
        forEachAdjacent(v, [&](int nb) {
          const int j = local.get(nb);
          if (j >= 0 && kind[j] == Kind::Stem) at_stem = true;
        });
        // A jump over missing voxels may land on the stem too: the
        // peduncle's junction is where a thin structure loses its voxels.
        for (int nb : gap_neighbours)
          if (const int j = local.get(nb); j >= 0 && kind[j] == Kind::Stem) at_stem = true;
      }
      if (at_stem) {
        touching.push_back(i);
        continue;
      }
      auto relax = [&](int nb) {
        const int j = local.get(nb);
        if (j < 0 || kind[j] != Kind::Free || barred[j]) return;
        const float c = cost + (grid.centroid(nb) - grid.centroid(v)).norm();
        if (c < dist[j]) {
          dist[j] = c;
          prev[j] = i;
          queue.push({c, j});
        }
      };
      const int bridge = kind[i] == Kind::Fruit ? config.occlusionBridgeSteps() : config.traceFreeBridgeSteps();
      neighbours.forEachBridged(v, bridge, relax);
      for (int nb : gap_neighbours) relax(nb);
    }
  };
  // A path ends within trace_stem_contact of the stem's surface or, where
  // none does, beside a stem voxel, or else behind the stem's silhouette;
  // where none of these, gaps may be jumped.
  auto searchAll = [&] {
    searchJunctions(config.trace_stem_contact > 0.f, false);
    if (touching.empty() && config.trace_stem_contact > 0.f) searchJunctions(false, false);
    if (touching.empty() && config.trace_hidden_contact > 0.f) searchJunctions(true, true);
  };
  // Jumps over missing voxels, once needed, stay for the searches after: a
  // contact pass bars the contact's voxels, and the way round by the
  // peduncle may have a hole the first search did not need to jump (table1
  // seeds 1-35: 18 more found, 2 more false positives).
  auto searchJumpingGapsIfNeeded = [&] {
    searchAll();
    if (touching.empty() && gap_reach == 0 && config.trace_gap_voxels > 0) {
      gap_reach = 1 + config.trace_gap_voxels;
      searchAll();
    }
  };
  searchJumpingGapsIfNeeded();
  if (touching.empty()) {
    d.choice.reason = "peduncle not visible: no path of non-fruit voxels leads from the fruit to the stem";
    return d;
  }
  // Junctions in order of path length, at most trace_max_paths of them; of
  // the chains that hold a cut, the one with the longest free part wins. A
  // fruit hanging against the stem gives short paths beside the peduncle's,
  // across the contact through a sepal or a leaf's edge; some of them still
  // hold a cut, nearer the stem than the peduncle's (table1, five seeds:
  // first accepted chain 744 found, 13 false positives; longest free part
  // 750 and 6).
  DirectionTrace first_rejected, best;
  bool any_rejected = false, any_accepted = false;
  float best_free_length = 0.f;
  // A fruit hanging against the stem: every path crosses the contact in a
  // step or two (or in a chain with no node clear of the stem), and the
  // shortest-path tree gives the peduncle's own junction to the contact too.
  // Barring the contact's free voxels at the fruit and searching again lets
  // the paths go round by the peduncle.
  // The free voxels of a path's first `count` voxels (the whole path, or
  // those at the fruit: up to the attachment, and at least one step off it).
  auto barFreeVoxels = [&](const std::vector<int>& path, std::size_t count) {
    for (std::size_t k = 0; k < count && k < path.size(); ++k)
      if (kind[path[k]] == Kind::Free) barred[path[k]] = 1;
  };
  auto atTheFruit = [](int leave) { return static_cast<std::size_t>(std::max(leave, 1)) + 1; };
  for (int pass = 0; pass <= config.trace_contact_passes && !any_accepted; ++pass) {
    if (pass > 0) {
      searchJumpingGapsIfNeeded();
      if (touching.empty()) break;
    }
    int tried = 0;
    for (int end : touching) {
      std::vector<int> path;  // local ids, fruit first
      for (int i = end; i >= 0; i = prev[i]) path.push_back(i);
      std::reverse(path.begin(), path.end());
      // The chain starts where the path leaves the fruit: calyx sepals lie on
      // the fruit, so the last path voxel touching a fruit voxel is the
      // attachment.
      int leave = 0;
      for (int k = 0; k < static_cast<int>(path.size()); ++k)
        if (touchesFruit(path[k])) leave = k;
      if (static_cast<int>(path.size()) - leave < 3) {
        barFreeVoxels(path, atTheFruit(leave));
        continue;
      }
      DirectionTrace candidate = evaluateChain(in, stem, stats, config, seed, kind, local,
                                               std::vector<int>(path.begin() + leave, path.end()), stem_chromaticity);
      if (candidate.choice.accepted) {
        const float free_length = candidate.graph.nodes[candidate.choice.segment_end].distance;
        if (!any_accepted || free_length > best_free_length) {
          best_free_length = free_length;
          best = std::move(candidate);
        }
        any_accepted = true;
      } else {
        // Too short to cut clear of the stem: a way across the contact too.
        // Long enough that its width or D decided: a way that is no
        // peduncle (across the contact by a sepal or a leaf's edge, or along
        // the stem's flank), barred whole so the next pass goes round it;
        // such a chain used to end the passes, which left the peduncle
        // beside it untried (table1 seeds 1-35: 47 more found, 8 more false
        // positives; barred only at the fruit, 59 and 7 more, as the next
        // pass then finds the same way a voxel aside and cuts it).
        if (candidate.choice.segment_begin < 0)
          barFreeVoxels(path, atTheFruit(leave));
        else
          barFreeVoxels(path, path.size());
        if (!any_rejected) {
          first_rejected = std::move(candidate);
          any_rejected = true;
        }
      }
      if (++tried >= config.trace_max_paths) break;
    }
  }
  if (any_accepted) return best;
  if (any_rejected) return first_rejected;
  d.choice.reason = "the fruit touches the stem: no peduncle between them to cut";
  return d;
}

}  // namespace cutpoint
