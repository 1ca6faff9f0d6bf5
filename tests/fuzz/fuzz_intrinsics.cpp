// The intrinsics JSON of an RGB-D pair (`width height fx fy cx cy
// depth_scale`). What loads must be usable for reprojection.
#include <cmath>

#include "cutpoint/io/cloud_io.h"
#include "fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cutpoint;
  const std::string file = fuzz::writeInputFile(data, size, ".intrinsics.json");
  Intrinsics k;
  if (fuzz::loadsOrNamesTheFile(file, [&] { k = loadIntrinsics(file); })) {
    if (k.width <= 0 || k.height <= 0) fuzz::contractBroken("intrinsics loaded with a non-positive size");
    for (const double v : {k.fx, k.fy, k.cx, k.cy, k.depth_scale})
      if (!std::isfinite(v)) fuzz::contractBroken("intrinsics loaded with a non-finite value");
    if (k.fx <= 0 || k.fy <= 0 || k.depth_scale <= 0)
      fuzz::contractBroken("intrinsics loaded with fx, fy or depth_scale <= 0");
  }
  return 0;
}
