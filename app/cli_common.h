// What every subcommand of `cutpoint` shares: the one command-line
// convention (errors, placeholders, strict numbers and vectors, quiet foreign
// libraries), the detector flags (--config, --stats, --svm, --up, --method),
// writing results (files, `-` for stdout, folders made before a run) and the
// batch runner behind --jobs.
#pragma once
#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "cutpoint/pipeline/config.h"

namespace cutpoint::app {

// Placeholders for --help, so it says what goes where instead of CLI11's TEXT.
inline constexpr const char* kFile = "FILE";
inline constexpr const char* kDir = "DIR";
inline constexpr const char* kPath = "PATH";
inline constexpr const char* kN = "N";
inline constexpr const char* kXyz = "X,Y,Z";

// --- Errors and the streams the user sees ---------------------------------
// Exit status of every subcommand: 0 done, 1 the run failed, 2 bad usage or
// bad input (with one `error: ...` line on stderr naming the file or flag).
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailed = 1;
inline constexpr int kExitBadInput = 2;

// Foreign libraries (libpng through OpenCV, PCL's console) print their own
// lines on the C stderr. Unless `verbose`, this points file descriptor 2 at
// /dev/null and keeps std::cerr on the original stderr, so only cutpoint's
// own messages reach the user. Builds with AddressSanitizer keep fd 2 (its
// reports go there). Call once, before any thread starts.
void quietForeignLibraries(bool verbose);

// Big buffers (images, the cloud, the voxel grids' scratch) come from one
// heap backed by transparent huge pages and are kept when freed. A fresh
// `cutpoint detect` touches about 20 MB once; on the 4 KiB pages that
// malloc maps and unmaps per buffer that was 5000 page faults, two thirds of
// its voxelization time. Call first in main().
void useHugePageHeap();
// The original stderr as a file descriptor, for isatty().
int userStderrFd();

// --- Strict parsing of arguments -------------------------------------------
// "X,Y,Z": exactly three numbers, nothing else, each a finite float. Throws
// InputError(option, ...).
Eigen::Vector3f parseVector3(const std::string& text, const std::string& option);
// A direction: parseVector3, and its length must be a usable non-zero float
// (`1e30,0,0` is refused: its length overflows). Returned normalized.
Eigen::Vector3f parseDirection(const std::string& text, const std::string& option);

// --- Detector flags ---------------------------------------------------------
// The detector's method: "proposed" is today's default detector, "paper" the
// paper's method as implemented (paperMethodConfig()).
DetectorConfig methodConfig(const std::string& method);

// The flags once resolved: the config (method + file + overrides) and an
// explicit up.
struct ResolvedDetectorFlags {
  DetectorConfig config;
  std::optional<Eigen::Vector3f> up_override;
  // The up vector for one capture: --up, else the capture's own, else the config's.
  Eigen::Vector3f upFor(const std::optional<Eigen::Vector3f>& capture_up) const;
};

// Flags every command that runs the detector shares: --method, --config,
// --stats, --svm, --up. The command line wins over the config file, and an
// explicit --up wins over a manifest's own up (docs/format.md "Frames and units").
struct DetectorFlags {
  std::string method = "proposed", config_file, stats, svm, up;
  void add(CLI::App& cmd, bool with_method = true);
  ResolvedDetectorFlags resolve() const;
};

// --- Writing results --------------------------------------------------------
// `text` to `path`, atomically; "-" is stdout.
void writeOutput(const std::string& path, const std::string& text);
// Creates `dir` (and its parents) and checks a file can be made in it, so a
// long run fails before its first capture, not after it. Throws InputError.
void prepareOutputFolder(const std::string& dir);
// Creates the folder a file `path` goes into (none for "-").
void prepareParentFolder(const std::string& path);

// --- Batches ----------------------------------------------------------------
// --jobs: 0 = every core.
int resolveJobs(int jobs);
// Runs work(i) for i in [0, n) on `jobs` threads, then report(i) on the
// calling thread in index order as soon as work 0..i is done, so output
// order never depends on the thread count. An exception from work(i) is
// rethrown by report(i)'s turn through `fail(i, exception)`, which decides
// whether the batch goes on (returns true) or stops (returns false; the
// exception is then rethrown once the threads have stopped).
void runOrdered(std::size_t n, int jobs, const std::function<void(std::size_t)>& work,
                const std::function<void(std::size_t)>& report,
                const std::function<bool(std::size_t, const std::exception_ptr&)>& fail);

}  // namespace cutpoint::app
