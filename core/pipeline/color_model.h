// Step 2's colour classifier (paper 3.2): an RGB SVM (cv::ml::SVM, RGB in
// 0..255, class 1 = tomato; docs/format.md "Statistics and colour model").
// Decisions are cached on a
// coarse RGB grid so classifying a frame costs a table look-up per voxel.
// A cell is decided the first time a colour in it is asked for (a frame
// asks for a few hundred of the 2^15 cells), with the SVM at the cell's
// centre, so loading a model costs no predictions and the decisions are
// those of the whole table built at once. The whole table, saved beside the
// model (`<model>.lut`), is read at load instead: a fresh process's first
// batch of predictions cost 3 ms, the rest of the colour step 0.05.
#pragma once
#include <cstdint>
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

  // Also reads `file`.lut when it holds the decided table for this model
  // file's bytes and `lut_bits` (a fresh process then predicts nothing); a
  // table for another model or grid is passed over, a malformed one is an
  // InputError.
  static ColorModel load(const std::string& file, int lut_bits);  // throws InputError
  static ColorModel train(const std::vector<ColorSample>& samples, const SvmTrainParams& params, int lut_bits);
  // Atomic; writes `file`.lut beside it, the table at the default config's
  // color_lut_bits.
  void save(const std::string& file) const;
  // Decides every cell and writes the table for `model_file` (as it is on
  // disk) to `model_file`.lut, atomically.
  void writeLut(const std::string& model_file) const;
  std::size_t decidedCells() const;  // cells of the table decided so far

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
  // writeLut with the model file's bytes at hand (save has just written them).
  void writeLutFor(const std::string& model_file, const std::string& model_bytes) const;
  struct Impl;
  struct Lut;
  // Shared by load() and train(): wraps a trained SVM and builds the cache.
  static ColorModel fromImpl(std::shared_ptr<const Impl> impl, int lut_bits);
  std::shared_ptr<const Impl> impl_;  // immutable once built: cheap to copy, thread safe
  std::shared_ptr<Lut> lut_;          // shared by copies (same SVM, same decisions); cells filled atomically
  int lut_bits_ = 0;
};

}  // namespace cutpoint
