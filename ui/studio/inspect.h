// What the inspector panel says about a picked element, read from the Trace
// (never recomputed): its data and why it was or was not chosen. Plain
// strings, so tests check the explanations without a window.
#pragma once
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "cutpoint/pipeline/trace.h"
#include "cutpoint/scene/scene.h"

namespace cutpoint::studio {

struct InfoRow {
  std::string label, value;
};

struct SelectionInfo {
  std::string title;  // "Node 12 (target 0, vertical)"
  std::vector<InfoRow> rows;
  std::vector<std::string> why;  // sentences, most important first
  std::optional<Eigen::Vector3f> position;
  std::optional<Rgb> color;
};

SelectionInfo describeSelection(const Trace& trace, const scene::PickId& id);

// Where an element is in the world (node centre, cutting point, voxel
// centre, point), for framing and for clicking it in tests and scripts.
std::optional<Eigen::Vector3f> pickPosition(const Trace& trace, const scene::PickId& id);

// The node's position on its direction's kept path, or -1.
int positionOnKeptPath(const DirectionTrace& direction, int node);

// One line per target for the targets list: "T0 accepted vertical D=0.83 ...".
std::string targetSummary(const Trace& trace, int target);

}  // namespace cutpoint::studio
