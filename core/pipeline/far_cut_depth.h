// Beyond the paper: the depth of a cut, from its free part's nodes.
// Far targets: beyond 0.7 m the depth noise that stays after the 3x3
// smoothing (table1: half of it spatially smooth over about 6 pixels, as
// wide as a peduncle is long there) shifts a node's points together, so the
// chosen node's depth is off by 5 to 11 mm where the cut's other
// coordinates hold (9 of the far config's 14 false positives beyond the
// default's, table1 seeds 1-29, all on peduncle pixels of the generator's
// labels). The free part's nodes together span several noise cells: their
// mean depth is the cut's, moved back from the visible face to the
// peduncle's axis.
// Nearer targets: the chosen node's centre lies on the visible face (a
// median 1.7 mm in front of the centreline) and is sometimes pulled 6 to
// 11 mm in front of it (a sepal or a leaf's edge in the node, the smooth
// noise): the same move, kept to moves back and clear of the stem.
#pragma once
#include <Eigen/Core>

#include "cutpoint/pipeline/config.h"
#include "cutpoint/pipeline/peduncle_stats.h"
#include "cutpoint/pipeline/stem_model.h"
#include "cutpoint/pipeline/trace.h"

namespace cutpoint {

// The cut of an accepted `traced` direction on the ray through it, at the
// free part's mean range (its nodes weighted by their voxels, one point each
// there) plus pi/4 of mu_w / 2: the mean depth of a cylinder's visible half
// lies that far in front of its axis. A move along the ray changes no
// clearance the far steps test (measured across the line of sight).
Eigen::Vector3f cutOnFreePartAxis(const DirectionTrace& traced, const PeduncleStats& stats);

// A nearer cut's place: cutOnFreePartAxis where that lies farther from the
// camera than the cut and at least `stem_clearance` from the fitted stem's
// surface (near the camera the clearance is measured in 3D, so a move back
// can bring a cut in front of the stem nearer it); else the cut as it is.
// A move forward is never made: measured, it put cuts in front of the
// peduncle (table1 seeds 1-35: 4 detections fewer, 5 false positives more).
Eigen::Vector3f nearCutOnAxis(const DirectionTrace& traced, const StemModel& stem, const PeduncleStats& stats,
                              float stem_clearance);

}  // namespace cutpoint
