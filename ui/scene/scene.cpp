#include "cutpoint/scene/scene.h"

#include <algorithm>

namespace cutpoint::scene {

const char* pickKindName(PickKind kind) {
  switch (kind) {
    case PickKind::None:
      return "none";
    case PickKind::Point:
      return "point";
    case PickKind::SparseVoxel:
      return "sparse voxel";
    case PickKind::DenseVoxel:
      return "dense voxel";
    case PickKind::Node:
      return "node";
    case PickKind::Path:
      return "path";
    case PickKind::CuttingPoint:
      return "cutting point";
    case PickKind::GroundTruth:
      return "ground truth";
  }
  return "?";
}

const char* structureKindName(StructureKind kind) {
  switch (kind) {
    case StructureKind::Points:
      return "points";
    case StructureKind::Cubes:
      return "cubes";
    case StructureKind::Spheres:
      return "spheres";
    case StructureKind::Lines:
      return "lines";
    case StructureKind::Discs:
      return "discs";
    case StructureKind::Markers:
      return "markers";
    case StructureKind::Text:
      return "text";
  }
  return "?";
}

int Structure::elementCount() const {
  if (kind == StructureKind::Lines) return static_cast<int>(polylines.size());
  return static_cast<int>(positions.size());
}

Eigen::Vector3f Structure::anchorOf(int element) const {
  if (kind == StructureKind::Lines) {
    const auto& line = polylines[element];
    return line.empty() ? Eigen::Vector3f::Zero() : positions[line[line.size() / 2]];
  }
  return positions[element];
}

void Bounds::extend(const Eigen::Vector3f& p) {
  if (!p.allFinite()) return;
  min = min.cwiseMin(p);
  max = max.cwiseMax(p);
}

void Bounds::extend(const Bounds& b) {
  if (!b.valid()) return;
  extend(b.min);
  extend(b.max);
}

Structure& Scene::add(Structure structure) {
  if (Structure* existing = find(structure.name)) {
    *existing = std::move(structure);
    return *existing;
  }
  structures.push_back(std::move(structure));
  return structures.back();
}

Structure* Scene::find(const std::string& name) {
  auto it = std::find_if(structures.begin(), structures.end(), [&](const Structure& s) { return s.name == name; });
  return it == structures.end() ? nullptr : &*it;
}

const Structure* Scene::find(const std::string& name) const { return const_cast<Scene*>(this)->find(name); }

Bounds Scene::bounds() const {
  Bounds b;
  for (const Structure& s : structures) {
    if (!s.visible || s.kind == StructureKind::Text) continue;
    for (const auto& p : s.positions) b.extend(p);
  }
  return b;
}

}  // namespace cutpoint::scene
