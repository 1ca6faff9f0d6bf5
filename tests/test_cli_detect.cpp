// `cutpoint detect` as a user runs it: batch outputs never collide or get
// lost, writes never replace what is not a regular file, `-` is stdout, the
// output folder is checked before anything runs, --jobs gives the same
// files as one job, and the csv and ply exports.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/types.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <regex>

#include "cli_run.h"
#include "cutpoint/io/cloud_io.h"
#include "scratch_dir.h"

namespace cutpoint {
namespace {
namespace fs = std::filesystem;
using testing::freshDir;
using testing::quoted;
using testing::runCli;
using testing::slurp;

const fs::path kData = fs::path(CUTPOINT_SOURCE_DIR) / "data";

void copyRgbd(const std::string& stem, const fs::path& dir) {
  fs::create_directories(dir);
  for (const char* part : {".rgbd.json", ".color.png", ".depth.png", ".intrinsics.json", ".label.png"})
    fs::copy_file(kData / (stem + part), dir / (stem + part));
}

// The file's bytes with the timings' numbers blanked (the only part that
// differs between runs).
std::string withoutTimings(const fs::path& file) {
  const std::string text = slurp(file);
  const std::size_t begin = text.find("\"timings_ms\"");
  EXPECT_NE(begin, std::string::npos) << file;
  if (begin == std::string::npos) return text;
  const std::size_t end = text.find('}', begin);
  return text.substr(0, begin) + std::regex_replace(text.substr(begin, end - begin), std::regex("[0-9.e+-]+"), "#") +
         text.substr(end);
}

TEST(CliDetect, BatchOutputsAreNamedByPathRelativeToTheInputsCommonFolder) {
  const fs::path root = freshDir("relative"), in = root / "in", out = root / "out";
  fs::create_directories(in / "20230628_p5");
  fs::create_directories(in / "20230628_p6");
  fs::copy_file(kData / "scene_000.pcd", in / "20230628_p5" / "capture.pcd");
  fs::copy_file(kData / "scene_003.pcd", in / "20230628_p6" / "capture.pcd");
  copyRgbd("scene_001", in / "rgbd");
  const std::string a = (in / "20230628_p5" / "capture.pcd").string(),
                    b = (in / "20230628_p6" / "capture.pcd").string(),
                    c = (in / "rgbd" / "scene_001.rgbd.json").string();
  const auto r =
      runCli("detect " + quoted(a) + " " + quoted(b) + " " + quoted(c) + " --out " + quoted(out.string()), root);
  ASSERT_EQ(r.status, 0) << r.err;
  for (const auto& [file, input] :
       {std::pair{out / "20230628_p5" / "capture.json", a}, std::pair{out / "20230628_p6" / "capture.json", b},
        std::pair{out / "rgbd" / "scene_001.json", c}}) {
    ASSERT_TRUE(fs::exists(file)) << file << "\n" << r.err;
    EXPECT_EQ(nlohmann::json::parse(slurp(file))["input"], input) << file;  // the path as given
  }
  // Relative inputs keep the text the user typed.
  const auto rel = runCli("detect in/20230628_p5/capture.pcd in/20230628_p6/capture.pcd --out out2", root, root);
  ASSERT_EQ(rel.status, 0) << rel.err;
  EXPECT_EQ(nlohmann::json::parse(slurp(root / "out2" / "20230628_p6" / "capture.json"))["input"],
            "in/20230628_p6/capture.pcd");
}

TEST(CliDetect, TwoInputsThatWouldShareAnOutputAreRefusedBeforeAnythingRuns) {
  const fs::path root = freshDir("collide"), in = root / "in", out = root / "out";
  fs::create_directories(in);
  fs::copy_file(kData / "scene_000.pcd", in / "x.pcd");
  fs::copy_file(kData / "scene_002.ply", in / "x.ply");
  const auto r = runCli("detect " + quoted(in.string()) + " --out " + quoted(out.string()), root);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("x.pcd"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("x.ply"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("cutting point(s)"), std::string::npos) << "a capture ran: " << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST(CliDetect, WritesFollowSymlinksAndKeepThem) {
  const fs::path root = freshDir("symlink");
  const fs::path target = root / "results" / "run3.json", link = root / "latest.json";
  fs::create_directories(target.parent_path());
  std::ofstream(target) << "old";
  fs::create_symlink(target, link);
  const auto r =
      runCli("detect " + quoted((kData / "scene_000.pcd").string()) + " --out " + quoted(link.string()), root);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_NE(slurp(target).find("\"targets\""), std::string::npos);
}

TEST(CliDetect, RefusesToReplaceAFifoOrAFolder) {
  const fs::path root = freshDir("fifo"), fifo = root / "out.json";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  const std::string input = quoted((kData / "scene_000.pcd").string());
  const auto r = runCli("detect " + input + " --out " + quoted(fifo.string()), root);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("error: " + fifo.string() + ": is a FIFO"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_fifo(fifo));
  EXPECT_EQ(r.err.find("cutting point(s)"), std::string::npos) << "it ran before refusing: " << r.err;
  // The same through a symlink, and for --trace.
  fs::create_symlink(fifo, root / "link.json");
  EXPECT_EQ(runCli("detect " + input + " --out " + quoted((root / "link.json").string()), root).status, 2);
  EXPECT_EQ(runCli("detect " + input + " --out - --trace " + quoted(fifo.string()), root).status, 2);
  EXPECT_TRUE(fs::is_fifo(fifo));
}

TEST(CliDetect, DashIsStdout) {
  const fs::path root = freshDir("dash");
  const auto r = runCli("detect " + quoted((kData / "scene_000.pcd").string()) + " --out -", root, root);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(nlohmann::json::parse(r.out)["targets"].is_array());
  EXPECT_FALSE(fs::exists(root / "-"));
  // Several JSON results cannot share stdout: a usage error, nothing written.
  const auto many = runCli("detect " + quoted(kData.string()) + " --out -", root, root);
  EXPECT_EQ(many.status, 2);
  EXPECT_EQ(many.err.rfind("error: --out", 0), 0u) << many.err;
  EXPECT_FALSE(fs::exists(root / "-"));
}

TEST(CliDetect, TheOutputFolderIsCheckedBeforeTheFirstCapture) {
  const fs::path root = freshDir("early"), blocker = root / "a_file";
  std::ofstream(blocker) << "x";
  const auto r = runCli("detect " + quoted(kData.string()) + " --out " + quoted((blocker / "out").string()), root);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(r.err.rfind("error: " + (blocker / "out").string() + ": cannot create the folder", 0), 0u) << r.err;
  EXPECT_EQ(r.err.find("filesystem error"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("cutting point(s)"), std::string::npos) << "a capture ran first: " << r.err;
  // One input into a file in a folder that does not exist yet: created.
  const fs::path nested = root / "new" / "deeper" / "x.json";
  const auto one =
      runCli("detect " + quoted((kData / "scene_000.pcd").string()) + " --out " + quoted(nested.string()), root);
  ASSERT_EQ(one.status, 0) << one.err;
  EXPECT_TRUE(fs::is_regular_file(nested));
}

TEST(CliDetect, RecursiveSearchesSubfolders) {
  const fs::path root = freshDir("recursive"), in = root / "in", out = root / "out";
  fs::create_directories(in / "day1");
  fs::copy_file(kData / "scene_000.pcd", in / "day1" / "scene_000.pcd");
  const auto flat = runCli("detect " + quoted(in.string()) + " --out " + quoted(out.string()), root);
  EXPECT_EQ(flat.status, 2);
  EXPECT_NE(flat.err.find("--recursive"), std::string::npos) << flat.err;
  const auto deep = runCli("detect " + quoted(in.string()) + " --recursive --out " + quoted(out.string()), root);
  ASSERT_EQ(deep.status, 0) << deep.err;
  EXPECT_TRUE(fs::exists(out / "day1" / "scene_000.json"));
}

TEST(CliDetect, JobsGiveTheSameFilesInTheSameOrderAsOneJob) {
  const fs::path root = freshDir("jobs");
  std::string logs[2];
  for (int jobs : {1, 2}) {
    const auto r = runCli("detect " + quoted(kData.string()) + " --jobs " + std::to_string(jobs) + " --out " +
                              quoted((root / ("j" + std::to_string(jobs))).string()),
                          root);
    ASSERT_EQ(r.status, 0) << r.err;
    logs[jobs - 1] = std::regex_replace(r.err, std::regex(", [0-9.e+-]+ ms"), "");
  }
  EXPECT_EQ(logs[0], logs[1]);  // stderr in input order whatever the thread count
  int compared = 0;
  for (const auto& entry : fs::directory_iterator(root / "j1")) {
    const fs::path other = root / "j2" / entry.path().filename();
    ASSERT_TRUE(fs::exists(other)) << other;
    EXPECT_EQ(withoutTimings(entry.path()), withoutTimings(other)) << entry.path();  // byte for byte
    ++compared;
  }
  EXPECT_EQ(compared, 4);
}

TEST(CliDetect, CsvAndPlyExports) {
  const fs::path root = freshDir("exports"), ply = root / "marks.ply";
  const std::string input = (kData / "scene_001.rgbd.json").string();  // the sample with a cut
  const auto json_run = runCli("detect " + quoted(input), root);
  ASSERT_EQ(json_run.status, 0) << json_run.err;
  const auto detection = nlohmann::json::parse(json_run.out);
  const std::size_t targets = detection["targets"].size(), rejected = detection["rejected"].size();
  ASSERT_GT(targets, 0u);

  const auto r = runCli("detect " + quoted(input) + " --format csv --ply " + quoted(ply.string()), root);
  ASSERT_EQ(r.status, 0) << r.err;
  std::istringstream lines(r.out);
  std::string header, line;
  std::getline(lines, header);
  EXPECT_EQ(header.rfind("input,status,cutting_point_x,cutting_point_y,cutting_point_z,", 0), 0u) << header;
  std::size_t target_rows = 0, rejected_rows = 0;
  while (std::getline(lines, line)) {
    if (line.rfind(input + ",target,", 0) == 0) ++target_rows;
    if (line.rfind(input + ",rejected,", 0) == 0) ++rejected_rows;
  }
  EXPECT_EQ(target_rows, targets);
  EXPECT_EQ(rejected_rows, rejected);

  // The PLY: every cutting point (blue) and every fruit top, read back by our own loader.
  const Cloud marks = loadPly(ply.string());
  ASSERT_EQ(marks.size(), 2 * targets + rejected);
  const auto& first = detection["targets"][0]["cutting_point"];
  bool found = false;
  for (std::size_t i = 0; i < marks.size(); ++i)
    if (marks.colors[i] == Rgb{0, 160, 255} && std::abs(marks.points[i].x() - first[0].get<float>()) < 1e-6f &&
        std::abs(marks.points[i].y() - first[1].get<float>()) < 1e-6f)
      found = true;
  EXPECT_TRUE(found) << "the first cutting point is not in the PLY as a blue point";

  // Several inputs to one CSV on stdout: the header once, rows in input order.
  const auto batch = runCli("detect " + quoted(kData.string()) + " --format csv --out - --jobs 2", root);
  ASSERT_EQ(batch.status, 0) << batch.err;
  EXPECT_EQ(batch.out.find("input,status"), 0u);
  EXPECT_EQ(batch.out.find("input,status", 1), std::string::npos);
  EXPECT_LT(batch.out.find("scene_000.pcd"), batch.out.find("scene_003.pcd"));
}

TEST(CliDetect, PaperMethodRuns) {
  const fs::path root = freshDir("paper");
  const auto r = runCli("detect " + quoted((kData / "scene_000.pcd").string()) + " --method paper", root);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(nlohmann::json::parse(r.out)["targets"].is_array());
  const auto bad = runCli("detect " + quoted((kData / "scene_000.pcd").string()) + " --method nope", root);
  EXPECT_EQ(bad.status, 2);
  EXPECT_EQ(bad.err.rfind("error: ", 0), 0u) << bad.err;
}

}  // namespace
}  // namespace cutpoint
