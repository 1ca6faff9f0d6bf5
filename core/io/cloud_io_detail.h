// Shared between the loader files; not part of the public API.
#pragma once
#include <cmath>
#include <limits>
#include <string>

#include "cutpoint/io/cloud.h"

namespace cutpoint::detail {
// Throws if a loaded cloud has infinite coordinates or no finite point.
void checkLoadedCloud(const Cloud& cloud, const std::string& file);
// A double coordinate as float: beyond float range it becomes +-inf (which
// checkLoadedCloud rejects) instead of the undefined behaviour of a cast.
inline float toFloat(double v) {
  constexpr float inf = std::numeric_limits<float>::infinity();
  if (std::abs(v) > std::numeric_limits<float>::max()) return v > 0 ? inf : -inf;
  return static_cast<float>(v);  // NaN stays NaN
}
// Largest point count a header may claim (a 16k x 16k organized cloud).
constexpr unsigned long long kMaxPoints = 16384ULL * 16384ULL;
}  // namespace cutpoint::detail
