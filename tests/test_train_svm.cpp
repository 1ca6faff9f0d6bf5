// Colour samples and SVM training (core/labels/color_samples.h, color_validation.h,
// `cutpoint train-svm`): sampling from each source kind, seeded balanced
// subsampling, k-fold scores, the command end to end, and an SVM trained on
// the real frames' fruit labels scored on a held-out frame next to the
// shipped default model.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <regex>

#include "cutpoint/eval/color_validation.h"
#include "cutpoint/io/atomic_file.h"
#include "cutpoint/io/cloud_writer.h"
#include "cutpoint/io/errors.h"
#include "cutpoint/labels/annotation.h"
#include "cutpoint/labels/color_samples.h"
#include "cutpoint/pipeline/color_model.h"

namespace fs = std::filesystem;
using namespace cutpoint;

namespace {

fs::path freshDir(const std::string& name) {
  fs::path dir = fs::temp_directory_path() / ("cutpoint_test_train_svm_" + std::to_string(getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::uint8_t clampByte(double v) { return static_cast<std::uint8_t>(std::clamp(v, 0.0, 255.0)); }

// Red tomatoes against green leaves and brown stems, with sensor-like noise.
std::vector<ColorSample> redVersusGreen(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 12.0);
  std::vector<ColorSample> out;
  for (int i = 0; i < n; ++i) {
    const bool tomato = i % 2 == 0;
    const double base[3][3] = {{190, 40, 30}, {70, 130, 50}, {110, 90, 60}};
    const double* b = tomato ? base[0] : base[1 + (i / 2) % 2];
    out.push_back(
        {Rgb{clampByte(b[0] + noise(rng)), clampByte(b[1] + noise(rng)), clampByte(b[2] + noise(rng))}, tomato});
  }
  return out;
}

std::size_t countTomato(const std::vector<ColorSample>& s) {
  return static_cast<std::size_t>(std::count_if(s.begin(), s.end(), [](const ColorSample& c) { return c.tomato; }));
}

int run(const std::string& args, std::string* out = nullptr, std::string* err = nullptr) {
  const fs::path base = fs::temp_directory_path() / ("train_svm_cli_" + std::to_string(getpid()));
  const std::string o = base.string() + ".out", e = base.string() + ".err";
  const int status =
      std::system((std::string(CUTPOINT_BIN_DIR) + "/cutpoint " + args + " > " + o + " 2> " + e).c_str());
  if (out) *out = readFileText(o);
  if (err) *err = readFileText(e);
  fs::remove(o);
  fs::remove(e);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// A generated-style cloud: per-point labels 2 (ripe fruit), 4 (unripe), 3 (leaf).
Cloud labelledCloud() {
  Cloud c;
  const std::vector<ColorSample> s = redVersusGreen(600, 5);
  for (std::size_t i = 0; i < s.size(); ++i) {
    c.points.push_back(Eigen::Vector3f(0.001f * static_cast<float>(i), 0, 0.5f));
    c.colors.push_back(s[i].rgb);
    c.labels.push_back(s[i].tomato ? 2 : (i % 3 == 0 ? 4 : 3));
  }
  c.width = static_cast<int>(c.size());
  return c;
}

}  // namespace

TEST(ColorSamples, SubsamplingIsCappedSeededAndKeepsOrder) {
  std::vector<ColorSample> all = redVersusGreen(1000, 1);
  all.resize(700);                                                     // 350 tomato, 350 other
  for (int i = 0; i < 300; ++i) all.push_back({Rgb{1, 2, 3}, false});  // 650 background
  const auto a = subsamplePerClass(all, 400, 7), b = subsamplePerClass(all, 400, 7), c = subsamplePerClass(all, 400, 8);
  EXPECT_EQ(countTomato(a), 350u);  // fewer than the cap: all kept
  EXPECT_EQ(a.size() - countTomato(a), 400u);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].rgb, b[i].rgb);
  bool differs = false;
  for (std::size_t i = 0; i < a.size() && i < c.size(); ++i) differs |= a[i].rgb != c[i].rgb;
  EXPECT_TRUE(differs) << "another seed draws other samples";
  EXPECT_EQ(subsamplePerClass(all, 0, 1).size(), all.size());  // 0 = no cap
  EXPECT_EQ(labelImageFor("d/color.png"), "d/label.png");
  EXPECT_EQ(labelImageFor("d/x.color.png"), "d/x.label.png");
  EXPECT_EQ(labelImageFor("d/x.png"), "");
}

TEST(ColorSamples, EverySourceKindIsRead) {
  const fs::path dir = freshDir("sources");
  // 1. A cloud with per-point labels.
  const Cloud cloud = labelledCloud();
  writePcd(cloud, (dir / "gen.pcd").string(), CloudFormat::PcdAscii);
  PointLabelClasses classes;
  const auto from_points = samplesFromPointLabels(cloud, classes);
  EXPECT_EQ(from_points.size(), 600u);
  EXPECT_EQ(countTomato(from_points), 300u);
  classes.skip = {4};
  EXPECT_EQ(samplesFromPointLabels(cloud, classes).size(), 600u - 100u);

  // 2. A colour image with a label image (alpha 0 = no colour).
  fs::create_directories(dir / "frame");
  cv::Mat color(4, 5, CV_8UC4, cv::Scalar(30, 40, 200, 255)), label(4, 5, CV_8UC1, cv::Scalar(3));
  label.at<std::uint8_t>(0, 0) = 2;
  label.at<std::uint8_t>(1, 1) = 2;
  color.at<cv::Vec4b>(3, 4) = cv::Vec4b(0, 0, 0, 0);
  cv::imwrite((dir / "frame" / "color.png").string(), color);
  cv::imwrite((dir / "frame" / "label.png").string(), label);
  const auto from_image =
      samplesFromLabelImage((dir / "frame" / "color.png").string(), (dir / "frame" / "label.png").string(), {});
  EXPECT_EQ(from_image.size(), 19u);
  EXPECT_EQ(countTomato(from_image), 2u);
  EXPECT_EQ(from_image[0].rgb, (Rgb{200, 40, 30}));  // BGR on disk, RGB in the sample

  // 3. A labels file whose colour samples name points of its capture.
  CaptureLabels labels;
  labels.capture = "labelled.pcd";
  labels.color_samples = {{0, SampleClass::Tomato}, {1, SampleClass::Background}, {2, SampleClass::Tomato}};
  writePcd(cloud, (dir / "labelled.pcd").string(), CloudFormat::PcdAscii);
  saveLabels(labels, (dir / "labelled.labels.json").string());

  const GatheredSamples g = gatherColorSamples({dir.string()});
  ASSERT_EQ(g.sources.size(), 3u);  // labelled.pcd's own point labels are not used twice
  std::size_t total = 0;
  for (const auto& s : g.sources) total += s.tomato + s.background;
  EXPECT_EQ(total, g.samples.size());
  EXPECT_EQ(g.samples.size(), 3u + 600u + 19u);
  EXPECT_EQ(countTomato(g.samples), 2u + 300u + 2u);

  EXPECT_THROW(gatherColorSamples({(dir / "missing").string()}), InputError);
  const fs::path empty = freshDir("empty");
  EXPECT_THROW(gatherColorSamples({empty.string()}), InputError);
  cv::imwrite((dir / "frame" / "label.png").string(), cv::Mat(3, 3, CV_8UC1, cv::Scalar(2)));
  EXPECT_THROW(gatherColorSamples({(dir / "frame").string()}), InputError);  // size mismatch
}

TEST(ColorValidation, KFoldOnSeparableColorsIsHighAndDeterministic) {
  const auto samples = redVersusGreen(800, 3);
  SvmTrainParams params;
  const CrossValidation a = crossValidate(samples, params, 5, 11);
  const CrossValidation b = crossValidate(samples, params, 5, 11);
  EXPECT_EQ(a.confusion.total(), samples.size());
  EXPECT_EQ(a.fold_accuracy.size(), 5u);
  EXPECT_GT(a.confusion.accuracy(), 0.97);
  EXPECT_EQ(a.confusion.tomato_as_background, b.confusion.tomato_as_background);
  EXPECT_EQ(a.confusion.background_as_tomato, b.confusion.background_as_tomato);
  EXPECT_THROW(crossValidate(samples, params, 1, 1), std::invalid_argument);
  ConfusionMatrix m;
  m.tomato_as_tomato = 8;
  m.tomato_as_background = 2;
  m.background_as_background = 85;
  m.background_as_tomato = 5;
  EXPECT_DOUBLE_EQ(m.accuracy(), 0.93);
  EXPECT_DOUBLE_EQ(m.majorityRate(), 0.90);
  EXPECT_DOUBLE_EQ(m.balancedAccuracy(), 0.5 * (0.8 + 85.0 / 90.0));
}

TEST(TrainSvmCommand, TrainsWritesALoadableModelOrFailsCleanly) {
  const fs::path dir = freshDir("cli");
  writePcd(labelledCloud(), (dir / "gen.pcd").string(), CloudFormat::PcdAscii);
  const std::string model = (dir / "svm.yml").string();
  std::string out, err;
  ASSERT_EQ(run("train-svm " + dir.string() + " --out " + model + " --folds 3 --max-samples 400 --seed 2", &out, &err),
            0)
      << err;
  EXPECT_NE(out.find("3-fold cross-validation: accuracy"), std::string::npos) << out;
  EXPECT_NE(out.find("predicted tomato"), std::string::npos) << out;
  const ColorModel m = ColorModel::load(model, 0);
  EXPECT_TRUE(m.predictExact(Rgb{195, 40, 30}));
  EXPECT_FALSE(m.predictExact(Rgb{70, 130, 50}));

  const std::string never = (dir / "never.yml").string();
  EXPECT_NE(run("train-svm " + (dir / "nope").string() + " --out " + never, nullptr, &err), 0);
  EXPECT_NE(err.find("nope"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_FALSE(fs::exists(never));
  EXPECT_NE(run("train-svm " + dir.string() + " --out " + never + " --tomato-labels 9", nullptr, &err), 0);
  EXPECT_NE(err.find("both classes"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(never));
}

// The ripe rule: fruit pixels redder than the rule are tomato, the other
// fruit pixels background (unripe), and score-svm reports the three kinds.
TEST(TrainSvmCommand, RipeRuleMakesGreenFruitBackgroundAndScoreSvmReportsEachKind) {
  const fs::path dir = freshDir("ripe");
  // Row 0: ripe fruit (R - max(G,B) = 170); row 1: green fruit (-60); rows 2-3: leaf.
  cv::Mat color(4, 6, CV_8UC3, cv::Scalar(50, 130, 70)), label(4, 6, CV_8UC1, cv::Scalar(3));
  color.row(0).setTo(cv::Scalar(30, 40, 210));  // BGR
  label.rowRange(0, 2).setTo(cv::Scalar(2));
  cv::imwrite((dir / "color.png").string(), color);
  cv::imwrite((dir / "label.png").string(), label);
  GatherOptions options;
  EXPECT_EQ(countTomato(gatherColorSamples({dir.string()}, options).samples), 12u);
  options.ripe.min_red_excess = 40;
  const GatheredSamples g = gatherColorSamples({dir.string()}, options);
  ASSERT_EQ(g.samples.size(), 24u);
  EXPECT_EQ(countTomato(g.samples), 6u);
  std::size_t unripe = 0;
  for (const ColorSample& c : g.samples) {
    unripe += c.unripe_fruit ? 1 : 0;
    EXPECT_FALSE(c.tomato && c.unripe_fruit);
    if (c.tomato) {
      EXPECT_EQ(c.rgb, (Rgb{210, 40, 30}));
    }
  }
  EXPECT_EQ(unripe, 6u);

  std::string out, err;
  ASSERT_EQ(run("score-svm " + dir.string() + " --ripe-red-excess 40", &out, &err), 0) << err;
  // The shipped model calls the ripe red tomato and neither the green fruit nor the leaf.
  EXPECT_TRUE(std::regex_search(out, std::regex(R"(tomato \(ripe fruit\) +6 +100\.00 %)"))) << out;
  EXPECT_TRUE(std::regex_search(out, std::regex(R"(unripe fruit +6 +0\.00 %)"))) << out;
  EXPECT_TRUE(std::regex_search(out, std::regex(R"(everything else +12 +0\.00 %)"))) << out;
  EXPECT_NE(run("score-svm " + dir.string() + " --ripe-red-excess 300", nullptr, &err), 0);
  EXPECT_NE(run("score-svm " + dir.string() + " --svm " + (dir / "none.yml").string(), nullptr, &err), 0);
  EXPECT_NE(err.find("none.yml"), std::string::npos) << err;
}

// Samples of a real frame: every pixel, or only those with depth (the
// points the detector actually classifies).
std::vector<ColorSample> frameSamples(const fs::path& frame, bool with_depth_only) {
  const auto all = samplesFromLabelImage((frame / "color.png").string(), (frame / "label.png").string(), {});
  if (!with_depth_only) return all;
  const cv::Mat depth = cv::imread((frame / "depth.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(static_cast<std::size_t>(depth.total()), all.size()) << "every pixel of the colour image is a sample";
  std::vector<ColorSample> out;
  for (std::size_t i = 0; i < all.size() && i < depth.total(); ++i)
    if (depth.at<std::uint16_t>(static_cast<int>(i / depth.cols), static_cast<int>(i % depth.cols)) > 0)
      out.push_back(all[i]);
  return out;
}

double precision(const ConfusionMatrix& m) {
  const std::size_t called = m.tomato_as_tomato + m.background_as_tomato;
  return called ? static_cast<double>(m.tomato_as_tomato) / static_cast<double>(called) : 0.0;
}

// The real frames: fruit pixels (label 2, ripe or not) against everything
// else. Train on four frames, score the fifth, next to the shipped default
// (trained on generated scenes, where only ripe fruit is "tomato"). Done for
// a mostly green frame and for the frame with many red trusses.
TEST(TrainSvmReal, HeldOutFrameAccuracyNextToTheDefaultModel) {
  const fs::path real = fs::path(CUTPOINT_SHARED_DIR) / "real";
  if (!fs::is_directory(real)) GTEST_SKIP() << "no real frames at " << real << " (shared data absent)";
  const std::vector<std::string> frames = {"20230315_p2", "20230403_p3", "20230501_p7", "20230525_p7", "20230628_p5"};
  for (const auto& f : frames)
    if (!fs::exists(real / f / "label.png")) GTEST_SKIP() << "real frame " << f << " is missing";
  const std::string default_model = std::string(CUTPOINT_SOURCE_DIR) + "/assets/svm.yml";
  ASSERT_TRUE(fs::exists(default_model)) << "the shipped default model is missing";
  const ColorModel shipped = ColorModel::load(default_model, 0);

  for (const std::string held_out : {"20230525_p7", "20230628_p5"}) {
    GatherOptions gather;
    gather.max_per_source_per_class = 20000;
    gather.seed = 5;
    std::vector<std::string> paths;
    for (const auto& f : frames)
      if (f != held_out) paths.push_back((real / f).string());
    const GatheredSamples train = gatherColorSamples(paths, gather);
    ASSERT_EQ(train.sources.size(), frames.size() - 1);
    const auto balanced = subsamplePerClass(train.samples, 2000, 5);
    const ColorModel trained = ColorModel::train(balanced, SvmTrainParams{}, 0);

    for (bool with_depth_only : {false, true}) {
      const auto test = frameSamples(real / held_out, with_depth_only);
      const ConfusionMatrix t = scoreColorModel(trained, test), d = scoreColorModel(shipped, test);
      std::printf(
          "[ real    ] held-out %s, %s: %zu samples, %.2f %% fruit; trained on %zu balanced samples of the "
          "other %zu frames\n",
          held_out.c_str(), with_depth_only ? "pixels with depth" : "all pixels", test.size(),
          100.0 * static_cast<double>(t.tomatoes()) / static_cast<double>(t.total()), balanced.size(), paths.size());
      std::printf("[ real    ] trained model (precision %.2f %%):\n%s", 100 * precision(t), confusionText(t).c_str());
      std::printf("[ real    ] default assets/svm.yml (precision %.2f %%):\n%s", 100 * precision(d),
                  confusionText(d).c_str());
      // Honest bars. A model trained on balanced classes trades raw accuracy
      // for finding the fruit: on a frame that is 3-5 % fruit its raw
      // accuracy stays below "always background" (printed above). What a
      // constant answer cannot do: balanced accuracy above 50 %, and pixels
      // called tomato that are more often fruit than pixels at random.
      EXPECT_GT(t.balancedAccuracy(), 0.5) << held_out;
      EXPECT_GT(precision(t), static_cast<double>(t.tomatoes()) / static_cast<double>(t.total())) << held_out;
    }
  }
}
