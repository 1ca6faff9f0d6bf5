// Step 2's colour classifier (paper 3.2): an RGB SVM (cv::ml::SVM, RGB in
// 0..255, class 1 = tomato; SPEC "Colour model"). Decisions are cached on a
// coarse RGB grid so classifying a frame costs a table look-up per voxel.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "cutpoint/io/cloud.h"

namespace cutpoint {

struct ColourSample {
  Rgb rgb;
  bool tomato;
};

struct SvmTrainParams {
  double c = 10.0;      // soft-margin penalty
  double gamma = 1e-4;  // RBF kernel width, in (0..255 RGB)^-2 units
  int max_iterations = 2000;
};

class ColourModel {
 public:
  ColourModel();
  ~ColourModel();
  ColourModel(const ColourModel&);
  ColourModel& operator=(const ColourModel&);

  static ColourModel load(const std::string& file, int lut_bits);  // throws InputError
  static ColourModel train(const std::vector<ColourSample>& samples, const SvmTrainParams& params, int lut_bits);
  void save(const std::string& file) const;  // atomic

  bool isTomato(const Rgb& rgb) const;      // cached decision
  bool predictExact(const Rgb& rgb) const;  // straight from the SVM
  bool valid() const;

 private:
  void buildLut(int bits);
  struct Impl;
  // Shared by load() and train(): wraps a trained SVM and builds the cache.
  static ColourModel fromImpl(std::shared_ptr<const Impl> impl, int lut_bits);
  std::shared_ptr<const Impl> impl_;  // immutable once built: cheap to copy, thread safe
  std::vector<std::uint8_t> lut_;
  int lut_bits_ = 0;
};

}  // namespace cutpoint
