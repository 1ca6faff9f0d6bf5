#include "cutpoint/labels/color_samples.h"

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>
#include <set>

#include "cutpoint/io/atomic_file.h"
#include "cutpoint/io/cloud_io.h"
#include "cutpoint/io/errors.h"
#include "cutpoint/io/image_file.h"
#include "cutpoint/io/json_file.h"

namespace cutpoint {
namespace fs = std::filesystem;

namespace {

bool contains(const std::vector<int>& v, int x) { return std::find(v.begin(), v.end(), x) != v.end(); }

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool isColorImage(const fs::path& p) {
  const std::string ext = lower(p.extension().string());
  if (ext != ".png" && ext != ".jpg" && ext != ".jpeg") return false;
  const std::string label = labelImageFor(p.string());
  std::error_code ec;
  return !label.empty() && fs::is_regular_file(label, ec);
}

std::string canonical(const std::string& file) {
  std::error_code ec;
  const fs::path p = fs::weakly_canonical(file, ec);
  return ec ? file : p.string();
}

// The colour image an RGB-D manifest names (resolved), "" if it names none.
std::string manifestColor(const std::string& manifest) {
  nlohmann::json j = readJsonFile(manifest);
  if (!j.is_object() || !j.contains("color") || !j["color"].is_string()) return "";
  const fs::path c(j["color"].get<std::string>());
  return (c.is_absolute() ? c : fs::path(manifest).parent_path() / c).string();
}

void listInto(const fs::path& root, std::vector<std::string>& labels, std::vector<std::string>& captures,
              std::vector<std::string>& images) {
  std::error_code ec;
  std::vector<fs::path> entries;
  for (auto it = fs::recursive_directory_iterator(root, ec); it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    if (ec) throw InputError(root.string(), "cannot list folder: " + ec.message());
    const std::string name = it->path().filename().string();
    if (!name.empty() && name[0] == '.') {
      if (it->is_directory(ec)) it.disable_recursion_pending();
      continue;
    }
    if (it->is_regular_file(ec)) entries.push_back(it->path());
  }
  std::sort(entries.begin(), entries.end());
  for (const auto& p : entries) {
    const std::string f = p.string();
    if (isLabelsFile(f))
      labels.push_back(f);
    else if (isCaptureFile(f))
      captures.push_back(f);
    else if (isColorImage(p))
      images.push_back(f);
  }
}

}  // namespace

std::vector<ColorSample> colorSamplesFromLabels(const CaptureLabels& labels, const Cloud& cloud,
                                                const std::string& origin) {
  checkLabelsAgainstCloud(labels, cloud, origin);
  std::vector<ColorSample> out;
  out.reserve(labels.color_samples.size());
  for (const auto& [index, cls] : labels.color_samples)
    out.push_back({cloud.colors[index], cls == SampleClass::Tomato});
  return out;
}

std::vector<ColorSample> samplesFromPointLabels(const Cloud& cloud, const PointLabelClasses& classes) {
  std::vector<ColorSample> out;
  if (cloud.labels.size() != cloud.size()) return out;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const int label = cloud.labels[i];
    if (contains(classes.skip, label)) continue;
    out.push_back({cloud.colors[i], contains(classes.tomato, label)});
  }
  return out;
}

std::vector<ColorSample> samplesFromLabelImage(const std::string& color_file, const std::string& label_file,
                                               const LabelImageClasses& classes) {
  const cv::Mat color = readImageFile(color_file, ImageRead::Unchanged);
  const cv::Mat label = readImageFile(label_file, ImageRead::Unchanged);
  if (color.depth() != CV_8U || (color.channels() != 3 && color.channels() != 4))
    throw InputError(color_file, "colour image must be 8-bit RGB or RGBA");
  if (label.type() != CV_8UC1) throw InputError(label_file, "label image must be 8-bit single channel");
  if (label.size() != color.size())
    throw InputError(label_file, "label image is " + std::to_string(label.cols) + "x" + std::to_string(label.rows) +
                                     " but the colour image is " + std::to_string(color.cols) + "x" +
                                     std::to_string(color.rows));
  std::vector<ColorSample> out;
  out.reserve(static_cast<std::size_t>(color.rows) * color.cols);
  const int channels = color.channels();
  for (int v = 0; v < color.rows; ++v) {
    const std::uint8_t* c = color.ptr<std::uint8_t>(v);
    const std::uint8_t* l = label.ptr<std::uint8_t>(v);
    for (int u = 0; u < color.cols; ++u) {
      const std::uint8_t* px = c + u * channels;  // OpenCV order: B, G, R[, A]
      if (channels == 4 && px[3] == 0) continue;
      if (contains(classes.skip, l[u])) continue;
      out.push_back({Rgb{px[2], px[1], px[0]}, contains(classes.tomato, l[u])});
    }
  }
  return out;
}

