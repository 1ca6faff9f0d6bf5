#include "cli_common.h"

#include <fcntl.h>
#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <opencv2/core/utils/logger.hpp>
#include <streambuf>
#include <thread>

#include "cutpoint/io/atomic_file.h"
#include "cutpoint/io/errors.h"

#if defined(__SANITIZE_ADDRESS__)
#define CUTPOINT_KEEP_STDERR 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define CUTPOINT_KEEP_STDERR 1
#endif
#endif

namespace cutpoint::app {
namespace fs = std::filesystem;

namespace {

int g_user_stderr = STDERR_FILENO;

// std::cerr's buffer once fd 2 is quieted: unbuffered writes to the saved
// descriptor, one lock per write so threads never interleave within one.
class FdStreambuf : public std::streambuf {
 public:
  explicit FdStreambuf(int fd) : fd_(fd) {}

 protected:
  int_type overflow(int_type c) override {
    if (traits_type::eq_int_type(c, traits_type::eof())) return traits_type::not_eof(c);
    const char ch = traits_type::to_char_type(c);
    return xsputn(&ch, 1) == 1 ? c : traits_type::eof();
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    std::lock_guard<std::mutex> lock(mutex_);
    std::streamsize done = 0;
    while (done < n) {
      const ssize_t w = ::write(fd_, s + done, static_cast<std::size_t>(n - done));
      if (w < 0) {
        if (errno == EINTR) continue;
        return done;
      }
      done += w;
    }
    return done;
  }

 private:
  int fd_;
  std::mutex mutex_;
};

}  // namespace

void useHugePageHeap() {
  // glibc takes buffers below M_MMAP_THRESHOLD (at most 32 MiB) from the
  // heap; the heap is grown here by a few such blocks, advised as huge pages
  // and freed again: address space only, backed when first touched.
  constexpr std::size_t kBlock = std::size_t(30) << 20;
  constexpr int kBlocks = 4;
  constexpr std::uintptr_t kHugePage = std::uintptr_t(2) << 20;
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);  // freed buffers stay mapped
  void* blocks[kBlocks] = {};
  for (void*& block : blocks) block = std::malloc(kBlock);
  std::uintptr_t begin = UINTPTR_MAX, end = 0;
  for (void* block : blocks)
    if (block) {
      begin = std::min(begin, reinterpret_cast<std::uintptr_t>(block));
      end = std::max(end, reinterpret_cast<std::uintptr_t>(block) + kBlock);
    }
  begin = (begin + kHugePage - 1) & ~(kHugePage - 1);
  end &= ~(kHugePage - 1);
  // Advice only: a kernel without transparent huge pages refuses it, harmlessly.
  if (end > begin && end - begin <= kBlocks * kBlock)
    madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
  for (void* block : blocks) std::free(block);
}

void quietForeignLibraries(bool verbose) {
  if (verbose) return;
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
#ifndef CUTPOINT_KEEP_STDERR
  const int saved = ::fcntl(STDERR_FILENO, F_DUPFD_CLOEXEC, 3);
  const int null = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
  if (saved < 0 || null < 0) {
    if (saved >= 0) ::close(saved);
    if (null >= 0) ::close(null);
    return;  // keep everything on stderr rather than lose our own messages
  }
  std::cerr.flush();
  std::fflush(stderr);
  ::dup2(null, STDERR_FILENO);
  ::close(null);
  g_user_stderr = saved;
  // Never freed: std::cerr is flushed during exit, after statics are gone.
  std::cerr.rdbuf(new FdStreambuf(saved));
#endif
}

int userStderrFd() { return g_user_stderr; }

Eigen::Vector3f parseVector3(const std::string& text, const std::string& option) {
  const std::string expected = "expected three numbers X,Y,Z, got '" + text + "'";
  Eigen::Vector3f v;
  std::size_t start = 0;
  for (int i = 0; i < 3; ++i) {
    const std::size_t comma = text.find(',', start);
    if ((i < 2) != (comma != std::string::npos)) throw InputError(option, expected);
    std::string item = text.substr(start, i < 2 ? comma - start : std::string::npos);
    const auto first = item.find_first_not_of(" \t"), last = item.find_last_not_of(" \t");
    item = first == std::string::npos ? "" : item.substr(first, last - first + 1);
    if (!item.empty() && item[0] == '+') item.erase(0, 1);
    float value = 0;
    const auto [ptr, ec] = std::from_chars(item.data(), item.data() + item.size(), value);
    if (item.empty() || ptr != item.data() + item.size() || (ec != std::errc() && ec != std::errc::result_out_of_range))
      throw InputError(option, "'" + item + "' is not a number (" + expected + ")");
    if (ec == std::errc::result_out_of_range)
      throw InputError(option, "'" + item + "' is out of range for a float (" + expected + ")");
    if (!std::isfinite(value)) throw InputError(option, "'" + item + "' is not a finite number (" + expected + ")");
    v[i] = value;
    start = comma + 1;
  }
  return v;
}

