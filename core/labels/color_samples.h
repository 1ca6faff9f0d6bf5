// Colour samples for the SVM of step 2, gathered from:
//  - a `*.labels.json`'s colour samples (point indices) and its capture;
//  - the per-point `label` field of generated clouds (core/synth):
//    2 = ripe fruit -> tomato, everything else -> background unless skipped
//    (4 = unripe fruit is background by default: the paper's SVM separates
//    harvestable tomato colour from the rest);
//  - label images beside colour images, as in the real frames
//    (`color.png` + `label.png`, uint8 organ labels: 2 = fruit -> tomato,
//    every other pixel that has colour -> background).
// Sampling is seeded and capped per class, because SVM training is O(n^2).
#pragma once
#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "cutpoint/io/cloud.h"
#include "cutpoint/labels/annotation.h"
#include "cutpoint/pipeline/color_model.h"

namespace cutpoint {

struct PointLabelClasses {  // generated clouds' per-point labels
  std::vector<int> tomato{2};
  std::vector<int> skip{};  // neither class; every other label is background
};
struct LabelImageClasses {  // label.png beside color.png
  std::vector<int> tomato{2};
  std::vector<int> skip{};
};

// What the harvester wants as "tomato": ripe fruit. Off (-1), every sample
// labelled fruit is tomato; else only those with R - max(G, B) at least
// this (0..255), and the other fruit samples are background (unripe fruit
// must not grow a cluster). On the real frames 40 keeps 81 % of the fruit
// pixels of the ripe frame (20230628_p5) and 20 % of a green one
// (20230525_p7), against 1 to 2 % of leaf and stem pixels.
struct RipeRule {
  int min_red_excess = -1;
  bool enabled() const { return min_red_excess >= 0; }
  bool ripe(const Rgb& c) const { return !enabled() || int(c[0]) - std::max(int(c[1]), int(c[2])) >= min_red_excess; }
};

struct GatherOptions {
  PointLabelClasses point_classes;
  LabelImageClasses image_classes;
  RipeRule ripe;
  std::size_t max_per_source_per_class = 50000;  // 0 = keep all; bounds memory on big datasets
  std::uint64_t seed = 1;
};

struct SampleSource {
  std::string file;
  std::string kind;                        // "labels", "point labels", "label image"
  std::size_t tomato = 0, background = 0;  // after the per-source cap
};

struct GatheredSamples {
  std::vector<ColorSample> samples;
  std::vector<SampleSource> sources;
  std::vector<std::string> notes;  // inputs that gave no samples, and why
};

std::vector<ColorSample> colorSamplesFromLabels(const CaptureLabels& labels, const Cloud& cloud,
                                                const std::string& origin);  // InputError if indices misfit
std::vector<ColorSample> samplesFromPointLabels(const Cloud& cloud, const PointLabelClasses& classes);
// Pixels of `color_file` (RGB or RGBA; alpha 0 = no colour) labelled by
// `label_file` (8-bit single channel of the same size).
std::vector<ColorSample> samplesFromLabelImage(const std::string& color_file, const std::string& label_file,
                                               const LabelImageClasses& classes);
// "dir/color.png" -> "dir/label.png", "x_color.png" -> "x_label.png"; "" if the name has no "color".
std::string labelImageFor(const std::string& color_file);

// At most `max_per_class` of each class, drawn without replacement with
// `seed` (all of a class that has fewer); original order otherwise kept.
std::vector<ColorSample> subsamplePerClass(const std::vector<ColorSample>& samples, std::size_t max_per_class,
                                           std::uint64_t seed);
// Deterministic Fisher-Yates with mt19937_64 (std::shuffle's output is not
// fixed by the standard).
void shuffleSamples(std::vector<ColorSample>& samples, std::uint64_t seed);

// Every source under `paths` (folders recursively, hidden entries skipped).
// A capture whose labels file has colour samples uses those, not its point
// labels. InputError if a path is missing or nothing yields a sample.
GatheredSamples gatherColorSamples(const std::vector<std::string>& paths, const GatherOptions& options = {});

}  // namespace cutpoint
