// PCD in all three encodings (ascii, binary, binary_compressed): the seed
// corpus holds each; the fuzzer mutates headers and data alike.
#include "cutpoint/io/cloud_io.h"
#include "fuzz_cloud_checks.h"
#include "fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cutpoint;
  const std::string file = fuzz::writeInputFile(data, size, ".pcd");
  Cloud cloud;
  if (fuzz::loadsOrNamesTheFile(file, [&] { cloud = loadPcd(file); })) fuzz::checkLoadedCloud(cloud, file);
  return 0;
}
