#include "cutpoint/pipeline/color_model.h"

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <mutex>
#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>

#include "cutpoint/io/atomic_file.h"
#include "cutpoint/io/errors.h"

namespace cutpoint {

struct ColorModel::Impl {
  cv::Ptr<cv::ml::SVM> svm;
};

// 0 = not decided yet, 1 = not tomato, 2 = tomato. Readers never block;
// cells are decided under `fill` so each is predicted once.
struct ColorModel::Lut {
  explicit Lut(std::size_t n) : cells(new std::atomic<std::uint8_t>[n]), size(n) {
    for (std::size_t i = 0; i < n; ++i) cells[i].store(0, std::memory_order_relaxed);
  }
  std::unique_ptr<std::atomic<std::uint8_t>[]> cells;
  std::size_t size;
  std::mutex fill;
};

ColorModel ColorModel::fromImpl(std::shared_ptr<const Impl> impl, int lut_bits) {
  ColorModel m;
  m.impl_ = std::move(impl);
  m.initLut(lut_bits);
  return m;
}

ColorModel::ColorModel() = default;
ColorModel::~ColorModel() = default;
ColorModel::ColorModel(const ColorModel&) = default;
ColorModel& ColorModel::operator=(const ColorModel&) = default;

bool ColorModel::valid() const { return impl_ && impl_->svm && impl_->svm->isTrained(); }

ColorModel ColorModel::load(const std::string& file, int lut_bits) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) throw InputError(file, "no such SVM model file");
  cv::Ptr<cv::ml::SVM> svm;
  try {
    svm = cv::ml::SVM::load(file);
  } catch (const cv::Exception& e) {
    throw InputError(file, std::string("not a readable OpenCV SVM model: ") + e.err);
  }
  if (!svm || !svm->isTrained()) throw InputError(file, "not a trained OpenCV SVM model");
  if (svm->getVarCount() != 3) throw InputError(file, "SVM must take 3 inputs (R, G, B)");
  return fromImpl(std::make_shared<const Impl>(Impl{svm}), lut_bits);
}

ColorModel ColorModel::train(const std::vector<ColorSample>& samples, const SvmTrainParams& p, int lut_bits) {
  int positives = 0;
  for (const auto& s : samples) positives += s.tomato ? 1 : 0;
  if (positives == 0 || positives == static_cast<int>(samples.size()))
    throw std::invalid_argument("SVM training needs samples of both classes");
  cv::Mat x(static_cast<int>(samples.size()), 3, CV_32F);
  cv::Mat y(static_cast<int>(samples.size()), 1, CV_32S);
  for (int i = 0; i < x.rows; ++i) {
    for (int c = 0; c < 3; ++c) x.at<float>(i, c) = samples[i].rgb[c];
    y.at<int>(i) = samples[i].tomato ? 1 : 0;
  }
  auto svm = cv::ml::SVM::create();
  svm->setType(cv::ml::SVM::C_SVC);
  svm->setKernel(cv::ml::SVM::RBF);
  svm->setC(p.c);
  svm->setGamma(p.gamma);
  svm->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS, p.max_iterations, 1e-6));
  svm->train(cv::ml::TrainData::create(x, cv::ml::ROW_SAMPLE, y));
  return fromImpl(std::make_shared<const Impl>(Impl{svm}), lut_bits);
}

void ColorModel::save(const std::string& file) const {
  if (!valid()) throw InputError(file, "no trained SVM to save");
  // OpenCV writes by file name; write beside the target, then rename, so a
  // failure never leaves a half-written model.
  const std::string ext = std::filesystem::path(file).extension().string();
  const std::string tmp = file + ".tmp" + (ext.empty() ? ".yml" : ext);
  try {
    impl_->svm->save(tmp);
  } catch (const cv::Exception& e) {
    std::filesystem::remove(tmp);
    throw InputError(file, std::string("cannot write SVM model: ") + e.err);
  }
  writeFileAtomic(file, readFileText(tmp));
  std::filesystem::remove(tmp);
}

