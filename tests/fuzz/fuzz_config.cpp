// The detector config JSON. A config that loads must be valid and must come
// back unchanged through saving and loading.
#include "cutpoint/pipeline/config.h"
#include "fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cutpoint;
  const std::string file = fuzz::writeInputFile(data, size, ".config.json");
  DetectorConfig config;
  if (!fuzz::loadsOrNamesTheFile(file, [&] { config = loadConfig(file); })) return 0;
  try {
    validateConfig(config, "loaded");
    const std::string text = configToJsonText(config);
    if (configToJsonText(configFromJsonText(text, "resaved")) != text)
      fuzz::contractBroken("config changed on a save and reload");
  } catch (const std::exception& e) {
    fuzz::contractBroken(std::string("a config that loaded is not valid or does not reload: ") + e.what());
  }
  return 0;
}
