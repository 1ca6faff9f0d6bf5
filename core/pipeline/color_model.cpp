#include "cutpoint/pipeline/color_model.h"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>

#include "cutpoint/io/atomic_file.h"
#include "cutpoint/io/errors.h"
#include "cutpoint/pipeline/config.h"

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

namespace {

constexpr const char* kLutMagic = "cutpoint-color-lut";
constexpr int kLutVersion = 1;

// FNV-1a, 64 bits: ties a table to the exact bytes of its model file.
std::uint64_t fingerprint(const std::string& bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
  return h;
}

std::string lutHeader(int bits, std::uint64_t model_fingerprint) {
  char line[96];
  std::snprintf(line, sizeof line, "%s %d %d %016llx\n", kLutMagic, kLutVersion, bits,
                static_cast<unsigned long long>(model_fingerprint));
  return line;
}

}  // namespace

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
  ColorModel m = fromImpl(std::make_shared<const Impl>(Impl{svm}), lut_bits);
  const std::string lut_file = file + ".lut";
  if (!m.lut_ || !std::filesystem::is_regular_file(lut_file, ec)) return m;
  const std::string table = readFileText(lut_file);
  const std::size_t eol = table.find('\n');
  if (table.compare(0, std::string(kLutMagic).size(), kLutMagic) != 0 || eol == std::string::npos)
    throw InputError(lut_file, "not a cutpoint colour look-up table");
  if (table.substr(0, eol + 1) != lutHeader(lut_bits, fingerprint(readFileText(file))))
    return m;  // made for another model file or grid: decide cells as they come
  if (table.size() - (eol + 1) != (m.lut_->size + 7) / 8)
    throw InputError(lut_file, "colour look-up table of the wrong size (" + std::to_string(table.size() - eol - 1) +
                                   " bytes after the header, " + std::to_string((m.lut_->size + 7) / 8) + " expected)");
  const unsigned char* bits = reinterpret_cast<const unsigned char*>(table.data() + eol + 1);
  for (std::size_t c = 0; c < m.lut_->size; ++c)
    m.lut_->cells[c].store((bits[c / 8] >> (c % 8)) & 1u ? 2 : 1, std::memory_order_relaxed);
  return m;
}

void ColorModel::writeLut(const std::string& model_file) const { writeLutFor(model_file, readFileText(model_file)); }

void ColorModel::writeLutFor(const std::string& model_file, const std::string& model_bytes) const {
  if (!lut_) throw InputError(model_file, "no look-up table to write (colour_lut_bits is 0)");
  std::vector<std::size_t> all(lut_->size);
  for (std::size_t c = 0; c < all.size(); ++c) all[c] = c;
  decideCells(all);
  std::string table = lutHeader(lut_bits_, fingerprint(model_bytes));
  std::string bits((lut_->size + 7) / 8, '\0');
  for (std::size_t c = 0; c < lut_->size; ++c)
    if (lut_->cells[c].load(std::memory_order_acquire) == 2)
      bits[c / 8] = static_cast<char>(bits[c / 8] | (1 << (c % 8)));
  writeFileAtomic(model_file + ".lut", table + bits);
}

std::size_t ColorModel::decidedCells() const {
  if (!lut_) return 0;
  std::size_t n = 0;
  for (std::size_t c = 0; c < lut_->size; ++c) n += lut_->cells[c].load(std::memory_order_relaxed) != 0 ? 1 : 0;
  return n;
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
  const std::string bytes = readFileText(tmp);
  writeFileAtomic(file, bytes);
  std::filesystem::remove(tmp);
  fromImpl(impl_, DetectorConfig{}.color_lut_bits).writeLutFor(file, bytes);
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
