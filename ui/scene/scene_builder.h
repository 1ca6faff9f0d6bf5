// Trace -> Scene for every stage of the step bar. The studio and `cutpoint
// render` both call buildScene, so a studio view and a rendered figure of the
// same stage, options and camera are the same picture (one code path).
//
// Structure names by layer (stable; the studio toggles them by name or layer):
//   raw       "raw"          Points, the cloud's own colours (pick: Point)
//   svm       "svm"          Points coloured by their sparse voxel's SVM label
//                            (or Cubes of sparse voxels with svm_as_voxels;
//                            pick: Point / SparseVoxel); tomato red, others grey
//   sparse    "sparse"       translucent Cubes of all sparse voxels, mean colour
//   clusters  "clusters"     Cubes of the clusters' sparse voxels, one colour each
//             "fruit_tops"   Markers at each cluster's fruit top
//   expanded  "expanded"     Cubes of dense expanded voxels: cluster-own in the
//                            cluster colour, grown ones in a lighter shade (pick: DenseVoxel)
//             "fitted_stems" Lines: each target's fitted stem (cut_search "trace"),
//                            the axis over its inliers and the two outlines
//   slices    "slices"       Cubes of the expanded voxels coloured by slice index
//                            for the shown direction (pick: DenseVoxel + direction)
//             "slice_planes" translucent square Discs, every k-th slicing plane
//             "search_axis"  Lines: the search direction from the fruit top
//   dag       "dag_voxels"   faint Cubes of the graph's voxels (dag_voxel_opacity)
//             "dag_nodes"    Spheres at node centres, by role (palette::role) or by D (pick: Node)
//             "dag_edges"    Lines, one per edge
//   paths     "paths"        Lines: the enumerated longest paths (pick: Path)
//             "kept_path"    Lines: the path the choice was made on, highlighted
//             "kept_nodes"   Spheres on the kept path (pick: Node)
//   cut       "cut_planes"   translucent Discs: the scissors' plane at the cutting
//                            point, normal = search axis (pick: CuttingPoint)
//             "cut_plane_outlines" Lines: the plane's rim
//             "cut_rings"    Lines: a ring around the peduncle in the plane,
//                            sized to its width (pick: CuttingPoint)
//             "cut_markers"  small Markers at the cutting points (pick: CuttingPoint)
//             "target_labels" Text "T<i> D=.." / "T<i> rejected", placed so
//                            they do not overlap (Structure::place_labels)
//   (any)     "selection"    Markers/Cubes highlighting SceneOptions::selected
//   overlay   "gt_centerlines", "gt_cuts", "gt_stems" (addGroundTruth)
#pragma once
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "cutpoint/scene/scene.h"

namespace cutpoint {
struct Trace;
struct GroundTruth;
class ColorModel;
}  // namespace cutpoint

namespace cutpoint::scene {

struct LayerStyle {
  bool visible = true;
  float opacity = 1.f;
};

enum class DagColoring { Role, Mahalanobis };

struct SceneOptions {
  SceneOptions();

  // The raw cloud drawn under every stage other than Raw (toggle + opacity
  // per stage; at Raw the cloud is the stage's own layer).
  bool raw_under = true;
  std::array<float, kStageCount> raw_under_opacity{};  // set by the constructor
  // Each stage's own layer.
  std::array<LayerStyle, kStageCount> layers{};
  // Extra layers drawn together with the current stage's (e.g. Expanded under Dag).
  std::vector<Stage> overlays;

  int target = -1;     // -1: every target; else only this index into Trace::targets
  int direction = -1;  // -1: each target's chosen direction (else the first with paths)
  DagColoring dag_coloring = DagColoring::Role;
  bool svm_as_voxels = false;          // svm stage: cubes of sparse voxels instead of points
  float point_size = 2.f;              // pixels
  float voxel_scale = 0.92f;           // cubes a bit smaller than their voxel so edges show
  float dag_voxel_opacity = 0.15f;     // 0 hides "dag_voxels"
  int max_slice_planes = 8;            // "slice_planes": at most this many planes per target
  int max_paths_drawn = 300;           // "paths": enumerated paths drawn per direction
  float cut_disc_radius = 0.010f;      // metres: the scissors' plane (at least; see cut_plane_scale)
  float cut_plane_scale = 3.f;         // the plane's radius is at least this many peduncle radii
  float cut_ring_scale = 1.8f;         // "cut_rings": ring radius around the peduncle, in peduncle radii
  float min_cut_ring_radius = 0.006f;  // metres, for a peduncle too thin to see a ring around
  float cut_marker_size = 6.f;         // pixels: the dot at the cutting point (small, so the peduncle shows)
  float marker_size = 14.f;            // pixels
  float dag_node_scale = 1.f;          // "dag_nodes": sphere diameter in dense voxels (or slice thicknesses)
  bool legend = true;                  // Scene::legend for the shown layers' colour codes
  bool target_labels = true;           // "target_labels" at the cut stage
  int max_rejected_labels = 4;         // more rejected targets than this: only accepted ones are labelled
  std::optional<PickId> selected;      // highlighted as "selection"
  Color background{1.f, 1.f, 1.f};
  bool caption = true;  // Scene::caption = the stage title
};

// Which direction a stage shows for `target` under `options` (-1 if none).
int shownDirection(const Trace& trace, int target, const SceneOptions& options);

Scene buildScene(const Trace& trace, Stage stage, const SceneOptions& options = {});
// Appends one stage's own structures (what buildScene adds for that stage).
void appendLayer(Scene& scene, const Trace& trace, Stage stage, const SceneOptions& options);
// The studio's highlight of a picked element (replaces "selection").
void appendSelection(Scene& scene, const Trace& trace, const PickId& selected, const SceneOptions& options);
// Ground-truth centrelines, cutting points and stem axes (layer Cut).
void addGroundTruth(Scene& scene, const GroundTruth& gt);
// The colour key of one stage's layer (what appendLayer adds to Scene::legend).
std::vector<LegendEntry> stageLegend(const Trace& trace, Stage stage, const SceneOptions& options);
// Appends entries not in the legend yet (same label).
void mergeLegend(Scene& scene, const std::vector<LegendEntry>& entries);

// Paper Fig. 5: the sparse voxels' mean colours in the RGB cube (x = R,
// y = G, z = B, 0..1), tomato vs other; with a model, the SVM decision
// boundary sampled with ColorModel::predictExact on a grid.
struct ScatterOptions {
  int boundary_grid = 32;     // samples per RGB axis; 0 = no boundary
  int max_samples = 20000;    // voxels drawn (evenly subsampled above this)
  bool color_by_rgb = false;  // points in their own colour instead of by label
  float point_size = 4.f;
  Color background{1.f, 1.f, 1.f};
};
Scene buildSvmScatterScene(const Trace& trace, const ColorModel* model, const ScatterOptions& options = {});

// Palette shared with the studio's panels so colours match.
namespace palette {
Color cluster(int index);      // qualitative, cycles
Color slice(int slice_index);  // cycles so neighbouring slices differ
Color tomato();                // SVM label 1
Color notTomato();
Color role(int node_role);  // NodeRole: Other grey / Peduncle green / Stem brown / Fruit red / Calyx violet
Color mahalanobis(double d, double max_d);  // blue (0) .. red (>= max_d)
Color grown(const Color& cluster_color);
Color keptPath();
Color path();
Color edge();
Color cutPlane();
Color cutPlaneOutline();
Color cutMarker();
Color selection();
Color groundTruth();
Color contrast(const Color& background);  // black on light, white on dark
}  // namespace palette

}  // namespace cutpoint::scene
