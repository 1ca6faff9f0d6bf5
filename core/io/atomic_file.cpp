#include "cutpoint/io/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cutpoint/io/errors.h"

namespace cutpoint {
namespace fs = std::filesystem;

namespace {

// Symbolic links are followed, so a write through `latest.json -> run3.json`
// updates run3.json and keeps the link; the link limit matches the kernel's.
constexpr int kMaxSymlinkHops = 40;

// Where a write to `path` lands: `path` with every symlink followed. Throws
// when something other than a regular file sits there (a FIFO whose reader
// would hang, a device node, a folder): a result must never replace those.
fs::path resolveWriteTarget(const std::string& path) {
  fs::path target(path);
  for (int hops = 0;; ++hops) {
    struct stat st;
    if (::lstat(target.c_str(), &st) != 0) {
      if (errno == ENOENT) return target;  // a new file (or a dangling link's target)
      throw InputError(path, std::string("cannot write here: ") + std::strerror(errno));
    }
    if (S_ISLNK(st.st_mode)) {
      if (hops >= kMaxSymlinkHops) throw InputError(path, "too many levels of symbolic links");
      std::error_code ec;
      const fs::path link = fs::read_symlink(target, ec);
      if (ec) throw InputError(path, "cannot read the symbolic link: " + ec.message());
      target = link.is_absolute() ? link : target.parent_path() / link;
      continue;
    }
    if (S_ISREG(st.st_mode)) return target;
    const char* what = S_ISDIR(st.st_mode)    ? "a folder"
                       : S_ISFIFO(st.st_mode) ? "a FIFO"
                       : S_ISCHR(st.st_mode)  ? "a character device"
                       : S_ISBLK(st.st_mode)  ? "a block device"
                       : S_ISSOCK(st.st_mode) ? "a socket"
                                              : "not a regular file";
    throw InputError(path, std::string("is ") + what + ", not a regular file; refusing to replace it");
  }
}

}  // namespace

void checkWritableTarget(const std::string& path) { resolveWriteTarget(path); }

void writeFileAtomic(const std::string& path, const std::string& contents) {
  const fs::path target = resolveWriteTarget(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::string tmpl = (dir / ("." + target.filename().string() + ".tmp.XXXXXX")).string();
  const int fd = ::mkstemp(tmpl.data());
  if (fd < 0) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw InputError(path, "its folder " + dir.string() + " does not exist");
    throw InputError(path, std::string("cannot create a file in ") + dir.string() + ": " + std::strerror(errno));
  }
  auto fail = [&](const char* what) {
    const std::string why = std::string(what) + ": " + std::strerror(errno);
    ::close(fd);
    ::unlink(tmpl.c_str());
    throw InputError(path, why);
  };
  std::size_t written = 0;
  while (written < contents.size()) {
    const ssize_t n = ::write(fd, contents.data() + written, contents.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("write failed");
    }
    written += static_cast<std::size_t>(n);
  }
  if (::fchmod(fd, 0644) != 0) fail("chmod failed");
  if (::fsync(fd) != 0) fail("fsync failed");
  if (::close(fd) != 0) {
    ::unlink(tmpl.c_str());
    throw InputError(path, std::string("close failed: ") + std::strerror(errno));
  }
  if (::rename(tmpl.c_str(), target.c_str()) != 0) {
    const std::string why = std::string("rename failed: ") + std::strerror(errno);
    ::unlink(tmpl.c_str());
    throw InputError(path, why);
  }
  // Persist the rename itself.
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

std::string readFileText(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path, "no such file");
  if (fs::is_directory(path, ec)) throw InputError(path, "is a folder, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace cutpoint
