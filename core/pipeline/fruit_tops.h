// A cluster's further fruit tops: two trusses' fruit grown into one cluster
// of 12 mm voxels (a truss in front of another, or beside it) give the
// cluster two tops, and the cluster's single highest point anchors only one
// truss's trace. Each further top is a target of its own (docs/method.md,
// "Two trusses in one cluster").
#pragma once
#include <Eigen/Core>

#include "cutpoint/io/cloud.h"
#include "cutpoint/pipeline/color_model.h"
#include "cutpoint/pipeline/tomato_clusters.h"
#include "cutpoint/pipeline/trace.h"
#include "cutpoint/pipeline/voxel_grid.h"

namespace cutpoint {

// Fills cluster.other_top_points: each cluster voxel's highest tomato point
// that has no higher such point within `min_distance` across `up`, lies
// that far across `up` from every top taken before it (the cluster's own
// first) and at most `max_drop` below the cluster's top. A fruit's surface
// falls away from its top on every side, so one fruit gives one such peak;
// two trusses' fruit grown into one cluster give two.
void findOtherFruitTops(const Cloud& cloud, const VoxelGrid& grid, const ColorModel& model, const Eigen::Vector3f& up,
                        float min_distance, float max_drop, TomatoCluster& cluster);

// Whether an accepted target's traced chain leaves the fruit (its first
// node) nearer, across `up`, to another top of `cluster` than to its own.
// A further top's trace starts from every fruit voxel of its cluster, so it
// may leave from another top's fruit: that top's peduncle found again, or a
// way off that fruit the other top's own trace did not take (table1 seeds
// 1-29, tops 30 mm apart: 23 more false positives and a stem cut where such
// chains were kept, 4 where they were not).
bool leavesNearerAnotherTop(const Cloud& cloud, const Eigen::Vector3f& up, const TomatoCluster& cluster,
                            const TargetTrace& target);

}  // namespace cutpoint
