// `cutpoint convert INPUT --out FILE.pcd|ply`: writes the cloud exactly as
// the loaders hand it to the detector (an RGB-D pair reprojected through its
// intrinsics, colours kept, an organized cloud kept organized with its NaN
// points in PCD), so CloudCompare, Open3D or PCL's tools open what cutpoint
// saw. The file is written atomically: a failure leaves nothing behind.
#include <filesystem>
#include <iostream>
#include <memory>

#include "command.h"
#include "cutpoint/io/cloud_io.h"
#include "cutpoint/io/cloud_writer.h"
#include "cutpoint/io/errors.h"

namespace cutpoint::app {
namespace {

struct ConvertOptions {
  std::string input, out, color, depth, intrinsics;
  std::string encoding = "binary";
  bool unorganized = false, no_labels = false;
};

bool endsWithCi(const std::string& s, const std::string& suffix) {
  if (s.size() < suffix.size()) return false;
  for (std::size_t i = 0; i < suffix.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(s[s.size() - suffix.size() + i])) != suffix[i]) return false;
  return true;
}

CloudFormat outputFormat(const ConvertOptions& o) {
  const bool pcd = endsWithCi(o.out, ".pcd"), ply = endsWithCi(o.out, ".ply");
  if (!pcd && !ply) throw InputError(o.out, "--out must name a .pcd or .ply file");
  if (o.encoding == "ascii") return pcd ? CloudFormat::PcdAscii : CloudFormat::PlyAscii;
  if (o.encoding == "binary") return pcd ? CloudFormat::PcdBinary : CloudFormat::PlyBinary;
  if (o.encoding == "compressed") {
    if (!pcd) throw InputError("--encoding", "compressed is PCD's binary_compressed; PLY has no such encoding");
    return CloudFormat::PcdCompressed;
  }
  throw InputError("--encoding", "expected ascii, binary or compressed, got '" + o.encoding + "'");
}

int runConvert(const ConvertOptions& o) {
  const bool pair = !o.color.empty() || !o.depth.empty() || !o.intrinsics.empty();
  if (pair && (o.color.empty() || o.depth.empty() || o.intrinsics.empty()))
    throw InputError("--color/--depth/--intrinsics", "all three are needed for one RGB-D pair");
  if (pair && !o.input.empty())
    throw InputError("INPUT", "give either INPUT or --color/--depth/--intrinsics, not both");
  if (!pair && o.input.empty()) throw InputError("INPUT", "no input given (see --help)");
  const CloudFormat format = outputFormat(o);  // before loading: a bad --out costs nothing

  const Cloud cloud =
      pair ? loadRgbd(o.color, o.depth, loadIntrinsics(o.intrinsics), o.intrinsics) : loadCapture(o.input).cloud;
  const std::filesystem::path parent = std::filesystem::path(o.out).parent_path();
  std::error_code ec;
  if (!parent.empty() && !std::filesystem::is_directory(parent, ec)) {
    std::filesystem::create_directories(parent, ec);
    if (ec) throw InputError(o.out, "cannot create its folder: " + ec.message());
  }
  PcdWriteOptions options;
  options.keep_organized = !o.unorganized;
  options.write_labels = !o.no_labels;
  writeCloud(cloud, o.out, format, options);

  const std::size_t finite = cloud.countFinite();
  const bool organized = cloud.organized() && options.keep_organized && format != CloudFormat::PlyAscii &&
                         format != CloudFormat::PlyBinary;
  std::cerr << "wrote " << o.out << " (" << cloudFormatName(format) << "): " << (organized ? cloud.size() : finite)
            << " points"
            << (organized ? ", organized " + std::to_string(cloud.width) + "x" + std::to_string(cloud.height) +
                                " with " + std::to_string(cloud.size() - finite) + " NaN"
                          : "")
            << "\n";
  return 0;
}

const CommandRegistrar kRegistrar("convert", 55, [](CLI::App& root, int& exit_code) {
  auto o = std::make_shared<ConvertOptions>();
  CLI::App* cmd = root.add_subcommand(
      "convert", "Write a capture as the detector sees it (PCD or PLY) for CloudCompare, Open3D or PCL");
  cmd->add_option("INPUT", o->input, "Cloud file (.pcd, .ply) or RGB-D manifest (.rgbd.json)");
  cmd->add_option("--out", o->out, "FILE.pcd or FILE.ply to write (replaced atomically)")->required();
  cmd->add_option("--encoding", o->encoding, "ascii | binary | compressed (PCD only)")->capture_default_str();
  cmd->add_flag("--unorganized", o->unorganized, "PCD: drop the NaN points of an organized cloud (PLY always does)");
  cmd->add_flag("--no-labels", o->no_labels, "Do not write a per-point label field the input carries");
  cmd->add_option("--color", o->color, "Colour image of one RGB-D pair");
  cmd->add_option("--depth", o->depth, "16-bit depth PNG of one RGB-D pair");
  cmd->add_option("--intrinsics", o->intrinsics, "Intrinsics JSON of one RGB-D pair");
  cmd->callback([o, &exit_code] { exit_code = runConvert(*o); });
});

}  // namespace
}  // namespace cutpoint::app
