// What every cloud a loader returns must satisfy, whatever the file held:
// the detector indexes colours and labels by point and trusts the layout.
#pragma once
#include <string>

#include "cutpoint/io/cloud.h"
#include "fuzz_target.h"

namespace cutpoint::fuzz {

inline void checkLoadedCloud(const Cloud& cloud, const std::string& file) {
  if (cloud.points.empty()) contractBroken(file + ": a loader returned an empty cloud");
  if (cloud.colors.size() != cloud.points.size()) contractBroken(file + ": colours and points differ in count");
  if (!cloud.labels.empty() && cloud.labels.size() != cloud.points.size())
    contractBroken(file + ": labels and points differ in count");
  if (cloud.width < 0 || cloud.height < 0) contractBroken(file + ": negative width or height");
  if (cloud.height > 1 &&
      static_cast<std::size_t>(cloud.width) * static_cast<std::size_t>(cloud.height) != cloud.points.size())
    contractBroken(file + ": organized layout does not match the point count");
}

}  // namespace cutpoint::fuzz
