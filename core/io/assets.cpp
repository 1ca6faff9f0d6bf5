#include "cutpoint/io/assets.h"

#include <cstdlib>
#include <filesystem>

namespace cutpoint {
namespace fs = std::filesystem;

std::string assetsDir() {
  if (const char* env = std::getenv("CUTPOINT_ASSETS"); env && *env) return env;
  return CUTPOINT_ASSETS_DIR;
}

std::string resolveAsset(const std::string& name) {
  std::error_code ec;
  const fs::path p(name);
  if (p.is_absolute() || fs::exists(p, ec)) return name;
  return (fs::path(assetsDir()) / p).string();
}

}  // namespace cutpoint
