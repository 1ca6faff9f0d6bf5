// Running the `cutpoint` binary from a test: exit status, stdout and stderr.
// The binary is a build dependency of every test that includes this, so a
// missing binary is a failure, never a skip.
#pragma once
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace cutpoint::testing {

struct CliResult {
  int status = -1;
  std::string out, err;
};

inline std::string slurp(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// `args` is shell text after `cutpoint`; runs in `cwd` with a time limit, so
// a command that blocks (on a FIFO, say) fails the test instead of hanging it.
inline CliResult runCli(const std::string& args, const std::filesystem::path& scratch,
                        const std::filesystem::path& cwd = {}) {
  const std::filesystem::path out = scratch / ".cli_stdout", err = scratch / ".cli_stderr";
  std::string cmd;
  if (!cwd.empty()) cmd = "cd " + quoted(cwd.string()) + " && ";
  cmd += "timeout 120 " + quoted(CUTPOINT_BIN_DIR "/cutpoint") + " " + args + " >" + quoted(out.string()) + " 2>" +
         quoted(err.string()) + " </dev/null";
  const int raw = std::system(cmd.c_str());
  CliResult r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

}  // namespace cutpoint::testing
