// Shared between the loader files; not part of the public API.
#pragma once
#include <string>

#include "cloud.h"

namespace cutpoint::detail {
// Throws if a loaded cloud has infinite coordinates or no finite point.
void checkLoadedCloud(const Cloud& cloud, const std::string& file);
// Largest point count a header may claim (a 16k x 16k organized cloud).
constexpr unsigned long long kMaxPoints = 16384ULL * 16384ULL;
}  // namespace cutpoint::detail
