// Writes that never leave a half-written file: temp file in the same folder,
// fsync, rename over the target, fsync the folder. Throws InputError on any
// failure, leaving the old file (if any) untouched.
#pragma once
#include <string>

namespace cutpoint {

void writeFileAtomic(const std::string& path, const std::string& contents);
std::string readFileText(const std::string& path);  // throws InputError

}  // namespace cutpoint