Eigen::Vector3f parseDirection(const std::string& text, const std::string& option) {
  const Eigen::Vector3f v = parseVector3(text, option);
  const float length = v.norm();
  if (!std::isfinite(length) || length < 1e-6f)
    throw InputError(option, "'" + text + "' is not a usable direction: its length is " +
                                 (std::isfinite(length) ? "zero" : "beyond float range") + " (e.g. 0,-1,0)");
  return v / length;
}

DetectorConfig methodConfig(const std::string& method) {
  if (method == "proposed") return DetectorConfig{};
  if (method == "paper") return paperMethodConfig();
  throw InputError("--method", "unknown method '" + method + "' (proposed or paper)");
}

Eigen::Vector3f ResolvedDetectorFlags::upFor(const std::optional<Eigen::Vector3f>& capture_up) const {
  if (up_override) return *up_override;
  if (capture_up) return *capture_up;
  return config.up.normalized();
}

void DetectorFlags::add(CLI::App& cmd, bool with_method) {
  if (with_method)
    cmd.add_option("--method", method,
                   "proposed (today's detector, default) or paper (the paper's method as implemented)")
        ->type_name("NAME")
        ->check(CLI::IsMember({"proposed", "paper"}));
  cmd.add_option("--config", config_file, "Detector config JSON (keys as in DetectorConfig)")->type_name(kFile);
  cmd.add_option("--stats", stats, "Peduncle statistics file (docs/format.md); default assets/stats.json")
      ->type_name(kFile);
  cmd.add_option("--svm", svm, "OpenCV SVM colour model; default assets/svm.yml")->type_name(kFile);
  cmd.add_option("--up", up, "Up vector in the camera frame; default 0,-1,0 or the manifest's")->type_name(kXyz);
}

ResolvedDetectorFlags DetectorFlags::resolve() const {
  ResolvedDetectorFlags r;
  // Arguments first: a bad --up is the user's typo, reported as such.
  if (!up.empty()) r.up_override = parseDirection(up, "--up");
  r.config = methodConfig(method);
  if (!config_file.empty()) r.config = configFromJsonText(readFileText(config_file), config_file, r.config);
  if (!stats.empty()) r.config.stats_file = stats;
  if (!svm.empty()) r.config.svm_file = svm;
  if (r.up_override) r.config.up = *r.up_override;
  return r;
}

void writeOutput(const std::string& path, const std::string& text) {
  if (path == "-") {
    std::cout << text << std::flush;
    if (!std::cout) throw InputError("stdout", "write failed");
    return;
  }
  writeFileAtomic(path, text);
}

void prepareOutputFolder(const std::string& dir) {
  if (dir == "-") throw InputError("--out", "'-' (stdout) cannot hold several results; give a folder");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir, "cannot create the folder: " + ec.message());
  if (!fs::is_directory(dir, ec)) throw InputError(dir, "exists and is not a folder");
  std::string probe = (fs::path(dir) / ".cutpoint-write-check.XXXXXX").string();
  const int fd = ::mkstemp(probe.data());
  if (fd < 0) throw InputError(dir, std::string("cannot write in this folder: ") + std::strerror(errno));
  ::close(fd);
  ::unlink(probe.c_str());
}

void prepareParentFolder(const std::string& path) {
  if (path == "-") return;
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty()) prepareOutputFolder(parent.string());
}

int resolveJobs(int jobs) {
  if (jobs > 0) return jobs;
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

void runOrdered(std::size_t n, int jobs, const std::function<void(std::size_t)>& work,
                const std::function<void(std::size_t)>& report,
                const std::function<bool(std::size_t, const std::exception_ptr&)>& fail) {
  std::vector<std::exception_ptr> errors(n);
  auto runOne = [&](std::size_t i) {
    try {
      work(i);
    } catch (...) {
      errors[i] = std::current_exception();
    }
  };
  const int threads_wanted = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(std::max(1, jobs)), n));
  if (threads_wanted <= 1) {
    for (std::size_t i = 0; i < n; ++i) {
      runOne(i);
      if (!errors[i]) {
        report(i);
      } else if (!fail(i, errors[i])) {
        std::rethrow_exception(errors[i]);
      }
    }
    return;
  }
  std::mutex mutex;
  std::condition_variable changed;
  std::vector<char> done(n, 0);
  std::size_t next = 0;
  bool stop = false;
  auto worker = [&] {
    for (;;) {
      std::size_t i;
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (stop || next >= n) return;
        i = next++;
      }
      runOne(i);
      {
        std::lock_guard<std::mutex> lock(mutex);
        done[i] = 1;
      }
      changed.notify_all();
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < threads_wanted; ++t) pool.emplace_back(worker);
  std::exception_ptr stopped_by;
  for (std::size_t i = 0; i < n && !stopped_by; ++i) {
    {
      std::unique_lock<std::mutex> lock(mutex);
      changed.wait(lock, [&] { return done[i] != 0; });
    }
    try {
      if (!errors[i]) {
        report(i);
      } else if (!fail(i, errors[i])) {
        stopped_by = errors[i];
      }
    } catch (...) {
      stopped_by = std::current_exception();
    }
    if (stopped_by) {
      std::lock_guard<std::mutex> lock(mutex);
      stop = true;
    }
  }
  for (auto& t : pool) t.join();
  if (stopped_by) std::rethrow_exception(stopped_by);
}

}  // namespace cutpoint::app
