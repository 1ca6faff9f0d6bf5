// PLY in both encodings (ascii, binary_little_endian).
#include "cutpoint/io/cloud_io.h"
#include "fuzz_cloud_checks.h"
#include "fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cutpoint;
  const std::string file = fuzz::writeInputFile(data, size, ".ply");
  Cloud cloud;
  if (fuzz::loadsOrNamesTheFile(file, [&] { cloud = loadPly(file); })) fuzz::checkLoadedCloud(cloud, file);
  return 0;
}
