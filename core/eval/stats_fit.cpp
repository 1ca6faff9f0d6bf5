#include "cutpoint/eval/stats_fit.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <map>
#include <set>
#include <sstream>

#include "cutpoint/io/errors.h"

namespace cutpoint {
namespace fs = std::filesystem;

namespace {

constexpr int kHistogramBarWidth = 40;  // characters of the longest text bar

bool hidden(const fs::path& p) {
  const std::string name = p.filename().string();
  return !name.empty() && name[0] == '.' && name != "." && name != "..";
}

// "dir/scene_003" for both "dir/scene_003.labels.json" and "dir/scene_003.gt.json".
std::string sceneKey(const std::string& file) {
  const fs::path p(file);
  std::string name = p.filename().string();
  for (const char* ext : {".labels.json", ".gt.json"}) {
    const std::string e(ext);
    if (name.size() > e.size() && name.compare(name.size() - e.size(), e.size(), e) == 0) {
      name.resize(name.size() - e.size());
      break;
    }
  }
  return (p.parent_path() / name).string();
}

std::string mm(double metres, int decimals = 2) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(decimals) << metres * 1000.0;
  return o.str();
}

void appendHistogram(std::ostringstream& o, const char* title, const Histogram& h) {
  o << title << " (mm):\n";
  const int peak = h.counts.empty() ? 0 : *std::max_element(h.counts.begin(), h.counts.end());
  for (std::size_t i = 0; i < h.counts.size(); ++i) {
    const double a = h.lo + h.binWidth() * static_cast<double>(i), b = a + h.binWidth();
    const int bar = peak > 0 ? (h.counts[i] * kHistogramBarWidth + peak - 1) / peak : 0;
    o << "  " << std::setw(7) << mm(a) << " - " << std::setw(7) << mm(b) << " | " << std::setw(4) << h.counts[i] << " "
      << std::string(static_cast<std::size_t>(bar), '#') << "\n";
  }
}

}  // namespace

