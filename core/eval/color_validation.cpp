#include "cutpoint/eval/color_validation.h"

#include <algorithm>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "cutpoint/labels/color_samples.h"

namespace cutpoint {

namespace {
double ratio(std::size_t a, std::size_t b) { return b ? static_cast<double>(a) / static_cast<double>(b) : 0.0; }
constexpr std::size_t kRgbColors = std::size_t{1} << 24;
}  // namespace

double ConfusionMatrix::accuracy() const { return ratio(tomato_as_tomato + background_as_background, total()); }
double ConfusionMatrix::majorityRate() const { return ratio(std::max(tomatoes(), backgrounds()), total()); }
double ConfusionMatrix::tomatoRecall() const { return ratio(tomato_as_tomato, tomatoes()); }
double ConfusionMatrix::backgroundRecall() const { return ratio(background_as_background, backgrounds()); }
double ConfusionMatrix::balancedAccuracy() const { return 0.5 * (tomatoRecall() + backgroundRecall()); }

ConfusionMatrix& ConfusionMatrix::operator+=(const ConfusionMatrix& o) {
  tomato_as_tomato += o.tomato_as_tomato;
  tomato_as_background += o.tomato_as_background;
  background_as_tomato += o.background_as_tomato;
  background_as_background += o.background_as_background;
  return *this;
}

ConfusionMatrix scoreColorModel(const ColorModel& model, const std::vector<ColorSample>& samples) {
  // A frame has ~10^6 pixels but far fewer distinct colours; ask each once.
  std::vector<std::int8_t> decided(samples.size() > 4096 ? kRgbColors : 0, -1);
  ConfusionMatrix m;
  for (const auto& s : samples) {
    bool tomato;
    if (decided.empty()) {
      tomato = model.predictExact(s.rgb);
    } else {
      const std::size_t key = (std::size_t{s.rgb[0]} << 16) | (std::size_t{s.rgb[1]} << 8) | s.rgb[2];
      if (decided[key] < 0) decided[key] = model.predictExact(s.rgb) ? 1 : 0;
      tomato = decided[key] == 1;
    }
    if (s.tomato)
      (tomato ? m.tomato_as_tomato : m.tomato_as_background)++;
    else
      (tomato ? m.background_as_tomato : m.background_as_background)++;
  }
  return m;
}

CrossValidation crossValidate(const std::vector<ColorSample>& samples, const SvmTrainParams& params, int folds,
                              std::uint64_t seed) {
  if (folds < 2) throw std::invalid_argument("cross-validation needs at least 2 folds");
  if (samples.size() < static_cast<std::size_t>(folds)) throw std::invalid_argument("fewer samples than folds");
  std::vector<ColorSample> shuffled = samples;
  shuffleSamples(shuffled, seed);
  CrossValidation cv;
  cv.folds = folds;
  const std::size_t n = shuffled.size();
  for (int f = 0; f < folds; ++f) {
    const std::size_t lo = n * f / folds, hi = n * (f + 1) / folds;
    std::vector<ColorSample> train, test;
    train.reserve(n - (hi - lo));
    for (std::size_t i = 0; i < n; ++i) (i >= lo && i < hi ? test : train).push_back(shuffled[i]);
    const ColorModel model = ColorModel::train(train, params, 0);
    const ConfusionMatrix m = scoreColorModel(model, test);
    cv.fold_accuracy.push_back(m.accuracy());
    cv.confusion += m;
  }
  return cv;
}

std::string confusionText(const ConfusionMatrix& m) {
  std::ostringstream o;
  o << "                      predicted tomato  predicted background\n"
    << "  actual tomato       " << std::setw(16) << m.tomato_as_tomato << "  " << std::setw(20)
    << m.tomato_as_background << "\n"
    << "  actual background   " << std::setw(16) << m.background_as_tomato << "  " << std::setw(20)
    << m.background_as_background << "\n"
    << std::fixed << std::setprecision(2) << "  accuracy " << 100 * m.accuracy() << " % (majority class "
    << 100 * m.majorityRate() << " %), tomato recall " << 100 * m.tomatoRecall() << " %, background recall "
    << 100 * m.backgroundRecall() << " %, balanced " << 100 * m.balancedAccuracy() << " %\n";
  return o.str();
}

}  // namespace cutpoint
