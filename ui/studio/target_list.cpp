#include "cutpoint/studio/target_list.h"

#include <algorithm>
#include <tuple>

#include "cutpoint/pipeline/trace.h"

namespace cutpoint::studio {

const char* targetFilterName(TargetFilter filter) {
  switch (filter) {
    case TargetFilter::Accepted:
      return "accepted";
    case TargetFilter::Rejected:
      return "rejected";
    case TargetFilter::All:
      break;
  }
  return "all";
}

const char* targetSortName(TargetSort sort) {
  switch (sort) {
    case TargetSort::ByD:
      return "by D";
    case TargetSort::ById:
      return "by id";
    case TargetSort::ByDistance:
      break;
  }
  return "by distance";
}

std::vector<int> orderTargets(const Trace& trace, TargetFilter filter, TargetSort sort) {
  std::vector<int> out;
  for (int t = 0; t < static_cast<int>(trace.targets.size()); ++t) {
    const bool accepted = trace.targets[t].accepted;
    if ((filter == TargetFilter::Accepted && !accepted) || (filter == TargetFilter::Rejected && accepted)) continue;
    out.push_back(t);
  }
  const auto distance = [&](int t) {
    const TargetTrace& target = trace.targets[t];
    return static_cast<double>((target.accepted ? target.cutting_point : target.fruit_top).norm());
  };
  const auto key = [&](int t) {
    const TargetTrace& target = trace.targets[t];
    const int group = sort == TargetSort::ById || target.accepted ? 0 : 1;  // by id: the plain numbering
    double value = 0;
    if (sort == TargetSort::ByD)
      value = target.accepted ? target.mahalanobis : 0.0;  // rejected: by id within their group
    else if (sort == TargetSort::ByDistance)
      value = distance(t);
    return std::make_tuple(group, value, t);
  };
  std::sort(out.begin(), out.end(), [&](int a, int b) { return key(a) < key(b); });
  return out;
}

}  // namespace cutpoint::studio
