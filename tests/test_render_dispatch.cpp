// `cutpoint render` runs `cutpoint-render` beside `cutpoint`, so the main
// executable links no VTK: what it needs, what it passes on, and the error
// when the render executable is missing.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace fs = std::filesystem;

namespace {

const fs::path kBin = CUTPOINT_BIN_DIR;

struct CommandRun {
  int status = -1;
  std::string out;  // stdout and stderr
};

CommandRun run(const std::string& command) {
  CommandRun r;
  std::FILE* p = popen((command + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) r.out.append(buf, n);
  const int raw = pclose(p);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return r;
}

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

}  // namespace

TEST(RenderDispatch, CutpointNeedsNoVtkLibrary) {
  ASSERT_TRUE(fs::exists(kBin / "cutpoint")) << "build the cutpoint target first";
  const CommandRun r = run("readelf -d " + q(kBin / "cutpoint"));
  ASSERT_EQ(r.status, 0) << r.out;
  ASSERT_NE(r.out.find("(NEEDED)"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("libvtk"), std::string::npos) << r.out;
}

TEST(RenderDispatch, MissingRenderExecutableIsAClearError) {
  ASSERT_TRUE(fs::exists(kBin / "cutpoint")) << "build the cutpoint target first";
  const fs::path dir = fs::temp_directory_path() / ("cutpoint_dispatch_" + std::to_string(getpid()));
  fs::create_directories(dir);
  fs::copy_file(kBin / "cutpoint", dir / "cutpoint");
  const CommandRun r = run(q(dir / "cutpoint") + " render some.pcd --out x.png");
  fs::remove_all(dir);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_EQ(r.out.rfind("error: ", 0), 0u) << r.out;
  EXPECT_NE(r.out.find((dir / "cutpoint-render").string()), std::string::npos) << r.out;
}

TEST(RenderDispatch, ArgumentsAndExitStatusPassThrough) {
  if (!fs::exists(kBin / "cutpoint-render")) GTEST_SKIP() << "cutpoint-render not built (CUTPOINT_BUILD_STUDIO=OFF)";
  const CommandRun help = run(q(kBin / "cutpoint") + " render --help");
  EXPECT_EQ(help.status, 0) << help.out;
  EXPECT_NE(help.out.find("Usage: cutpoint render"), std::string::npos) << help.out;
  // Rejected before any capture is read or display opened: the status and
  // message are cutpoint-render's, for the argument as given.
  const CommandRun bad = run(q(kBin / "cutpoint") + " render no_such_capture.pcd --size=10x --out x.png");
  EXPECT_EQ(bad.status, 2) << bad.out;
  EXPECT_NE(bad.out.find("--size"), std::string::npos) << bad.out;
}
