// Shared by every fuzz target: the contract a loader must keep on any bytes.
// It either returns, or throws InputError naming the file it was given; any
// other exception, a crash or a sanitizer report is a bug. Loaders take file
// names, so each input goes through a real file (in /dev/shm when there is
// one) and the fuzzer exercises exactly what `cutpoint detect` runs.
#pragma once
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>

#include "cutpoint/io/errors.h"

namespace cutpoint::fuzz {

// One file per process, rewritten for every input; `suffix` keeps the name
// what the dispatching loaders expect (".pcd", ".labels.json").
inline std::string writeInputFile(const std::uint8_t* data, std::size_t size, const std::string& suffix) {
  static const std::string dir = [] {
    const std::filesystem::path shm = "/dev/shm";
    const auto base = std::filesystem::is_directory(shm) ? shm : std::filesystem::temp_directory_path();
    const auto d = base / ("cutpoint_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d.string();
  }();
  const std::string file = dir + "/input" + suffix;
  std::FILE* f = std::fopen(file.c_str(), "wb");
  if (!f || (size > 0 && std::fwrite(data, 1, size, f) != size) || std::fclose(f) != 0) {
    std::fprintf(stderr, "fuzz harness: cannot write %s\n", file.c_str());
    std::abort();
  }
  return file;
}

// Inputs the code under test accepted (a file loaded, a detection found a
// cut): replay_main's --valid checks that the seed corpus really is valid,
// so a harness that rejects everything cannot pass unnoticed.
inline std::size_t& acceptedInputs() {
  static std::size_t n = 0;
  return n;
}

[[noreturn]] inline void contractBroken(const std::string& what) {
  std::fprintf(stderr, "fuzz contract broken: %s\n", what.c_str());
  std::abort();
}

// Runs `load`; an InputError must name `file`, anything else thrown aborts.
template <typename Load>
bool loadsOrNamesTheFile(const std::string& file, Load&& load) {
  try {
    load();
    ++acceptedInputs();
    return true;
  } catch (const InputError& e) {
    if (e.file() != file) contractBroken("InputError names '" + e.file() + "', not the input '" + file + "'");
    if (e.problem().empty()) contractBroken("InputError with an empty problem");
    return false;
  } catch (const std::exception& e) {
    contractBroken(std::string("a loader threw something other than InputError: ") + e.what());
  } catch (...) {
    contractBroken("a loader threw a non-std exception");
  }
}

}  // namespace cutpoint::fuzz
