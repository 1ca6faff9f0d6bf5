// main() for the fuzz targets outside libFuzzer: runs each file given (or
// every file under each folder given) through LLVMFuzzerTestOneInput once.
// CTest uses it to replay the seed corpus and every saved crash in every
// build, so a fixed crash stays fixed even where clang is absent.
//   fuzz_replay_<target> [--valid] PATH... [--any PATH...]
// Inputs after --valid must each be accepted (loaded, or a cut found); after
// --any (the default) they need only keep the contract.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace fs = std::filesystem;

namespace {

struct Input {
  fs::path path;
  bool must_be_accepted;
};

bool collect(const fs::path& arg, bool valid, std::vector<Input>& inputs) {
  if (fs::is_regular_file(arg)) {
    inputs.push_back({arg, valid});
    return true;
  }
  if (!fs::is_directory(arg)) return false;
  std::vector<fs::path> files;
  for (const auto& entry : fs::recursive_directory_iterator(arg))
    if (entry.is_regular_file() && entry.path().filename().string()[0] != '.') files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  for (auto& f : files) inputs.push_back({f, valid});
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<Input> inputs;
  bool valid = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--valid" || arg == "--any") {
      valid = arg == "--valid";
    } else if (!collect(arg, valid, inputs)) {
      std::fprintf(stderr, "%s: no such file or folder\n", argv[i]);
      return 2;
    }
  }
  if (inputs.empty()) {
    std::fprintf(stderr, "usage: %s [--valid] PATH... [--any PATH...]  (found no inputs)\n", argv[0]);
    return 2;
  }
  int rejected_valid = 0;
  for (const auto& input : inputs) {
    std::ifstream in(input.path, std::ios::binary);
    const std::vector<char> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    const std::size_t before = cutpoint::fuzz::acceptedInputs();
    LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    const bool accepted = cutpoint::fuzz::acceptedInputs() > before;
    std::printf("%-8s %s (%zu bytes)\n", accepted ? "accepted" : "rejected", input.path.c_str(), bytes.size());
    if (input.must_be_accepted && !accepted) {
      std::fprintf(stderr, "%s is a valid seed but was rejected\n", input.path.c_str());
      ++rejected_valid;
    }
  }
  std::printf("replayed %zu inputs without a crash or a broken contract\n", inputs.size());
  return rejected_valid == 0 ? 0 : 1;
}
