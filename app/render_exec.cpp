#include "render_exec.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "command.h"

namespace cutpoint::app {

namespace fs = std::filesystem;

int execRenderCommand(int argc, char** argv) {
  std::error_code ec;
  fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) self = fs::absolute(argv[0], ec);
  const std::string target = (self.parent_path() / "cutpoint-render").string();
  std::vector<char*> args{const_cast<char*>(target.c_str())};
  for (int i = 2; i < argc; ++i) args.push_back(argv[i]);
  args.push_back(nullptr);
  std::cout.flush();
  std::cerr.flush();
  execv(target.c_str(), args.data());
  const int err = errno;
  std::cerr << "error: " << target << ": cannot run the render command (" << std::strerror(err)
            << "); it is built with the studio (CUTPOINT_BUILD_STUDIO=ON, target cutpoint-render)\n";
  return 1;
}

namespace {

// Lists `render` in `cutpoint --help`; main() hands `cutpoint render ...` to
// execRenderCommand before parsing, so this callback only runs if that
// dispatch was bypassed.
const CommandRegistrar registrar("render", 50, [](CLI::App& root, int& exit_code) {
  CLI::App* cmd = root.add_subcommand(
      "render", "Render pipeline stages off-screen to PNG/SVG/PDF (cutpoint-render; see cutpoint render --help)");
  cmd->allow_extras();
  cmd->callback([&exit_code] {
    std::cerr << "error: render: run as `cutpoint render ARGS` (executes cutpoint-render)\n";
    exit_code = 2;
  });
});

}  // namespace
}  // namespace cutpoint::app
