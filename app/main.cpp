// `cutpoint`: the command-line front end. Each subcommand lives in its own
// cmd_*.cpp and registers itself (command.h).
#include <algorithm>
#include <iostream>

#include "command.h"
#include "cutpoint/io/errors.h"
#include "render_exec.h"

namespace cutpoint::app {
std::vector<CommandEntry>& commandRegistry() {
  static std::vector<CommandEntry> registry;
  return registry;
}
}  // namespace cutpoint::app

int main(int argc, char** argv) {
  using namespace cutpoint::app;
  if (argc > 1 && std::string(argv[1]) == "render") return execRenderCommand(argc, argv);  // no VTK in this binary
  CLI::App root{"cutpoint: find where to cut tomato peduncles in RGB-D point clouds"};
  root.require_subcommand(1);
  int exit_code = 0;
  auto& registry = commandRegistry();
  std::sort(registry.begin(), registry.end(),
            [](const CommandEntry& a, const CommandEntry& b) { return a.order < b.order; });
  for (auto& entry : registry) entry.setup(root, exit_code);
  try {
    root.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return root.exit(e);
  } catch (const cutpoint::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 3;
  }
  return exit_code;
}