bool ColorModel::predictExact(const Rgb& rgb) const {
  if (!valid()) return false;
  cv::Mat x(1, 3, CV_32F);
  for (int c = 0; c < 3; ++c) x.at<float>(0, c) = rgb[c];
  return impl_->svm->predict(x) > 0.5f;
}

void ColorModel::initLut(int bits) {
  lut_bits_ = bits;
  lut_.reset();
  if (bits <= 0 || !valid()) return;
  lut_ = std::make_shared<Lut>(std::size_t(1) << (3 * bits));
}

void ColorModel::decideCells(const std::vector<std::size_t>& cells) const {
  std::lock_guard<std::mutex> lock(lut_->fill);
  std::vector<std::size_t> todo;
  for (std::size_t c : cells)
    if (lut_->cells[c].load(std::memory_order_relaxed) == 0) todo.push_back(c);
  if (todo.empty()) return;
  const int n = 1 << lut_bits_;
  const float step = 256.f / static_cast<float>(n);
  cv::Mat x(static_cast<int>(todo.size()), 3, CV_32F);
  for (int row = 0; row < x.rows; ++row) {
    const std::size_t c = todo[row];
    const int r = static_cast<int>(c >> (2 * lut_bits_)), g = static_cast<int>((c >> lut_bits_) & (n - 1)),
              b = static_cast<int>(c & (n - 1));
    x.at<float>(row, 0) = (static_cast<float>(r) + 0.5f) * step;  // the cell's centre
    x.at<float>(row, 1) = (static_cast<float>(g) + 0.5f) * step;
    x.at<float>(row, 2) = (static_cast<float>(b) + 0.5f) * step;
  }
  cv::Mat out;
  impl_->svm->predict(x, out);
  for (int row = 0; row < out.rows; ++row)
    lut_->cells[todo[row]].store(out.at<float>(row) > 0.5f ? 2 : 1, std::memory_order_release);
}

bool ColorModel::isTomato(const Rgb& rgb) const {
  if (!lut_) return predictExact(rgb);
  const std::size_t cell = cellOf(rgb, lut_bits_);
  std::uint8_t d = lut_->cells[cell].load(std::memory_order_acquire);
  if (d == 0) {
    decideCells({cell});
    d = lut_->cells[cell].load(std::memory_order_acquire);
  }
  return d == 2;
}

void ColorModel::classify(const Rgb* colors, std::size_t n, std::uint8_t* out) const {
  if (!lut_) {
    for (std::size_t i = 0; i < n; ++i) out[i] = predictExact(colors[i]) ? 1 : 0;
    return;
  }
  // The bits in a local: stores to `out` (bytes) may alias the model's
  // members, so a member would be reloaded for every voxel.
  const int bits = lut_bits_;
  const auto cell = [bits](const Rgb& rgb) { return cellOf(rgb, bits); };
  const std::atomic<std::uint8_t>* cells = lut_->cells.get();
  // Cells not decided yet are predicted once each, in ascending order, and
  // only their voxels looked up again. A table marks the cells taken: a
  // cold run asks for tens of thousands of voxels' cells, a few hundred
  // distinct ones, and sorting them all cost more than the detection.
  std::vector<std::size_t> pending, unknown;
  std::vector<std::uint8_t> asked;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t c = cell(colors[i]);
    const std::uint8_t d = cells[c].load(std::memory_order_acquire);
    out[i] = d == 2;
    if (d != 0) continue;
    pending.push_back(i);
    if (asked.empty()) asked.assign(lut_->size, 0);
    if (!asked[c]) {
      asked[c] = 1;
      unknown.push_back(c);
    }
  }
  if (pending.empty()) return;
  std::sort(unknown.begin(), unknown.end());
  decideCells(unknown);
  for (std::size_t i : pending) out[i] = cells[cell(colors[i])].load(std::memory_order_acquire) == 2;
}

}  // namespace cutpoint
