// Scene plans: what each scene of a preset must be (bin, kind, length,
// format, size), decided before any geometry so a plan can be checked
// without rendering.
#include <cstdio>
#include <regex>

#include "cutpoint/io/errors.h"
#include "cutpoint/synth/random.h"
#include "cutpoint/synth/synth.h"

namespace cutpoint::synth {

namespace {

constexpr std::uint32_t kPlanStream = 7;  // Rng stream for plan draws (lengths)
constexpr int kMinSide = 32, kMaxSide = 4096;
const char* const kBins[3] = {"short", "medium", "long"};
const PeduncleKind kKinds[3] = {PeduncleKind::Vertical, PeduncleKind::Horizontal, PeduncleKind::Adjacent};
const CloudFormat kAllFormats[6] = {CloudFormat::PcdBinary, CloudFormat::PcdCompressed, CloudFormat::PcdAscii,
                                    CloudFormat::PlyBinary, CloudFormat::PlyAscii,      CloudFormat::Rgbd};

struct SampleScene {
  CloudFormat format;
  PeduncleKind kind;
  const char* bin;
  int width, height;
};
const SampleScene kSample[4] = {{CloudFormat::PcdCompressed, PeduncleKind::Horizontal, "short", 640, 480},
                                {CloudFormat::Rgbd, PeduncleKind::Adjacent, "medium", 640, 480},
                                {CloudFormat::PlyBinary, PeduncleKind::Vertical, "long", 320, 240},
                                {CloudFormat::PcdAscii, PeduncleKind::Adjacent, "long", 320, 240}};

struct Preset {
  int count;
  std::string format, size, bin, kind;
  bool unorganized = false;
};

Preset presetFor(const std::string& name) {
  if (name.empty()) return {10, "pcd-binary", "640x480", "any", "mixed"};
  // Table 1: bins and kinds interleaved so any prefix is balanced; RGB-D
  // pairs are the smallest files (under 1 MB a scene).
  if (name == "table1") return {150, "rgbd", "640x480", "cycle", "mixed"};
  if (name == "sample") return {4, "", "640x480", "", ""};  // per scene: kSample
  // bench_detect's full-range set: every point with depth, out to the far
  // background (3 m), as one unorganized binary PCD, the loader's and the
  // voxel grid's heaviest 640x480 case.
  if (name == "fullrange") return {12, "pcd-binary", "640x480", "any", "mixed", true};
  throw InputError("--preset", "unknown preset '" + name + "' (table1, sample, fullrange)");
}

void parseSize(const std::string& text, int& width, int& height) {
  static const std::regex pattern("^([0-9]{1,5})x([0-9]{1,5})$");
  std::smatch m;
  if (!std::regex_match(text, m, pattern))
    throw InputError("--size", "expected WxH (e.g. 640x480), got '" + text + "'");
  width = std::stoi(m[1]);
  height = std::stoi(m[2]);
  if (width < kMinSide || height < kMinSide || width > kMaxSide || height > kMaxSide)
    throw InputError("--size", "each side must be " + std::to_string(kMinSide) + ".." + std::to_string(kMaxSide) +
                                   " pixels, got '" + text + "'");
}

PeduncleKind parseKind(const std::string& kind) {
  if (kind == "vertical") return PeduncleKind::Vertical;
  if (kind == "horizontal") return PeduncleKind::Horizontal;
  if (kind == "adjacent") return PeduncleKind::Adjacent;
  throw InputError("--kind", "unknown kind '" + kind + "' (vertical, horizontal, adjacent, mixed)");
}

}  // namespace

std::string kindName(PeduncleKind kind) {
  switch (kind) {
    case PeduncleKind::Vertical:
      return "vertical";
    case PeduncleKind::Horizontal:
      return "horizontal";
    case PeduncleKind::Adjacent:
      return "adjacent";
  }
  return "";
}

void binRange(const std::string& bin, double& lo, double& hi) {
  // Table 1: short 11-23, medium 23-26, long 27-42 mm (binForLength counts 23 as short).
  if (bin == "short")
    lo = 0.011, hi = 0.023;
  else if (bin == "medium")
    lo = 0.02301, hi = 0.026;
  else if (bin == "long")
    lo = 0.027, hi = 0.042;
  else
    throw InputError("--bin", "unknown bin '" + bin + "' (short, medium, long, any)");
}

std::vector<ScenePlan> planScenes(const PlanRequest& request) {
  const Preset preset = presetFor(request.preset);
  const int count = request.count >= 0 ? request.count : preset.count;
  if (count < 1 || count > 100000) throw InputError("--count", "must be 1..100000, got " + std::to_string(count));
  const std::string format = request.format.empty() ? preset.format : request.format;
  const std::string bin = request.bin.empty() ? preset.bin : request.bin;
  const std::string kind = request.kind.empty() ? preset.kind : request.kind;
  int width = 0, height = 0;
  parseSize(request.size.empty() ? preset.size : request.size, width, height);
  if (!bin.empty() && bin != "any" && bin != "cycle") {
    double lo, hi;
    binRange(bin, lo, hi);  // validates
  }
  const bool sample = request.preset == "sample";
  if (!kind.empty() && kind != "mixed") parseKind(kind);
  if (!format.empty() && format != "mixed") {
    try {
      parseCloudFormat(format);
    } catch (const InputError&) {
      throw InputError("--format", "unknown format '" + format +
                                       "' (pcd-ascii, pcd-binary, pcd-compressed, ply-ascii, ply-binary, rgbd, mixed)");
    }
  }

  const int digits = std::max(3, int(std::to_string(count - 1).size()));
  std::vector<ScenePlan> plans;
  for (int i = 0; i < count; ++i) {
    ScenePlan p;
    p.index = i;
    p.seed = request.seed;
    const std::string number = std::to_string(i);
    p.name = "scene_" + std::string(std::max(0, digits - int(number.size())), '0') + number;
    p.width = width;
    p.height = height;
    p.organized = !request.unorganized && !preset.unorganized;
    const bool cycling = bin == "cycle";
    const int per_bin_index = cycling ? i / 3 : i;
    if (!kind.empty()) p.kind = kind == "mixed" ? kKinds[per_bin_index % 3] : parseKind(kind);
    if (format == "mixed")
      p.format = kAllFormats[i % 6];
    else if (!format.empty())
      p.format = parseCloudFormat(format);
    std::string scene_bin = cycling ? kBins[i % 3] : (bin != "any" ? bin : "");
    if (sample) {
      // The bundled sample shows each loader path once, and the three kinds:
      // organized compressed PCD, RGB-D pair, binary PLY and unorganized
      // ascii PCD (the last two at 320x240 to keep data/ small).
      const SampleScene& s = kSample[i % 4];
      if (request.format.empty()) {
        p.format = s.format;
        if (p.format == CloudFormat::PcdAscii) p.organized = false;
      }
      if (request.kind.empty()) p.kind = s.kind;
      if (request.bin.empty()) scene_bin = s.bin;
      if (request.size.empty()) p.width = s.width, p.height = s.height;
    }
    Rng rng(request.seed, std::uint64_t(i), kPlanStream);
    double lo = 0.011, hi = 0.042;
    p.bin = scene_bin;
    if (!p.bin.empty()) binRange(p.bin, lo, hi);
    p.peduncle_length_m = rng.uniform(lo, hi);
    if (p.bin.empty()) p.bin = binForLength(p.peduncle_length_m);
    plans.push_back(p);
  }
  return plans;
}

}  // namespace cutpoint::synth
