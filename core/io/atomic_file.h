// Writes that never leave a half-written file: temp file in the same folder,
// fsync, rename over the target, fsync the folder. Throws InputError on any
// failure, leaving the old file (if any) untouched. Symbolic links are
// followed (the file they point at is replaced, the link stays); anything
// but a regular file at the path (FIFO, device, folder) is refused.
#pragma once
#include <string>

namespace cutpoint {

void writeFileAtomic(const std::string& path, const std::string& contents);
// Throws the InputError writeFileAtomic would for what sits at `path` (not a
// regular file), without writing: for checks before a long run.
void checkWritableTarget(const std::string& path);
std::string readFileText(const std::string& path);  // throws InputError

}  // namespace cutpoint