std::vector<PeduncleSample> peduncleSamplesFromGroundTruth(const GroundTruth& gt, const std::string& file) {
  std::vector<PeduncleSample> out;
  for (const auto& t : gt.targets) {
    PeduncleSample s;
    s.file = file;
    s.target = t.id;
    s.width_m = 2.0 * t.peduncle_radius_m;
    const bool top_given = !t.fruit_top.isZero(0.0) || t.peduncle_centerline.empty();
    const Eigen::Vector3d top = top_given ? t.fruit_top : t.peduncle_centerline.front();
    s.distance_m = (t.cutting_point - top).norm();
    s.length_m = t.peduncle_length_m;
    s.bin = binForLength(s.length_m);
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<PeduncleSample> peduncleSamplesFromLabels(const CaptureLabels& labels, const std::string& file,
                                                      std::vector<std::string>* skipped) {
  std::vector<PeduncleSample> out;
  for (std::size_t i = 0; i < labels.targets.size(); ++i) {
    const LabelledTarget& t = labels.targets[i];
    std::string why;
    if (t.widths.empty())
      why = "no width measurement";
    else if (!t.cutting_point)
      why = "no cutting point";
    else if (!t.fruit_top && t.centerline.empty())
      why = "no fruit top";
    if (!why.empty()) {
      if (skipped) skipped->push_back(file + " target " + std::to_string(i) + ": " + why);
      continue;
    }
    PeduncleSample s;
    s.file = file;
    s.target = static_cast<int>(i);
    s.width_m = *t.meanWidth();
    const Eigen::Vector3d top = t.fruit_top ? t.fruit_top->position : t.centerline.front().position;
    s.distance_m = (t.cutting_point->position - top).norm();
    s.length_m = t.length();
    s.bin = s.length_m > 0 ? binForLength(s.length_m) : "";
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<std::string> datasetLabelFiles(const std::vector<std::string>& paths) {
  std::vector<std::string> found;
  for (const std::string& path : paths) {
    std::error_code ec;
    if (!fs::exists(path, ec)) throw InputError(path, "no such file or folder");
    if (fs::is_directory(path, ec)) {
      for (auto it = fs::recursive_directory_iterator(path, ec); it != fs::recursive_directory_iterator();
           it.increment(ec)) {
        if (ec) throw InputError(path, "cannot list folder: " + ec.message());
        if (hidden(it->path())) {
          if (it->is_directory(ec)) it.disable_recursion_pending();
          continue;
        }
        const std::string f = it->path().string();
        if (it->is_regular_file(ec) && (isLabelsFile(f) || isGroundTruthFile(f))) found.push_back(f);
      }
    } else {
      if (!isLabelsFile(path) && !isGroundTruthFile(path))
        throw InputError(path, "neither a labels file (*.labels.json) nor ground truth (*.gt.json)");
      found.push_back(path);
    }
  }
  std::set<std::string> labelled;
  for (const auto& f : found)
    if (isLabelsFile(f)) labelled.insert(sceneKey(f));
  std::vector<std::string> out;
  for (const auto& f : found)
    if (isLabelsFile(f) || !labelled.count(sceneKey(f))) out.push_back(f);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  if (out.empty()) {
    std::string joined;
    for (const auto& p : paths) joined += (joined.empty() ? "" : ", ") + p;
    throw InputError(joined, "holds no *.labels.json or *.gt.json file");
  }
  return out;
}

Histogram makeHistogram(const std::vector<double>& values, int bins) {
  Histogram h;
  if (values.empty() || bins < 1) return h;
  const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  h.lo = *lo;
  h.hi = *hi > *lo ? *hi : *lo + 1e-6;  // one value: a 1 um wide range
  h.counts.assign(static_cast<std::size_t>(bins), 0);
  for (double v : values) {
    int b = static_cast<int>((v - h.lo) / (h.hi - h.lo) * bins);
    ++h.counts[static_cast<std::size_t>(std::clamp(b, 0, bins - 1))];
  }
  return h;
}

StatsFit fitStats(std::vector<PeduncleSample> samples, const std::string& origin, const StatsFitParams& params) {
  const std::size_t n = samples.size();
  if (n < 2)
    throw InputError(origin, "has " + std::to_string(n) +
                                 " usable peduncle(s); fitting a mean and a standard deviation needs at least 2");
  StatsFit fit;
  std::vector<double> w, d, len;
  for (const auto& s : samples) {
    w.push_back(s.width_m);
    d.push_back(s.distance_m);
    if (s.length_m > 0) len.push_back(s.length_m);
    if (s.bin == "short")
      ++fit.short_count;
    else if (s.bin == "medium")
      ++fit.medium_count;
    else if (s.bin == "long")
      ++fit.long_count;
    else
      ++fit.unbinned_count;
  }
  auto meanSd = [&](const std::vector<double>& v, double& mean, double& sd) {
    mean = 0;
    for (double x : v) mean += x;
    mean /= static_cast<double>(v.size());
    double ss = 0;
    for (double x : v) ss += (x - mean) * (x - mean);
    sd = std::sqrt(ss / static_cast<double>(v.size() - 1));
  };
  meanSd(w, fit.stats.mu_w, fit.stats.sigma_w);
  meanSd(d, fit.stats.mu_d, fit.stats.sigma_d);
  if (!(fit.stats.sigma_w > 0) || !(fit.stats.sigma_d > 0))
    throw InputError(origin,
                     "all peduncles have the same width or distance: a standard deviation of zero "
                     "cannot be used in eq. (1)");
  fit.stats.samples = static_cast<int>(n);
  fit.length_samples = static_cast<int>(len.size());
  if (len.size() >= 2) {
    std::vector<double> half;
    for (double l : len) half.push_back(l / 2);
    meanSd(half, fit.mu_half_length, fit.sigma_half_length);
  }
  fit.width_hist = makeHistogram(w, params.histogram_bins);
  fit.distance_hist = makeHistogram(d, params.histogram_bins);
  fit.length_hist = makeHistogram(len, params.histogram_bins);
  fit.samples = std::move(samples);
  return fit;
}

StatsFit fitStatsFromDataset(const std::vector<std::string>& paths, const StatsFitParams& params) {
  const std::vector<std::string> files = datasetLabelFiles(paths);
  std::vector<PeduncleSample> samples;
  std::vector<std::string> skipped;
  int label_files = 0, gt_files = 0;
  for (const auto& f : files) {
    std::vector<PeduncleSample> some;
    if (isLabelsFile(f)) {
      some = peduncleSamplesFromLabels(loadLabels(f), f, &skipped);
      ++label_files;
    } else {
      some = peduncleSamplesFromGroundTruth(loadGroundTruth(f), f);
      ++gt_files;
    }
    samples.insert(samples.end(), some.begin(), some.end());
  }
  std::string origin;
  for (const auto& p : paths) origin += (origin.empty() ? "" : ", ") + p;
  StatsFit fit = fitStats(std::move(samples), origin, params);
  fit.files = files;
  fit.skipped = std::move(skipped);
  fit.stats.source = "cutpoint fit-stats: " + std::to_string(fit.stats.samples) + " peduncles from " +
                     std::to_string(label_files) + " labels and " + std::to_string(gt_files) +
                     " ground-truth files in " + origin;
  return fit;
}

std::string statsFitReport(const StatsFit& fit, bool histograms) {
  std::ostringstream o;
  const PeduncleStats& s = fit.stats;
  o << "Fitted from " << s.samples << " peduncles in " << fit.files.size() << " files\n"
    << "  width    w: mu_w = " << mm(s.mu_w) << " mm, sigma_w = " << mm(s.sigma_w) << " mm\n"
    << "  distance d: mu_d = " << mm(s.mu_d) << " mm, sigma_d = " << mm(s.sigma_d)
    << " mm  (fruit top to cutting point)\n";
  if (fit.length_samples >= 2)
    o << "  half-length (for comparison, " << fit.length_samples << " centrelines): mean " << mm(fit.mu_half_length)
      << " mm, sd " << mm(fit.sigma_half_length) << " mm\n";
  o << "Peduncles per length bin (Table 1): short (11-23 mm) " << fit.short_count << ", medium (23-26 mm) "
    << fit.medium_count << ", long (27-42 mm) " << fit.long_count << ", outside or unknown " << fit.unbinned_count
    << "\n";
  if (!fit.skipped.empty()) {
    o << "Skipped " << fit.skipped.size() << " incomplete labelled target(s):\n";
    for (const auto& why : fit.skipped) o << "  " << why << "\n";
  }
  if (histograms) {
    appendHistogram(o, "Width w", fit.width_hist);
    appendHistogram(o, "Distance d", fit.distance_hist);
    if (!fit.length_hist.counts.empty()) appendHistogram(o, "Peduncle length", fit.length_hist);
  }
  return o.str();
}

}  // namespace cutpoint
