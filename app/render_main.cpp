// `cutpoint-render`: the `render` subcommand of `cutpoint` as its own
// executable, so that only it links VTK. `cutpoint render ARGS` executes
// `cutpoint-render ARGS` (render_exec.h); running it directly is the same.
#include <iostream>
#include <vector>

#include "command.h"
#include "cutpoint/io/errors.h"

namespace cutpoint::app {
std::vector<CommandEntry>& commandRegistry() {
  static std::vector<CommandEntry> registry;
  return registry;
}
}  // namespace cutpoint::app

int main(int argc, char** argv) {
  using namespace cutpoint::app;
  CLI::App root{"cutpoint: find where to cut tomato peduncles in RGB-D point clouds", "cutpoint"};
  root.require_subcommand(1);
  int exit_code = 0;
  for (auto& entry : commandRegistry()) entry.setup(root, exit_code);
  // Parsed as `cutpoint render ARGS`, so usage and errors read as the user typed them.
  std::vector<char*> args{argv[0], const_cast<char*>("render")};
  for (int i = 1; i < argc; ++i) args.push_back(argv[i]);
  try {
    root.parse(static_cast<int>(args.size()), args.data());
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
