// Locating the shipped default files (statistics, SVM model, fonts).
#pragma once
#include <string>

namespace cutpoint {

// The assets folder: $CUTPOINT_ASSETS if set, else the source tree's assets/
// recorded at build time.
std::string assetsDir();
// `name` as given if it is absolute or exists from the working directory,
// else assetsDir()/name.
std::string resolveAsset(const std::string& name);

}  // namespace cutpoint
