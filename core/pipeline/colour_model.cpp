#include "cutpoint/pipeline/colour_model.h"

#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>

#include "cutpoint/io/atomic_file.h"
#include "cutpoint/io/errors.h"

namespace cutpoint {

struct ColourModel::Impl {
  cv::Ptr<cv::ml::SVM> svm;
};

ColourModel ColourModel::fromImpl(std::shared_ptr<const Impl> impl, int lut_bits) {
  ColourModel m;
  m.impl_ = std::move(impl);
  m.buildLut(lut_bits);
  return m;
}

ColourModel::ColourModel() = default;
ColourModel::~ColourModel() = default;
ColourModel::ColourModel(const ColourModel&) = default;
ColourModel& ColourModel::operator=(const ColourModel&) = default;

bool ColourModel::valid() const { return impl_ && impl_->svm && impl_->svm->isTrained(); }

ColourModel ColourModel::load(const std::string& file, int lut_bits) {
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

ColourModel ColourModel::train(const std::vector<ColourSample>& samples, const SvmTrainParams& p, int lut_bits) {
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

void ColourModel::save(const std::string& file) const {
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

bool ColourModel::predictExact(const Rgb& rgb) const {
  if (!valid()) return false;
  cv::Mat x(1, 3, CV_32F);
  for (int c = 0; c < 3; ++c) x.at<float>(0, c) = rgb[c];
  return impl_->svm->predict(x) > 0.5f;
}

void ColourModel::buildLut(int bits) {
  lut_bits_ = bits;
  lut_.clear();
  if (bits <= 0 || !valid()) return;
  const int n = 1 << bits;
  const float step = 256.f / static_cast<float>(n);
  cv::Mat x(n * n * n, 3, CV_32F);
  int row = 0;
  for (int r = 0; r < n; ++r)
    for (int g = 0; g < n; ++g)
      for (int b = 0; b < n; ++b, ++row) {
        x.at<float>(row, 0) = (r + 0.5f) * step;
        x.at<float>(row, 1) = (g + 0.5f) * step;
        x.at<float>(row, 2) = (b + 0.5f) * step;
      }
  cv::Mat out;
  impl_->svm->predict(x, out);
  lut_.resize(static_cast<std::size_t>(n) * n * n);
  for (int i = 0; i < out.rows; ++i) lut_[i] = out.at<float>(i) > 0.5f ? 1 : 0;
}

bool ColourModel::isTomato(const Rgb& rgb) const {
  if (lut_.empty()) return predictExact(rgb);
  const int shift = 8 - lut_bits_;
  const std::size_t i = (static_cast<std::size_t>(rgb[0] >> shift) << (2 * lut_bits_)) |
                        (static_cast<std::size_t>(rgb[1] >> shift) << lut_bits_) |
                        static_cast<std::size_t>(rgb[2] >> shift);
  return lut_[i] != 0;
}

}  // namespace cutpoint
