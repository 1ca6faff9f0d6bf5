// `cutpoint generate`: procedural single-view RGB-D captures of greenhouse
// tomato trusses with ground truth.
//
// Each scene is a small greenhouse built from analytic primitives: the
// target plant's stem with a ripe truss whose peduncle (3-6 mm thick, length
// from one of Table 1's bins) runs near-vertically, near-horizontally or
// close beside the stem; fruits of cherry to medium size touching in a
// cluster with calyces of 5-6 sepals; unripe trusses; leaves; neighbouring
// plants, a second row, pipes, posts and a far hedge with gaps. A pinhole
// RGB-D camera 0.3-0.6 m away (rolled and pitched a few degrees) renders it by
// ray casting, with depth noise sigma = k z^2, quantisation, dropouts (random,
// dark, grazing, specular), flying pixels at depth edges, Lambert and
// Blinn-Phong shading under dappled canopy light, colour noise and optical
// blur. Short peduncles pull their fruit's calyx towards the stem (the fruit
// leans up to 40 degrees), so the fruit's highest point is not always the
// peduncle's fruit end; the cutting point (mid-length) always stays outside
// the stem-cut zone of docs/format.md "Scoring" (stem radius + 3 mm) by 1.5 mm.
//
// Per-point organ labels (Cloud::labels, and NAME.label.png for RGB-D):
//   0 background / other (greenhouse, support twine, pedicels between fruits,
//     and flying pixels, which belong to no organ)
//   1 stem            2 ripe fruit      3 leaf (blades and petioles)
//   4 unripe fruit    5 peduncle        6 calyx (sepals)
// Every ripe truss whose peduncle has at least `min_visible_peduncle_points`
// points with depth is a ground-truth target; unripe trusses never are.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "cutpoint/io/cloud.h"
#include "cutpoint/io/cloud_io.h"
#include "cutpoint/io/cloud_writer.h"
#include "cutpoint/io/ground_truth.h"

namespace cutpoint::synth {

enum Label : std::uint16_t {
  kLabelBackground = 0,
  kLabelStem = 1,
  kLabelRipeFruit = 2,
  kLabelLeaf = 3,
  kLabelUnripeFruit = 4,
  kLabelPeduncle = 5,
  kLabelCalyx = 6,
};

enum class PeduncleKind { Vertical, Horizontal, Adjacent };
std::string kindName(PeduncleKind kind);

// One scene to make: everything its random draws do not decide.
struct ScenePlan {
  int index = 0;
  std::uint64_t seed = 1;
  std::string name;  // "scene_003"
  std::string bin;   // short | medium | long
  PeduncleKind kind = PeduncleKind::Vertical;
  double peduncle_length_m = 0;  // drawn uniformly from the bin
  CloudFormat format = CloudFormat::PcdBinary;
  bool organized = true;  // PCD only; PLY is never organized, RGB-D always
  int width = 640, height = 480;
};

struct PlanRequest {
  std::string preset;  // "" | "table1" | "sample"
  int count = -1;      // -1: the preset's count (table1 150, sample 4, none 10)
  std::uint64_t seed = 1;
  std::string format;        // "" = the preset's; pcd-ascii ... rgbd | mixed
  std::string size;          // "" = the preset's, else "WxH"
  std::string bin;           // "" = the preset's; short | medium | long | any
  std::string kind;          // "" = the preset's; vertical | horizontal | adjacent | mixed
  bool unorganized = false;  // PCD without NaN points
};

// Table 1 bins, [lo, hi] in metres, as binForLength assigns them.
void binRange(const std::string& bin, double& lo, double& hi);

// Throws InputError("--preset" / "--format" / ..., problem) on bad values.
std::vector<ScenePlan> planScenes(const PlanRequest& request);

// Camera/sensor and scene-content knobs; defaults are the calibrated model.
struct GeneratorParams {
  // Sensor (metres unless noted).
  double noise_k = 0.006;             // sigma_z = k z^2: 1.5 mm at 0.5 m
  double noise_correlated = 0.5;      // share of sigma that is spatially smooth
  double noise_correlation_px = 6.0;  // feature size of the smooth part
  double depth_unit = 0.001;          // quantisation (and RGB-D depth_scale)
  double min_range = 0.2, max_range = 3.0;
  double dropout_rate = 0.02;                               // random missing depth
  double dark_luminance = 0.12;                             // darker than this loses depth ...
  double dark_dropout = 0.6;                                // ... with this probability
  double grazing_cos = 0.22;                                // |cos incidence| below this ...
  double grazing_dropout = 0.85;                            // ... loses depth with up to this probability
  double specular_level = 0.55;                             // highlights brighter than this ...
  double specular_dropout = 0.35;                           // ... lose depth (saturated IR) with this probability
  double edge_jump_m = 0.012;                               // depth edge: neighbour differs by more than
  double edge_jump_rel = 0.03;                              // ... this + rel * z
  double edge_dropout_near = 0.3, edge_flying_near = 0.15;  // foreground side of an edge
  double edge_dropout_far = 0.35, edge_flying_far = 0.3;    // background side
  double color_noise = 3.5;                                 // 8-bit sigma
  double blur_sigma_px = 0.6;                               // optics + demosaicing
  double focal_per_width = 0.96;                            // fx = fy = this * width (about 55 deg HFOV)
  // Camera placement.
  double min_distance = 0.30, max_distance = 0.60;
  double max_roll_deg = 8, max_pitch_deg = 8, max_yaw_deg = 12;
  double aim_offset = 0.15;  // target within +-this fraction of the image centre
  // Visibility.
  int min_visible_peduncle_points = 3;       // "visible": a few points with depth
  int min_primary_peduncle_points = 20;      // the aimed-at target is rebuilt until this visible
  double min_target_visible_fraction = 0.6;  // of the primary peduncle, after clean-up
  double camera_clearance = 0.08;            // leaves closer to the lens are removed
};

struct TrussInfo {  // camera frame
  bool ripe = false, primary = false, target = false;
  PeduncleKind kind = PeduncleKind::Vertical;
  double length = 0, radius = 0, max_radius = 0;
  std::vector<Eigen::Vector3d> centerline, tube_axis;
  int visible_peduncle_points = 0;
};

struct GeneratedScene {
  Cloud cloud;     // organized width x height, NaN without depth, labels filled
  GroundTruth gt;  // camera frame
  Intrinsics intrinsics;
  Eigen::Vector3f up{0, -1, 0};
  double camera_distance = 0, roll_deg = 0, pitch_deg = 0;
  std::vector<TrussInfo> trusses;
  int attempts = 1;  // scene builds until the primary target was visible
  double build_ms = 0, render_ms = 0;
};

GeneratedScene generateScene(const ScenePlan& plan, const GeneratorParams& params = {});

// Writes the capture (plan.format) and `<name>.gt.json` into `out_dir`;
// returns the paths written.
std::vector<std::string> writeScene(const GeneratedScene& scene, const ScenePlan& plan, const std::string& out_dir);

}  // namespace cutpoint::synth
