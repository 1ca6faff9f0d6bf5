// Step 2's colour classifier (paper 3.2): an RGB SVM (cv::ml::SVM, RGB in
// 0..255, class 1 = tomato; docs/format.md "Statistics and colour model").
// Decisions are cached on a
// coarse RGB grid so classifying a frame costs a table look-up per voxel.
// A cell is decided the first time a colour in it is asked for (a frame
// asks for a few hundred of the 2^15 cells), with the SVM at the cell's
// centre, so loading a model costs no predictions and the decisions are
// those of the whole table built at once.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "cutpoint/io/cloud.h"

namespace cutpoint {

struct ColorSample {
  Rgb rgb;
  bool tomato;
  bool unripe_fruit = false;  // labelled fruit that the ripe rule made background
};

struct SvmTrainParams {
  double c = 10.0;      // soft-margin penalty
  double gamma = 1e-4;  // RBF kernel width, in (0..255 RGB)^-2 units
  int max_iterations = 2000;
};

class ColorModel {
 public:
  ColorModel();
  ~ColorModel();
  ColorModel(const ColorModel&);
  ColorModel& operator=(const ColorModel&);

  static ColorModel load(const std::string& file, int lut_bits);  // throws InputError
  static ColorModel train(const std::vector<ColorSample>& samples, const SvmTrainParams& params, int lut_bits);
  void save(const std::string& file) const;  // atomic

  bool isTomato(const Rgb& rgb) const;  // cached decision
  // isTomato() of n colours into out[0..n) (1 = tomato), with the cells not
  // yet decided predicted in one batch.
  void classify(const Rgb* colors, std::size_t n, std::uint8_t* out) const;
  bool predictExact(const Rgb& rgb) const;  // straight from the SVM
  bool valid() const;

 private:
  void initLut(int bits);
  // The look-up cell of `rgb` on a 2^bits grid per channel; `bits` is a
  // parameter so a hot loop can pass it from a local (see classify).
  static std::size_t cellOf(const Rgb& rgb, int bits) {
    const int shift = 8 - bits;
    return (static_cast<std::size_t>(rgb[0] >> shift) << (2 * bits)) |
           (static_cast<std::size_t>(rgb[1] >> shift) << bits) | static_cast<std::size_t>(rgb[2] >> shift);
  }
  void decideCells(const std::vector<std::size_t>& cells) const;
  struct Impl;
  struct Lut;
  // Shared by load() and train(): wraps a trained SVM and builds the cache.
  static ColorModel fromImpl(std::shared_ptr<const Impl> impl, int lut_bits);
  std::shared_ptr<const Impl> impl_;  // immutable once built: cheap to copy, thread safe
  std::shared_ptr<Lut> lut_;          // shared by copies (same SVM, same decisions); cells filled atomically
  int lut_bits_ = 0;
};

}  // namespace cutpoint
