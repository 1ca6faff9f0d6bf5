// Refitting the statistics of eq. (1) from labelled peduncles:
// w = peduncle width, d = distance from the fruit top to the cutting point
// (as d(n) in the paper: straight-line distance, what the detector measures),
// from `*.labels.json` and `*.gt.json` files alike (docs/format.md "Ground truth").
#pragma once
#include <string>
#include <vector>

#include "cutpoint/io/ground_truth.h"
#include "cutpoint/labels/annotation.h"
#include "cutpoint/pipeline/peduncle_stats.h"

namespace cutpoint {

// One peduncle's measurements, metres.
struct PeduncleSample {
  std::string file;  // labels or gt file it came from
  int target = 0;
  double width_m = 0;     // gt: 2 * peduncle_radius_m; labels: mean of its width measurements
  double distance_m = 0;  // |cutting point - fruit top|
  double length_m = 0;    // centreline arc length (0 if unknown)
  std::string bin;        // Table 1 bin of the length ("" outside 11-42 mm or unknown)
};

struct Histogram {
  double lo = 0, hi = 0;    // range of the bins, metres
  std::vector<int> counts;  // equal-width bins over [lo, hi]
  double binWidth() const { return counts.empty() ? 0.0 : (hi - lo) / static_cast<double>(counts.size()); }
};

struct StatsFitParams {
  int histogram_bins = 10;
};

struct StatsFit {
  PeduncleStats stats;  // sample (n - 1) standard deviations
  // For comparison with d: half the centreline length (the paper's second
  // criterion speaks of "the half-length of the peduncle"); d equals it only
  // when the fruit top is the peduncle's fruit end and the peduncle is straight.
  double mu_half_length = 0, sigma_half_length = 0;  // 0 with fewer than 2 lengths
  int length_samples = 0;
  std::vector<PeduncleSample> samples;
  Histogram width_hist, distance_hist, length_hist;
  int short_count = 0, medium_count = 0, long_count = 0, unbinned_count = 0;
  std::vector<std::string> files;    // files that were read
  std::vector<std::string> skipped;  // "file target N: why", for the report
};

// The peduncles of one file. A gt target's fruit top of exactly (0, 0, 0)
// means "not given" and falls back to the centreline's first point; a labels
// target that lacks widths, a cutting point or a fruit top / centreline start
// is skipped with its reason appended to `skipped`.
std::vector<PeduncleSample> peduncleSamplesFromGroundTruth(const GroundTruth& gt, const std::string& file);
std::vector<PeduncleSample> peduncleSamplesFromLabels(const CaptureLabels& labels, const std::string& file,
                                                      std::vector<std::string>* skipped = nullptr);

// Every `*.labels.json` and `*.gt.json` under `paths` (folders are searched
// recursively, hidden files and folders skipped; files are taken as given),
// sorted. A capture with both keeps only its labels: what a person measured
// wins over what a generator or older annotation wrote. InputError if a path
// does not exist or nothing is found.
std::vector<std::string> datasetLabelFiles(const std::vector<std::string>& paths);

Histogram makeHistogram(const std::vector<double>& values, int bins);
// Mean and sample standard deviation; InputError(origin, ...) if fewer than
// 2 samples or a spread of zero (eq. 1 divides by it).
StatsFit fitStats(std::vector<PeduncleSample> samples, const std::string& origin, const StatsFitParams& params = {});
StatsFit fitStatsFromDataset(const std::vector<std::string>& paths, const StatsFitParams& params = {});

// Human-readable report: the fit in mm, per-bin counts, and (if `histograms`)
// text histograms of width, distance and length.
std::string statsFitReport(const StatsFit& fit, bool histograms);

}  // namespace cutpoint
