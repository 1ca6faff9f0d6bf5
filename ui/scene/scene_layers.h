// Internal: one function per step-bar layer, each returning the structures
// that layer draws (names documented in scene_builder.h).
#pragma once
#include <vector>

#include "cutpoint/scene/scene_builder.h"

namespace cutpoint {
struct Trace;
}

namespace cutpoint::scene::layers {

// An empty structure of `kind` with a uniform size and pick priority.
inline Structure makeStructure(const char* name, StructureKind kind, float size, int priority) {
  Structure s;
  s.name = name;
  s.kind = kind;
  s.size = size;
  s.pick_priority = priority;
  return s;
}

// Targets the options show: all, or the one selected.
std::vector<int> shownTargets(const Trace& trace, const SceneOptions& options);

Structure rawCloud(const Trace& trace, const SceneOptions& options);
std::vector<Structure> svm(const Trace& trace, const SceneOptions& options);
std::vector<Structure> sparse(const Trace& trace, const SceneOptions& options);
std::vector<Structure> clusters(const Trace& trace, const SceneOptions& options);
std::vector<Structure> expanded(const Trace& trace, const SceneOptions& options);  // + fittedStems
// Lines of each shown target's fitted stem (cut_search "trace"): its axis and
// the outlines a radius to either side; empty where no stem was found.
Structure fittedStems(const Trace& trace, const SceneOptions& options);
std::vector<Structure> slices(const Trace& trace, const SceneOptions& options);
std::vector<Structure> dag(const Trace& trace, const SceneOptions& options);
std::vector<Structure> paths(const Trace& trace, const SceneOptions& options);
std::vector<Structure> cut(const Trace& trace, const SceneOptions& options);

}  // namespace cutpoint::scene::layers
