// "Start a label from a detection": a labelled target prefilled
// from what the detector found, for a person to accept or correct.
#pragma once
#include <optional>

#include "cutpoint/labels/annotation.h"
#include "cutpoint/pipeline/trace.h"

namespace cutpoint {

// For an accepted target: the fruit top; a centreline through the fruit top,
// the centres of the chosen path's peduncle nodes and its first stem node;
// one width measurement across the chosen node (its centre +- width/2 along
// the slicing plane's width axis); the cutting point; note "from detection".
// Points are not snapped (index -1). nullopt for a rejected target.
std::optional<LabelledTarget> labelFromDetection(const TargetTrace& target);

}  // namespace cutpoint