std::string labelImageFor(const std::string& color_file) {
  const fs::path p(color_file);
  std::string name = p.filename().string();
  const std::string low = lower(name);
  const auto at = low.rfind("color");
  if (at == std::string::npos) return "";
  name.replace(at, 5, "label");
  return (p.parent_path() / name).string();
}

void shuffleSamples(std::vector<ColorSample>& samples, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  for (std::size_t i = samples.size(); i > 1; --i) std::swap(samples[i - 1], samples[rng() % i]);
}

std::vector<ColorSample> subsamplePerClass(const std::vector<ColorSample>& samples, std::size_t max_per_class,
                                           std::uint64_t seed) {
  std::vector<std::size_t> keep;
  std::mt19937_64 rng(seed);
  for (bool tomato : {true, false}) {
    std::vector<std::size_t> idx;
    for (std::size_t i = 0; i < samples.size(); ++i)
      if (samples[i].tomato == tomato) idx.push_back(i);
    if (max_per_class > 0 && idx.size() > max_per_class) {
      for (std::size_t i = 0; i < max_per_class; ++i)  // partial Fisher-Yates
        std::swap(idx[i], idx[i + rng() % (idx.size() - i)]);
      idx.resize(max_per_class);
    }
    keep.insert(keep.end(), idx.begin(), idx.end());
  }
  std::sort(keep.begin(), keep.end());
  std::vector<ColorSample> out;
  out.reserve(keep.size());
  for (std::size_t i : keep) out.push_back(samples[i]);
  return out;
}

GatheredSamples gatherColorSamples(const std::vector<std::string>& paths, const GatherOptions& options) {
  std::vector<std::string> labels_files, captures, images;
  for (const auto& path : paths) {
    std::error_code ec;
    if (!fs::exists(path, ec)) throw InputError(path, "no such file or folder");
    if (fs::is_directory(path, ec))
      listInto(path, labels_files, captures, images);
    else if (isLabelsFile(path))
      labels_files.push_back(path);
    else if (isCaptureFile(path))
      captures.push_back(path);
    else if (isColorImage(path))
      images.push_back(path);
    else
      throw InputError(path, "not a labels file, a capture, or a colour image with a label image beside it");
  }
  GatheredSamples out;
  std::uint64_t source_seed = options.seed;
  auto add = [&](std::vector<ColorSample> s, const std::string& file, const char* kind) {
    for (ColorSample& c : s)
      if (c.tomato && !options.ripe.ripe(c.rgb)) c.tomato = false, c.unripe_fruit = true;
    s = subsamplePerClass(s, options.max_per_source_per_class, source_seed++);
    SampleSource src{file, kind};
    for (const auto& c : s) (c.tomato ? src.tomato : src.background)++;
    if (s.empty()) {
      out.notes.push_back(file + ": no colour samples");
      return;
    }
    out.sources.push_back(src);
    out.samples.insert(out.samples.end(), s.begin(), s.end());
  };
  std::set<std::string> used;  // captures and colour images already sampled
  for (const auto& f : labels_files) {
    const CaptureLabels labels = loadLabels(f);
    if (labels.color_samples.empty()) {
      out.notes.push_back(f + ": has no colour samples");
      continue;
    }
    const std::string capture = labelsCapturePath(labels, f);
    if (!used.insert(canonical(capture)).second) continue;
    add(colorSamplesFromLabels(labels, loadCapture(capture).cloud, f), f, "labels");
  }
  for (const auto& f : captures) {
    if (used.count(canonical(f))) continue;
    used.insert(canonical(f));
    if (f.size() > 10 && f.compare(f.size() - 10, 10, ".rgbd.json") == 0) {
      const std::string color = manifestColor(f);
      const std::string label = color.empty() ? "" : labelImageFor(color);
      std::error_code ec;
      if (label.empty() || !fs::is_regular_file(label, ec)) {
        out.notes.push_back(f + ": no label image beside its colour image");
        continue;
      }
      if (!used.insert(canonical(color)).second) continue;
      add(samplesFromLabelImage(color, label, options.image_classes), color, "label image");
      continue;
    }
    const Cloud cloud = loadCapture(f).cloud;
    if (cloud.labels.empty()) {
      out.notes.push_back(f + ": has no per-point label field");
      continue;
    }
    add(samplesFromPointLabels(cloud, options.point_classes), f, "point labels");
  }
  for (const auto& f : images)
    if (used.insert(canonical(f)).second)
      add(samplesFromLabelImage(f, labelImageFor(f), options.image_classes), f, "label image");

  std::size_t tomato = 0;
  for (const auto& s : out.samples) tomato += s.tomato ? 1 : 0;
  std::string joined;
  for (const auto& p : paths) joined += (joined.empty() ? "" : ", ") + p;
  if (out.samples.empty()) throw InputError(joined, "holds no colour samples (labels, point labels or label images)");
  if (tomato == 0 || tomato == out.samples.size())
    throw InputError(joined, std::string("colour samples are all ") + (tomato ? "tomato" : "background") +
                                 "; the SVM needs both classes");
  return out;
}

}  // namespace cutpoint
