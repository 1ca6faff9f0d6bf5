// A scratch folder per test program and process, removed when the program
// ends; freshDir(name) gives an empty subfolder.
#pragma once
#include <gtest/gtest.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <string>

namespace cutpoint::testing {

inline std::filesystem::path scratchRoot() {
  static const std::filesystem::path root =
      std::filesystem::temp_directory_path() /
      ("cutpoint_" + std::string(program_invocation_short_name) + "_" + std::to_string(::getpid()));
  return root;
}

struct RemoveScratchRoot : ::testing::Environment {
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(scratchRoot(), ec);
  }
};
inline const auto* const kRemoveScratchRoot = ::testing::AddGlobalTestEnvironment(new RemoveScratchRoot);

inline std::filesystem::path freshDir(const std::string& name) {
  const std::filesystem::path dir = scratchRoot() / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace cutpoint::testing
