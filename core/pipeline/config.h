// Every knob of the method, in one plain struct with defaults (KISS-ICP
// style). Loadable from / savable to JSON; unknown keys are an error so a
// typo in a config file never silently falls back to a default.
#pragma once
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <string>

namespace cutpoint {

struct DetectorConfig {
  // --- Step 1: voxelization (metres). Sparse is a fraction of a fruit so a
  // cherry tomato (r >= 10 mm) still covers several voxels; dense is below the
  // thinnest peduncle (3 mm) so it survives as its own voxel chain. 2.5 mm
  // rather than the paper's 3: a peduncle beside the stem or its fruit keeps
  // a voxel of its own more often (table1, three seeds: 14 fewer false
  // positives of 34, 3 fewer detections of 439; docs/method.md).
  float sparse_voxel_size = 0.012f;
  float dense_voxel_size = 0.0025f;
  // Points farther from the camera than this are ignored: beyond any arm's
  // reach, and at that range depth noise scatters single points into voxels.
  float max_range = 2.0f;
  int min_points_per_sparse_voxel = 2;  // voxels with fewer points are noise
  int min_points_per_dense_voxel = 2;   // drops isolated flying pixels

  // --- Step 2: colour classification and tomato clusters.
  std::string svm_file = "svm.yml";  // relative paths resolve against assets/
  int color_lut_bits = 5;            // SVM decisions cached on a 2^bits RGB grid; 0 = exact
  int min_cluster_voxels = 4;        // sparse voxels; smaller clusters are dropped

  // --- Step 3: upward expansion on dense voxels.
  Eigen::Vector3f up{0.f, -1.f, 0.f};  // against gravity, camera frame
  float max_growth_height = 0.08f;     // above the fruit top
  float max_growth_radius = 0.08f;     // horizontal distance from the fruit top
  // Grown voxels stay above top - this. The highest red point of a tilted
  // fruit is not where its peduncle leaves it: the calyx sits up to 6 mm
  // lower on the generated scenes (the paper's method keeps 3 mm).
  float growth_floor_below_top = 0.012f;
  // true: every growth step goes up or sideways, never down; false: growth
  // goes anywhere in the half-space above the floor, so a landscape
  // peduncle that sags towards its stem is still followed.
  bool growth_steps_never_down = false;
  // Steps 3-4: voxels beside each other in the image but up to this far
  // apart along the line of sight count as adjacent (one view cannot see
  // what joins them). 0 = plain 26-adjacency, the paper's: there bridging
  // merged vertical peduncles with the stem behind them. The traced peduncle
  // bridges 20 mm (a peduncle often leaves the back of its fruit) and joins
  // the stem only by plain adjacency, so the default bridges.
  float occlusion_bridge_depth = 0.02f;

  // --- Step 4: slicing and the directed acyclic graph.
  float slice_thickness = 0.0f;        // 0 = the dense voxel size
  float end_effector_angle_deg = 0.f;  // rotates the search directions about the view axis
  bool search_vertical = true;
  bool search_horizontal = true;  // both signs of the horizontal axis

  // --- Step 5: paths, Mahalanobis distance, hill climbing.
  std::string stats_file = "stats.json";
  int max_paths = 2000;       // enumeration cap per direction
  int hill_climb_window = 2;  // half-width of the random local window
  int hill_climb_restarts = 16;
  unsigned seed = 1;
  float peduncle_max_mahalanobis = 9.21f;  // chi-square, 2 dof, 99 %
  float stem_min_width_sigmas = 3.0f;      // wider than mu_w + k sigma_w = stem
  // A node that wide but within this height above the fruit top is the
  // calyx (sepals spread over the fruit's shoulders), on the fruit's side.
  float calyx_height = 0.010f;
  // A cut node's centre keeps at least this distance (across the line of
  // sight) from the voxels of the stem node that ends its stretch: a cut at
  // the junction would wound the stem.
  float min_stem_clearance = 0.004f;

