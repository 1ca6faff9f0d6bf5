// `cutpoint`: the command-line front end. Each subcommand lives in its own
// cmd_*.cpp and registers itself (command.h). This file holds the one
// convention every subcommand follows: `error: ...` on stderr naming the
// file or flag, exit 2 for bad usage or input, 1 for a failed run.
#include <algorithm>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>

#include "cli_common.h"
#include "command.h"
#include "cutpoint/io/errors.h"
#include "render_exec.h"

#ifndef CUTPOINT_VERSION
#define CUTPOINT_VERSION "unknown"
#endif

namespace cutpoint::app {
std::vector<CommandEntry>& commandRegistry() {
  static std::vector<CommandEntry> registry;
  return registry;
}
}  // namespace cutpoint::app

namespace {

// The subcommand the user named, for "see `cutpoint detect --help`".
std::string helpHint(const CLI::App& root) {
  for (const CLI::App* sub : root.get_subcommands())
    if (sub->parsed()) return "cutpoint " + sub->get_name() + " --help";
  return "cutpoint --help";
}

}  // namespace

int main(int argc, char** argv) {
  using namespace cutpoint::app;
  useHugePageHeap();
  if (argc > 1 && std::string(argv[1]) == "render") return execRenderCommand(argc, argv);  // no VTK in this binary
  // Before parsing: --verbose decides whether foreign libraries may print,
  // and nothing they say should come before our own first line.
  // `render` prints its progress with the C stdio and VTK's own lines are
  // its business: it keeps stderr as it is.
  bool verbose = false, render = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--verbose") == 0) verbose = true;
    if (std::strcmp(argv[i], "render") == 0) render = true;
  }
  quietForeignLibraries(verbose || render);

  CLI::App root{"cutpoint: find where to cut tomato peduncles in RGB-D point clouds"};
  root.set_version_flag("--version", std::string("cutpoint ") + CUTPOINT_VERSION);
  root.add_flag("--verbose", verbose, "Also show what libraries (libpng, PCL, OpenCV) print");
  root.fallthrough();
  root.require_subcommand(1);
  int exit_code = kExitOk;
  auto& registry = commandRegistry();
  std::sort(registry.begin(), registry.end(),
            [](const CommandEntry& a, const CommandEntry& b) { return a.order < b.order; });
  for (auto& entry : registry) entry.setup(root, exit_code);
  try {
    root.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help, --version
    return root.exit(e);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return root.exit(e);
    std::cerr << "error: " << e.what() << "\n(see `" << helpHint(root) << "`)\n";
    return kExitBadInput;
  } catch (const cutpoint::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::filesystem::filesystem_error& e) {
    // Its what() repeats the function and both paths; say the path and why.
    std::cerr << "error: " << (e.path1().empty() ? std::string("file system") : e.path1().string()) << ": "
              << e.code().message() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitFailed;
  }
  return exit_code;
}
