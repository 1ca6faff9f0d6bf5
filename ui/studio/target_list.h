// The Targets list's order, GUI-free: which targets show (accepted,
// rejected or all) and in which order (by D, by id, by distance from the
// sensor). Sorted by D or by distance, accepted targets come first, so on a
// field frame with dozens of rejected clusters the few cuts are at the top.
#pragma once
#include <vector>

namespace cutpoint {
struct Trace;
}

namespace cutpoint::studio {

enum class TargetFilter { Accepted, Rejected, All };
enum class TargetSort { ByD, ById, ByDistance };

const char* targetFilterName(TargetFilter filter);  // "accepted", "rejected", "all"
const char* targetSortName(TargetSort sort);        // "by D", "by id", "by distance"

// Target indices to list. By D: lowest Mahalanobis distance first (rejected
// targets, which have none, by id after them); by distance: nearest the
// sensor first (the cutting point, or the fruit top when rejected).
std::vector<int> orderTargets(const Trace& trace, TargetFilter filter, TargetSort sort);

}  // namespace cutpoint::studio