  // --- Beyond the paper: where its steps 4-5 lose the peduncle.
  // "trace": fit the main stem, trace the peduncle as the shortest path of
  // non-fruit voxels from the fruit to the stem, and cut on it (the default);
  // "dag": the paper's slices, longest paths and first minimum of D.
  std::string cut_search = "trace";
  // Fruit farther from the camera than this (along the line of sight) are
  // rejected as "peduncle not visible at this range": beyond it a peduncle is
  // 2 to 4 pixels wide and a 2.5 mm voxel chain holds too few of its points
  // (on the real frames, before the range limit, 14 of the 18 cuts made, all
  // beyond 0.78 m, fell on a leaf or a fruit). With the far steps below,
  // 1.0 m (assets/far_fruit.json). 0 = no limit, the paper's method.
  float max_target_range = 0.75f;
  // --- Beyond the paper: far targets (docs/method.md, "Far fruit"). Beyond
  // far_from, on organized clouds: the dense grid is built from depths
  // smoothed over 3x3 pixels (depth_smoothing.h), its voxels keep a single
  // point, the cut's stem clearance is measured across the line of sight
  // (stem_model.h, silhouetteDistance), a cut inside a surface is
  // rejected (cut_surroundings.h), a node's width counts its last pixel,
  // the cut takes its free part's depth (far_cut_depth.h) and a node in
  // front of the stem may be clear of it by depth (far_front_clearance).
  // 0 = never: the steps as near the camera, the default, as they cost
  // more than the 10 ms budget on the real frames (warm, in-process: 5.4 ->
  // 19 ms at the most);
  // assets/far_fruit.json turns them on (0.7 m) with max_target_range 1.0 m.
  float far_from = 0.f;
  float far_smoothing_tolerance = 0.018f;  // neighbours within this times z^2 of a pixel's depth (3 sigma of table1's)
  // A far node's width is its points' extent plus this many pixel pitches
  // (at its depth, along its width axis): the extent runs from the first
  // pixel's centre to the last's, a pixel short of the strip it samples,
  // which at 0.9 m is a third of a peduncle's width (there most peduncle
  // nodes read 0-1.5 mm wide, D(n) rose past peduncle_max_mahalanobis and
  // the only candidate left was the widened node at the calyx). 0 = off.
  float far_width_pixels = 1.f;
  // A far cut's depth is its free part's mean, moved back to the peduncle's
  // axis (far_cut_depth.h): the chosen node alone is off by up to 11 mm
  // where the smooth part of the depth noise shifts it.
  bool far_cut_depth_from_free_part = true;
  // A nearer cut moves back along its ray to its free part's axis the same
  // way (far_cut_depth.h, cutOnFreePartAxis), but only where that lies
  // behind it and at least this far from the fitted stem's surface: a node
  // pulled in front of the peduncle (a sepal, a leaf's edge, the depth
  // noise's smooth part) was cut 6 to 11 mm in front of the centreline,
  // and a move forward or nearer the stem measured worse (docs/method.md,
  // "The cut on the axis, and a judged chain barred"). 0 = off.
  float near_cut_axis_clearance = 0.005f;
  // A far node on the stem's silhouette that lies in front of the stem is
  // clear of it when its distance from the fitted surface in 3D is at least
  // the clearance plus this margin (a node's depth is one noisy reading; the
  // margin keeps it off the stem-cut zone, radius + 3 mm), and the fitted
  // stem spans at least far_front_min_stem_length (a short fit's depth is
  // not known to a few millimetres: on the real frames a 43 mm fit had a
  // leaf's edge 10 mm in front of it). Used only for a chain the silhouette
  // leaves too short to cut clear of the stem: a fruit hanging against its
  // stem whose peduncle arcs in front of it (table1 seeds 1-29, 0.6 to 1 m:
  // most of the 70 such misses). Table1 seeds 1-29, far config: 4656 -> 4665
  // detected, 0 stem cuts, 43 -> 44 false positives (docs/method.md, "Far
  // fruit"). With it on, the surface test leaves out the samples on the
  // stem's silhouette beside a cut on it (the stem behind the peduncle, off
  // its fit by the depth noise, read as a surface beside it: 4665 -> 4673
  // detected, 44 -> 46 false positives). 0 = off (the silhouette only).
  float far_front_clearance = 0.003f;
  float far_front_min_stem_length = 0.06f;
  // The surface test: pixels from the widest peduncle's half width
  // (mu_w + stem_min_width_sigmas sigma_w) / 2 to this much further beside
  // the cut, on both sides; a sample is open when it has no return or lies
  // more than surface_depth_gap behind the cut; a side with less than
  // surface_open_share open is a surface. Samples within surface_stem_margin
  // of the fitted stem's surface are left out (and, beside a cut on the
  // stem's silhouette, with far_front_clearance on, those on the silhouette).
  float surface_test_band = 0.004f;
  float surface_depth_gap = 0.01f;
  float surface_open_share = 0.5f;
  float surface_stem_margin = 0.003f;
  // The stem: a near-vertical line fitted by RANSAC to the non-tomato dense
  // voxels around the fruit; voxels within its radius are the stem.
  float stem_max_tilt_deg = 35.f;  // stems lean up to 20 deg, cameras roll up to 8
  // Lines within this tilt are searched first; the search widens to
  // stem_max_tilt_deg only where none of them is a stem (stem_model.cpp).
  float stem_preferred_tilt_deg = 20.f;
  float stem_band_half_width = 0.008f;  // RANSAC inlier band across the line of sight
  float stem_band_depth = 0.015f;       // ... and along it (a stem is seen as a half cylinder)
  // The line refitted to the band's voxels is refitted twice more to those
  // within this of it along the line of sight: the stem's visible half
  // cylinder lies within a radius of its axis, while a peduncle, sepals or a
  // leaf in front of it or behind it, inside the first band, tilt the axis
  // in depth (five table1 seeds: median angle error 1.0 -> 0.8 degrees,
  // 95th percentile 4.6 -> 3.1).
  float stem_refit_band_depth = 0.010f;
  float stem_min_length = 0.03f;           // inliers must span this much along the axis
  float stem_min_inliers_per_voxel = 3.f;  // inliers per dense voxel length along the axis, at least
  float stem_max_radius = 0.012f;          // wider is a leaf or a wall, not a stem
  int stem_fit_iterations = 300;           // RANSAC line hypotheses (seeded by `seed`)
  // The peduncle trace's free part (from where it leaves the fruit to the
  // last node of its first stretch clear of the stem, plus a voxel) must be
  // this long, and thin:
  // lower median width at most mu_w + stem_min_width_sigmas sigma_w. Shorter free
  // parts are too short to cut clear of the stem.
  float trace_min_free_length = 0.003f;
  // A traced path ends at a free voxel whose centre lies within this of the
  // fitted stem's surface, so a peduncle running along the stem is followed
  // until it meets it. 0 = where a free voxel is 26-adjacent to a stem voxel
  // (one to two voxels off the surface; such a peduncle then ends at once).
  float trace_stem_contact = 0.003f;
  // Where no path reaches the stem, a path may end at a free voxel behind
  // the stem's axis, within this of its surface, whose line of sight passes
  // within trace_stem_contact of the stem's silhouette: a peduncle joining
  // the stem's back is hidden by the stem over its last stretch. 0 = never.
  float trace_hidden_contact = 0.008f;
  // Steps of the trace between two free voxels bridge at most this along the
  // line of sight; steps off the fruit bridge occlusion_bridge_depth (a
  // peduncle often leaves the back of its fruit). A longer bridge between
  // free voxels hops from a leaf or the peduncle's base across to the stem
  // and skips the peduncle's middle.
  float trace_free_bridge_depth = 0.005f;
  // A cut node lies at least this far along the trace from where it leaves
  // the fruit (d(n)): a node at the attachment cuts the calyx, not the
  // peduncle.
  float min_fruit_clearance = 0.001f;
  // Beyond this depth the trace's stem clearance (min_stem_clearance) grows
  // in proportion to depth: the fitted radius comes out small by a growing
  // margin with range (median 0.4 mm at 0.55 to 0.6 m, 1.1 mm at the 5th
  // percentile beyond 0.6 m), and 4 mm over radius + 3 mm leaves 1 mm for
  // it (docs/method.md, "Guards on the chain"). 0 = never.
  float stem_clearance_full_range = 0.55f;
  int trace_max_paths = 12;  // junctions with the stem tried, nearest first
  // Where no path leads from the fruit to the stem, the search runs again
  // with steps that jump up to this many missing dense voxels. 0 = none.
  int trace_gap_voxels = 1;
  // Where every path crosses from the fruit to the stem within a step or
  // two, or in a chain too short to cut clear of the stem (a fruit hanging
  // against the stem), the search runs again this many times with those
  // paths' free voxels at the fruit barred (a rejected chain long enough to
  // be judged by its width or D: all its free voxels), to find the
  // peduncle's way round. 0 = the contact ends the trace.
  int trace_contact_passes = 2;
  // A cut whose chromaticity (r, g, b over their sum) lies farther than this
  // from the stem's is on another organ: a peduncle is a branch of the stem,
  // the same tissue, while the calyx's sepals are a darker green, a leaf's
  // edge and an unripe fruit other colours. Such a chain is rejected and the
  // next junction tried. 0 = no colour test.
  float trace_max_stem_chroma_gap = 0.075f;
  // Where on the traced peduncle to cut: "middle" (D with mu_d at half the
  // traced length, lowest node) or "first_minimum" (the paper's: first local
  // minimum of D with the statistics' mu_d, by hill climbing).
  std::string trace_cut = "middle";
  // A cluster's further fruit tops (two trusses' fruit grown into one
  // cluster in 12 mm voxels): the highest tomato point of a cluster voxel
  // with no higher one within this distance across up, nor any top already
  // taken, is one more target (fruit_tops.h). It must exceed a sparse
  // voxel's diagonal across up (17 mm), or one fruit's flank is a top.
  // table1 seeds 1-29: 4562 -> 4567 detected, 0 stem cuts, 51 false
  // positives either way (25 mm: 2 more false positives; 40 mm: 4566).
  // 0 = one target per cluster (its highest point).
  float second_top_min_distance = 0.03f;
  // ... and lies at most this far below the cluster's highest point: trusses
  // side by side in the row give tops at about one height, while a top far
  // below is mostly a lower fruit of the same truss, with no peduncle of its
  // own to trace (seeds 1-29: the further tops that added false positives
  // lay 33 to 84 mm below, those that found a truss 1 to 11 mm; 15 to
  // 30 mm give the same).
  float second_top_max_drop = 0.02f;

