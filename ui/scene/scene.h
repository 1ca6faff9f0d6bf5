// The scene model, Polyscope style: a Scene holds named structures (point
// sets, cube sets, sphere glyphs, polylines, discs, screen-space markers,
// text labels), each with per-element quantities (colour, size, pick id).
// No VTK types here: the builder (scene_builder.h) fills it from a Trace and
// the VTK backend (vtk_scene.h) draws it; tests inspect it directly.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "cutpoint/scene/stage.h"

namespace cutpoint::scene {

struct Color {
  float r = 1.f, g = 1.f, b = 1.f;  // 0..1
  bool operator==(const Color& o) const { return r == o.r && g == o.g && b == o.b; }
  bool operator!=(const Color& o) const { return !(*this == o); }
};
inline Color rgb8(int r, int g, int b) {
  return {static_cast<float>(r) / 255.f, static_cast<float>(g) / 255.f, static_cast<float>(b) / 255.f};
}

// What a drawn element stands for in the Trace.
enum class PickKind : std::uint8_t {
  None = 0,
  Point,         // index = cloud point index
  SparseVoxel,   // index = Trace::sparse voxel id
  DenseVoxel,    // index = Trace::dense voxel id; target (and direction at the slices stage)
  Node,          // index = node id in targets[target].directions[direction].graph
  Path,          // index = path index in that direction's PathSet
  CuttingPoint,  // target = target index (its chosen direction in `direction`)
  GroundTruth,   // index = ground-truth target id
};
const char* pickKindName(PickKind kind);

struct PickId {
  PickKind kind = PickKind::None;
  int index = -1;
  int target = -1;     // index into Trace::targets
  int direction = -1;  // index into TargetTrace::directions
  bool valid() const { return kind != PickKind::None; }
  bool operator==(const PickId& o) const {
    return kind == o.kind && index == o.index && target == o.target && direction == o.direction;
  }
  bool operator!=(const PickId& o) const { return !(*this == o); }
};

enum class StructureKind : std::uint8_t {
  Points,   // one vertex per element; size = point size in pixels
  Cubes,    // axis-aligned cubes centred on positions; size = edge length in metres
  Spheres,  // sphere glyphs; size = diameter in metres
  Lines,    // polylines through `positions`; one element per polyline; size = width in pixels
  Discs,    // flat regular polygons; normals[i] = plane normal; size = radius in metres
  Markers,  // screen-space round markers drawn on top of everything; size = diameter in pixels
  Text,     // texts[i] anchored at positions[i], on top; size = font size in pixels
};
const char* structureKindName(StructureKind kind);

struct Structure {
  std::string name;          // unique within the scene ("raw", "clusters", "dag_nodes", ...)
  Stage layer = Stage::Raw;  // the step-bar layer it belongs to (for toggles)
  StructureKind kind = StructureKind::Points;

  std::vector<Eigen::Vector3f> positions;   // element centres, or line vertices
  std::vector<std::vector<int>> polylines;  // Lines only: indices into positions
  std::vector<Eigen::Vector3f> normals;     // Discs only: one per element
  std::vector<std::string> texts;           // Text only: one per element

  // Per-element quantities; an empty vector means "use the uniform value".
  std::vector<Color> colors;
  std::vector<float> sizes;
  std::vector<PickId> picks;
  Color color;
  float size = 1.f;

  float opacity = 1.f;
  bool visible = true;
  bool pickable = true;
  int pick_priority = 0;  // higher wins when elements of several structures are under the cursor
  int disc_sides = 48;    // Discs: polygon resolution (4 = square planes)
  // Text: each label is moved beside its anchor so that no two labels overlap
  // on screen, with a leader line where it had to move (label_placement.h).
  bool place_labels = false;
  // Lines: drawn over all geometry (like markers), for outlines that must
  // show even where the cloud is in front.
  bool on_top = false;

  int elementCount() const;
  Color colorOf(int element) const { return colors.empty() ? color : colors[element]; }
  float sizeOf(int element) const { return sizes.empty() ? size : sizes[element]; }
  PickId pickOf(int element) const { return picks.empty() ? PickId{} : picks[element]; }
  // Anchor of an element: its position, or the middle vertex of a polyline.
  Eigen::Vector3f anchorOf(int element) const;
};

struct Bounds {
  Eigen::Vector3f min = Eigen::Vector3f::Constant(1e30f);
  Eigen::Vector3f max = Eigen::Vector3f::Constant(-1e30f);
  bool valid() const { return (min.array() <= max.array()).all(); }
  void extend(const Eigen::Vector3f& p);
  void extend(const Bounds& b);
  Eigen::Vector3f center() const { return (min + max) * 0.5f; }
  float radius() const { return valid() ? (max - min).norm() * 0.5f : 0.f; }
};

// One row of a scene's colour key: a swatch and what the colour means.
enum class LegendSwatch : std::uint8_t { Box, Dot, Ring, Line };
struct LegendEntry {
  std::string label;
  Color color;
  LegendSwatch swatch = LegendSwatch::Box;
};

struct Scene {
  std::vector<Structure> structures;
  std::string caption;              // drawn at the top left of the image; empty = none
  std::vector<LegendEntry> legend;  // drawn in a box at the bottom left; empty = none
  Color background{1.f, 1.f, 1.f};
  Eigen::Vector3f up{0.f, -1.f, 0.f};  // the capture's up, for camera presets
  std::vector<Bounds> target_bounds;   // per Trace target, for the `target N` camera
  int preferred_target = -1;           // `target` with no N: the first accepted one (else 0)
  // Front camera fits this many of the raw points (a quantile) so a few flying
  // pixels do not shrink the view; 1 = all.
  float front_fit_quantile = 0.995f;
  // Scenes not seen from the sensor (the RGB scatter) make the front preset
  // look along this direction (view-up = `up`) instead of from the origin.
  std::optional<Eigen::Vector3f> front_direction;
  bool lighting = true;  // false: flat colours (tests compare exact pixels)

  Structure& add(Structure structure);  // replaces a structure of the same name
  Structure* find(const std::string& name);
  const Structure* find(const std::string& name) const;
  // Bounds of the visible structures (Text excluded).
  Bounds bounds() const;
};

}  // namespace cutpoint::scene
