// The labels JSON the studio writes. Labels that load must survive what the
// studio and `fit-stats` do next: saving them again gives the same labels,
// and deriving ground truth either works or says why.
#include "cutpoint/labels/annotation.h"
#include "fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cutpoint;
  const std::string file = fuzz::writeInputFile(data, size, ".labels.json");
  CaptureLabels labels;
  if (!fuzz::loadsOrNamesTheFile(file, [&] { labels = loadLabels(file); })) return 0;
  const std::string text = labelsToJsonText(labels);
  CaptureLabels again;
  try {
    again = labelsFromJsonText(text, "resaved");
  } catch (const std::exception& e) {
    fuzz::contractBroken(std::string("labels that loaded do not load after saving: ") + e.what());
  }
  if (again != labels) fuzz::contractBroken("labels changed on a save and reload");
  fuzz::loadsOrNamesTheFile(file, [&] { groundTruthFromLabels(labels, file); });
  return 0;
}