  int occlusionBridgeSteps() const { return bridgeSteps(occlusion_bridge_depth); }  // in dense voxels
  int traceFreeBridgeSteps() const { return bridgeSteps(std::min(trace_free_bridge_depth, occlusion_bridge_depth)); }
  int bridgeSteps(float depth) const { return static_cast<int>(std::ceil(depth / dense_voxel_size - 1e-4f)); }
  float effectiveSliceThickness() const { return slice_thickness > 0.f ? slice_thickness : dense_voxel_size; }
};

// The paper's method as first implemented here (`--method paper`): kept
// selectable, and scored beside the default, while the default detector goes
// beyond the paper (the defaults with cut_search = "dag").
DetectorConfig paperMethodConfig();

// Throws InputError naming `file` on unreadable JSON, unknown keys, wrong
// types or invalid values. Keys absent from the file keep their defaults.
DetectorConfig loadConfig(const std::string& file);
DetectorConfig configFromJsonText(const std::string& text, const std::string& origin, const DetectorConfig& base = {});
std::string configToJsonText(const DetectorConfig& config);
void saveConfig(const DetectorConfig& config, const std::string& file);  // atomic
// Throws InputError(origin, ...) if a value is out of range.
void validateConfig(const DetectorConfig& config, const std::string& origin);

}  // namespace cutpoint
