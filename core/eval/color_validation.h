// Scoring a colour model on labelled samples, and k-fold cross-validation of
// SVM training (k-fold accuracy and the confusion matrix), so a model is
// judged on samples it was not trained on.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "cutpoint/pipeline/color_model.h"

namespace cutpoint {

struct ConfusionMatrix {
  std::size_t tomato_as_tomato = 0, tomato_as_background = 0;
  std::size_t background_as_tomato = 0, background_as_background = 0;

  std::size_t total() const {
    return tomato_as_tomato + tomato_as_background + background_as_tomato + background_as_background;
  }
  std::size_t tomatoes() const { return tomato_as_tomato + tomato_as_background; }
  std::size_t backgrounds() const { return background_as_tomato + background_as_background; }
  double accuracy() const;
  double majorityRate() const;  // accuracy of always answering the larger class
  double tomatoRecall() const;
  double backgroundRecall() const;
  double balancedAccuracy() const;  // mean of the two recalls; 0.5 for any constant answer
  ConfusionMatrix& operator+=(const ConfusionMatrix& o);
};

// Exact SVM decisions (predictExact), each distinct colour asked once.
ConfusionMatrix scoreColorModel(const ColorModel& model, const std::vector<ColorSample>& samples);

struct CrossValidation {
  int folds = 0;
  ConfusionMatrix confusion;  // summed over the held-out folds
  std::vector<double> fold_accuracy;
};
// Shuffles with `seed`, splits into `folds` nearly equal parts, trains on all
// but one and scores the one left out. std::invalid_argument if folds < 2 or
// a training part lacks a class.
CrossValidation crossValidate(const std::vector<ColorSample>& samples, const SvmTrainParams& params, int folds,
                              std::uint64_t seed);

// "             predicted tomato  predicted background" table plus rates.
std::string confusionText(const ConfusionMatrix& m);

}  // namespace cutpoint
