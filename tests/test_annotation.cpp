// The annotation model (core/labels/annotation.h): a scene labelled through the API
// survives save/reload, undo/redo restore exact states, the recovery journal
// brings back unsaved edits after a crash, bad files are refused with the
// file named, labels derive ground truth (docs/format.md), and SIGKILL at random moments
// during saves never leaves a broken or half-old labels file.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

#include "cutpoint/eval/stats_fit.h"
#include "cutpoint/io/atomic_file.h"
#include "cutpoint/io/cloud_writer.h"
#include "cutpoint/io/errors.h"
#include "cutpoint/labels/annotation.h"
#include "cutpoint/labels/annotation_detection.h"
#include "cutpoint/labels/color_samples.h"
#include "cutpoint/pipeline/detector.h"
#include "cutpoint/synth/synth.h"

namespace fs = std::filesystem;
using namespace cutpoint;
using Eigen::Vector3d;

namespace {

fs::path freshDir(const std::string& name) {
  fs::path dir = fs::temp_directory_path() / ("cutpoint_test_annotation_" + std::to_string(getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// A red fruit (r = 20 mm) at z = 0.4 m, a green peduncle rising 24 mm
// (up = -y) from its top, and a green vertical stem beside it.
Cloud handBuiltScene() {
  Cloud c;
  std::mt19937 rng(7);
  std::normal_distribution<float> n(0.f, 1.f);
  auto add = [&](const Eigen::Vector3f& p, Rgb rgb) {
    c.points.push_back(p);
    c.colors.push_back(rgb);
  };
  for (int i = 0; i < 3000; ++i) {
    Eigen::Vector3f d(n(rng), n(rng), n(rng));
    add(Eigen::Vector3f(0, 0, 0.4f) + 0.02f * d.normalized(), Rgb{200, 30, 25});
  }
  for (int i = 0; i < 600; ++i) {  // peduncle: y from -0.02 to -0.044
    const float t = static_cast<float>(i) / 600.f, a = 6.2832f * static_cast<float>(i % 12) / 12.f;
    add(Eigen::Vector3f(0.002f * std::cos(a), -0.02f - 0.024f * t, 0.4f + 0.002f * std::sin(a)), Rgb{60, 140, 40});
  }
  for (int i = 0; i < 800; ++i) {
    const float t = static_cast<float>(i) / 800.f, a = 6.2832f * static_cast<float>(i % 16) / 16.f;
    add(Eigen::Vector3f(0.03f + 0.006f * std::cos(a), -0.1f + 0.2f * t, 0.4f + 0.006f * std::sin(a)), Rgb{70, 120, 45});
  }
  c.width = static_cast<int>(c.points.size());
  return c;
}

// The snapped pick a labeller makes: the cloud point nearest to `where`.
LabelPoint pick(const Cloud& c, const Vector3d& where) {
  std::size_t best = 0;
  double best_d = 1e9;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const double d = (c.points[i].cast<double>() - where).norm();
    if (d < best_d) best_d = d, best = i;
  }
  return {c.points[best].cast<double>(), static_cast<std::int64_t>(best)};
}

// The edits a labeller makes on the hand-built scene, in order.
std::vector<Edit> labellingSession(const Cloud& c) {
  std::vector<Edit> e;
  e.push_back(edits::AddTarget{});
  e.push_back(edits::SetPoint{{0, PointRole::FruitTop}, pick(c, {0, -0.02, 0.4})});
  for (double y : {-0.02, -0.028, -0.036, -0.044})
    e.push_back(edits::InsertCenterlinePoint{0, -1, pick(c, {0, y, 0.4})});
  e.push_back(edits::AddWidth{0, -1, {pick(c, {-0.002, -0.03, 0.4}), pick(c, {0.002, -0.03, 0.4})}});
  e.push_back(edits::AddWidth{0, -1, {pick(c, {-0.002, -0.038, 0.4}), pick(c, {0.002, -0.038, 0.4})}});
  e.push_back(edits::SetPoint{{0, PointRole::CuttingPoint}, pick(c, {0, -0.032, 0.4})});
  e.push_back(edits::SetNote{0, "leaning truss, \"quoted\" note"});
  std::vector<std::uint32_t> fruit, other;
  for (std::uint32_t i = 0; i < c.size(); ++i) (i < 3000 ? fruit : other).push_back(i);
  fruit.resize(1500);
  e.push_back(setSamplesEdit(fruit, SampleClass::Tomato));
  e.push_back(setSamplesEdit(other, SampleClass::Background));
  e.push_back(edits::SetUp{Vector3d(0, -1, 0)});
  return e;
}

}  // namespace

TEST(AnnotationPaths, LabelsBesideTheCaptureAndHiddenJournal) {
  EXPECT_EQ(labelsPathForCapture("d/scene_003.pcd"), "d/scene_003.labels.json");
  EXPECT_EQ(labelsPathForCapture("d/x.rgbd.json"), "d/x.labels.json");
  EXPECT_EQ(labelsPathForCapture("a.ply"), "a.labels.json");
  EXPECT_EQ(recoveryPathForLabels("d/x.labels.json"), "d/.x.labels.recovery.json");
  EXPECT_TRUE(isLabelsFile("d/x.labels.json"));
  EXPECT_FALSE(isLabelsFile("d/.x.labels.recovery.json"));
  EXPECT_FALSE(isLabelsFile("d/.x.labels.json.tmp.AbC123"));
  EXPECT_TRUE(isGroundTruthFile("scene.gt.json"));
}

TEST(Annotation, LabelledSceneSavesAndReloadsIdentically) {
  const fs::path dir = freshDir("roundtrip");
  const Cloud cloud = handBuiltScene();
  const std::string capture = (dir / "scene_001.pcd").string();
  writePcd(cloud, capture, CloudFormat::PcdAscii);

  DocumentOptions manual;
  manual.autosave_every_edits = 0;
  AnnotationDocument doc = AnnotationDocument::openForCapture(capture, static_cast<std::int64_t>(cloud.size()), manual);
  EXPECT_FALSE(doc.dirty());
  for (const Edit& e : labellingSession(cloud)) doc.apply(e);
  EXPECT_TRUE(doc.dirty());
  ASSERT_EQ(doc.labels().targets.size(), 1u);
  EXPECT_EQ(doc.labels().capture, "scene_001.pcd");
  EXPECT_NEAR(doc.labels().targets[0].length(), 0.024, 0.002);
  EXPECT_NEAR(*doc.labels().targets[0].meanWidth(), 0.004, 0.001);
  doc.save();
  EXPECT_FALSE(doc.dirty());
  EXPECT_FALSE(fs::exists(doc.recoveryFile()));

  const std::string file = (dir / "scene_001.labels.json").string();
  ASSERT_TRUE(fs::exists(file));
  const CaptureLabels back = loadLabels(file);
  EXPECT_EQ(back, doc.labels());  // exact: every coordinate, index, note and sample
  EXPECT_EQ(back.countSamples(SampleClass::Tomato), 1500u);
  EXPECT_EQ(back.countSamples(SampleClass::Background), cloud.size() - 3000);
  EXPECT_NE(readFileText(file).find("\"schema\": \"cutpoint.labels\""), std::string::npos);

  AnnotationDocument reopened = AnnotationDocument::openForCapture(capture, static_cast<std::int64_t>(cloud.size()));
  EXPECT_EQ(reopened.labels(), doc.labels());
  EXPECT_FALSE(reopened.dirty());
  EXPECT_FALSE(reopened.recovered());

  // The labelled colour samples read the capture's colours back.
  const GatheredSamples g = gatherColorSamples({file});
  ASSERT_EQ(g.samples.size(), 1500u + cloud.size() - 3000);
  std::size_t red = 0;
  for (const auto& s : g.samples) red += (s.tomato && s.rgb == Rgb{200, 30, 25}) ? 1 : 0;
  EXPECT_EQ(red, 1500u);

  // A capture of another size is refused.
  EXPECT_THROW(AnnotationDocument::openForCapture(capture, 10), InputError);
}

// A generated scene labelled through the API the way a person would with the
// studio: picks snapped to the cloud along each true peduncle, a width
// across it, the true cut, colour samples from the organ labels; plus a
// label started from what the detector found.
TEST(Annotation, GeneratedSceneLabelledSavesReloadsAndDerivesItsGroundTruth) {
  const fs::path dir = freshDir("generated");
  synth::PlanRequest request;
  request.preset = "table1";
  request.count = 6;
  request.seed = 3;
  request.size = "480x360";
  const Detector detector = Detector::fromConfig(DetectorConfig{});
  int from_detection = 0;
  for (const synth::ScenePlan& plan : synth::planScenes(request)) {
    const synth::GeneratedScene scene = synth::generateScene(plan);
    const Cloud& cloud = scene.cloud;
    const auto n = static_cast<std::int64_t>(cloud.size());
    const std::string capture = (dir / (plan.name + ".rgbd.json")).string();
    DocumentOptions manual;
    manual.autosave_every_edits = 0;
    AnnotationDocument doc = AnnotationDocument::openForCapture(capture, n, manual);
    // Snap to the nearest cloud point of the peduncle (label 5) with depth.
    auto snap = [&](const Vector3d& where) {
      std::int64_t best = -1;
      double best_d = 1e9;
      for (std::size_t i = 0; i < cloud.size(); ++i) {
        if (cloud.labels[i] != synth::kLabelPeduncle || !cloud.points[i].allFinite()) continue;
        const double d = (cloud.points[i].cast<double>() - where).norm();
        if (d < best_d) best_d = d, best = static_cast<std::int64_t>(i);
      }
      return best < 0 ? LabelPoint{where, -1} : LabelPoint{cloud.points[best].cast<double>(), best};
    };
    for (std::size_t t = 0; t < scene.gt.targets.size(); ++t) {
      const GroundTruthTarget& g = scene.gt.targets[t];
      const int ti = static_cast<int>(t);
      doc.apply(edits::AddTarget{});
      doc.apply(edits::SetPoint{{ti, PointRole::FruitTop}, LabelPoint{g.fruit_top, -1}});
      const std::size_t m = g.peduncle_centerline.size();
      for (std::size_t k = 0; k < m; k += std::max<std::size_t>(1, m / 6))
        doc.apply(edits::InsertCenterlinePoint{ti, -1, LabelPoint{g.peduncle_centerline[k], -1}});
      doc.apply(edits::InsertCenterlinePoint{ti, -1, LabelPoint{g.peduncle_centerline.back(), -1}});
      const Vector3d mid = g.cutting_point,
                     along = (g.peduncle_centerline.back() - g.peduncle_centerline.front()).normalized();
      const Vector3d across = along.cross(Vector3d(0, 0, 1)).normalized() * g.peduncle_radius_m;
      doc.apply(edits::AddWidth{ti, -1, {LabelPoint{mid - across, -1}, LabelPoint{mid + across, -1}}});
      doc.apply(edits::SetPoint{{ti, PointRole::CuttingPoint}, snap(g.cutting_point)});
    }
    std::vector<std::uint32_t> tomato, background;
    for (std::uint32_t i = 0; i < cloud.size(); i += 7)
      if (cloud.points[i].allFinite()) (cloud.labels[i] == synth::kLabelRipeFruit ? tomato : background).push_back(i);
    doc.apply(setSamplesEdit(tomato, SampleClass::Tomato));
    doc.apply(setSamplesEdit(background, SampleClass::Background));

    const Trace trace = detector.run(std::make_shared<const Cloud>(cloud), scene.up);
    for (const TargetTrace& tt : trace.targets)
      if (auto label = labelFromDetection(tt)) {
        EXPECT_GE(label->centerline.size(), 2u);
        EXPECT_EQ(missingForGroundTruth(*label), "") << plan.name;
        doc.apply(edits::AddTarget{*label});
        ++from_detection;
      }
    doc.save();

    const CaptureLabels back = loadLabels(labelsPathForCapture(capture));
    EXPECT_EQ(back, doc.labels()) << plan.name;
    EXPECT_EQ(back.capture, plan.name + ".rgbd.json");
    const GroundTruth derived = groundTruthFromLabels(back, plan.name);
    ASSERT_GE(derived.targets.size(), scene.gt.targets.size());
    for (std::size_t t = 0; t < scene.gt.targets.size(); ++t) {
      const GroundTruthTarget &g = scene.gt.targets[t], &l = derived.targets[t];
      EXPECT_NEAR(l.peduncle_radius_m, g.peduncle_radius_m, 1e-9) << plan.name;
      // Picked every ~1/6 of the true centreline: the polyline is a little shorter.
      EXPECT_LE(l.peduncle_length_m, g.peduncle_length_m + 1e-9) << plan.name;
      EXPECT_GE(l.peduncle_length_m, 0.95 * g.peduncle_length_m) << plan.name;
      EXPECT_EQ(l.bin, binForLength(l.peduncle_length_m));
      EXPECT_LT((l.cutting_point - g.cutting_point).norm(), g.peduncle_radius_m + 0.004) << plan.name;
    }
  }
  std::printf("[ label   ] %d labels started from accepted detections\n", from_detection);
  EXPECT_GT(from_detection, 0);
}

TEST(Annotation, UndoRedoRestoreExactStates) {
  const fs::path dir = freshDir("undo");
  const Cloud cloud = handBuiltScene();
  DocumentOptions manual;
  manual.autosave_every_edits = 0;
  AnnotationDocument doc = AnnotationDocument::open((dir / "s.labels.json").string(), "s.pcd",
                                                    static_cast<std::int64_t>(cloud.size()), manual);
  std::vector<CaptureLabels> states{doc.labels()};
  std::vector<Edit> session = labellingSession(cloud);
  // Then corrections: move, relabel samples (overlapping), delete, insert.
  session.push_back(edits::SetPoint{{0, PointRole::Centerline, 2}, pick(cloud, {0.001, -0.035, 0.4})});
  session.push_back(edits::SetPoint{{0, PointRole::WidthEnd, 1, 1}, pick(cloud, {0.0025, -0.038, 0.4})});
  session.push_back(setSamplesEdit({5, 6, 7, 3500, 3501, 5, 3500}, SampleClass::Background));
  session.push_back(setSamplesEdit({6, 3501, 9999999}, SampleClass::None));  // one index misfits: refused below
  session.push_back(deletePointEdit({0, PointRole::WidthEnd, 0, 0}));
  session.push_back(deletePointEdit({0, PointRole::CuttingPoint}));
  session.push_back(edits::InsertCenterlinePoint{0, 1, pick(cloud, {0, -0.024, 0.4})});
  session.push_back(edits::AddTarget{LabelledTarget{}, 0});
  session.push_back(edits::DeleteTarget{1});
  for (const Edit& e : session) {
    try {
      doc.apply(e);
    } catch (const std::invalid_argument&) {
      EXPECT_EQ(doc.labels(), states.back()) << "a refused edit changed the labels";
      continue;
    }
    states.push_back(doc.labels());
  }
  ASSERT_EQ(states.size(), session.size());  // exactly one refused
  EXPECT_EQ(doc.undoDescription(), "delete target");

  for (std::size_t i = states.size() - 1; i > 0; --i) {
    ASSERT_TRUE(doc.undo());
    EXPECT_EQ(doc.labels(), states[i - 1]) << "undo to state " << i - 1;
  }
  EXPECT_FALSE(doc.undo());
  EXPECT_FALSE(doc.dirty());
  for (std::size_t i = 1; i < states.size(); ++i) {
    ASSERT_TRUE(doc.redo());
    EXPECT_EQ(doc.labels(), states[i]) << "redo to state " << i;
  }
  EXPECT_FALSE(doc.redo());

  // Dirty follows the saved state through undo and redo; a new edit drops redo.
  doc.save();
  doc.undo();
  EXPECT_TRUE(doc.dirty());
  doc.redo();
  EXPECT_FALSE(doc.dirty());
  doc.undo();
  doc.apply(edits::SetNote{0, "other"});
  EXPECT_FALSE(doc.canRedo());
  EXPECT_TRUE(doc.dirty());
}

TEST(Annotation, RandomEditSequenceUndoesExactly) {
  std::mt19937 rng(2024);
  CaptureLabels labels;
  labels.point_count = 1000;
  std::vector<CaptureLabels> history{labels};
  std::vector<Edit> inverses;
  auto rnd = [&](int n) { return static_cast<int>(rng() % static_cast<unsigned>(n)); };
  auto point = [&] { return LabelPoint{Vector3d(rnd(100), rnd(100), rnd(100)) * 1e-3, rnd(1000)}; };
  for (int step = 0; step < 400; ++step) {
    const int nt = static_cast<int>(labels.targets.size());
    Edit e;
    switch (nt == 0 ? 0 : rnd(8)) {
      case 0:
        e = edits::AddTarget{LabelledTarget{}, rnd(nt + 1)};
        break;
      case 1:
        e = edits::InsertCenterlinePoint{rnd(nt), -1, point()};
        break;
      case 2:
        e = edits::AddWidth{rnd(nt), -1, {point(), point()}};
        break;
      case 3:
        e = edits::SetPoint{{rnd(nt), rnd(2) ? PointRole::FruitTop : PointRole::CuttingPoint}, point()};
        break;
      case 4: {
        std::vector<std::uint32_t> idx;
        for (int k = 0; k < 20; ++k) idx.push_back(static_cast<std::uint32_t>(rnd(1000)));
        e = setSamplesEdit(idx, static_cast<SampleClass>(rnd(3)));
        break;
      }
      case 5:
        e = edits::SetNote{rnd(nt), std::to_string(step)};
        break;
      case 6:
        e = edits::DeleteCenterlinePoint{rnd(nt), rnd(3)};
        break;  // often misfits
      default:
        e = edits::DeleteTarget{rnd(nt)};
        break;
    }
    try {
      inverses.push_back(applyEdit(labels, e));
      history.push_back(labels);
    } catch (const std::invalid_argument&) {
      ASSERT_EQ(labels, history.back());
    }
  }
  ASSERT_GT(inverses.size(), 300u);
  while (!inverses.empty()) {
    applyEdit(labels, inverses.back());
    inverses.pop_back();
    history.pop_back();
    ASSERT_EQ(labels, history.back());
  }
}

TEST(Annotation, JournalRecoversUnsavedEditsAfterAKill) {
  const fs::path dir = freshDir("recover");
  const Cloud cloud = handBuiltScene();
  const std::string file = (dir / "s.labels.json").string();
  const auto n = static_cast<std::int64_t>(cloud.size());
  const std::vector<Edit> session = labellingSession(cloud);
  DocumentOptions journal_only;
  journal_only.autosave_every_edits = 0;
  {  // saved after the first 3 edits
    AnnotationDocument doc = AnnotationDocument::open(file, "s.pcd", n, journal_only);
    for (int i = 0; i < 3; ++i) doc.apply(session[i]);
    doc.save();
  }
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {  // the studio: more edits, never saved, then killed
    try {
      AnnotationDocument doc = AnnotationDocument::open(file, "s.pcd", n, journal_only);
      for (std::size_t i = 3; i < session.size(); ++i) doc.apply(session[i]);
    } catch (...) {
      _exit(1);
    }
    raise(SIGKILL);
  }
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));

  CaptureLabels expected;
  expected.capture = "s.pcd";
  expected.point_count = n;
  for (const Edit& e : session) applyEdit(expected, e);
  AnnotationDocument doc = AnnotationDocument::open(file, "s.pcd", n, journal_only);
  EXPECT_TRUE(doc.recovered());
  EXPECT_TRUE(doc.dirty());
  EXPECT_NE(doc.recoveryNote().find("recovered"), std::string::npos);
  EXPECT_EQ(doc.labels(), expected);
  EXPECT_EQ(loadLabels(file).targets[0].centerline.size(), 1u);  // the file still has the saved state

  doc.discardRecovery();
  EXPECT_FALSE(fs::exists(doc.recoveryFile()));
  EXPECT_EQ(doc.labels(), loadLabels(file));

  // A broken journal is ignored, reported, and left for a person to look at.
  writeFileAtomic(doc.recoveryFile(), "{\"schema\": \"cutpoint.labels\", \"version\": 1, \"targets\": [");
  AnnotationDocument again = AnnotationDocument::open(file, "s.pcd", n, journal_only);
  EXPECT_FALSE(again.recovered());
  EXPECT_NE(again.recoveryNote().find("broken recovery journal"), std::string::npos);
  EXPECT_EQ(again.labels(), loadLabels(file));
}

TEST(Annotation, AutosaveWritesTheLabelsFile) {
  const fs::path dir = freshDir("autosave");
  const Cloud cloud = handBuiltScene();
  DocumentOptions every3;
  every3.autosave_every_edits = 3;
  const std::string file = (dir / "s.labels.json").string();
  AnnotationDocument doc = AnnotationDocument::open(file, "s.pcd", static_cast<std::int64_t>(cloud.size()), every3);
  const auto session = labellingSession(cloud);
  doc.apply(session[0]);
  doc.apply(session[1]);
  EXPECT_FALSE(fs::exists(file));
  EXPECT_TRUE(fs::exists(doc.recoveryFile()));
  doc.apply(session[2]);
  EXPECT_TRUE(fs::exists(file));
  EXPECT_FALSE(fs::exists(doc.recoveryFile()));
  EXPECT_FALSE(doc.dirty());
  EXPECT_EQ(loadLabels(file), doc.labels());
  EXPECT_TRUE(doc.persistError().empty());
}

TEST(Annotation, BadFilesAreRefusedNamingTheFile) {
  const fs::path dir = freshDir("bad");
  const std::string head = "{\"schema\": \"cutpoint.labels\", \"version\": 1, ";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"not json", "not valid JSON"},
      {"{\"version\": 1}", "not a labels file"},
      {"{\"schema\": \"cutpoint.labels\", \"version\": 7}", "newer"},
      {head + "\"targets\": [{\"fruit_top\": {\"xyz\": [0, 1]}}]}", "fruit_top"},
      {head + "\"targets\": [{\"centerline\": [{\"xyz\": [0, 0, 1e999]}]}]}", "not valid JSON"},
      {head + "\"point_count\": 10, \"colour_samples\": {\"tomato\": [12]}}", "beyond"},
      {head + "\"colour_samples\": {\"tomato\": [3], \"background\": [3]}}", "both"},
      {head + "\"colour_samples\": {\"tomato\": [-1]}}", "not a point index"},
      {head + "\"targets\": [{\"widths\": [{\"a\": {\"xyz\": [0, 0, 0]}}]}]}", "width"},
      {head + "\"targets\": [{\"centerline\": [{\"xyz\": [0, 0, 0], \"index\": 2.5}]}]}", "index"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const std::string file = (dir / ("b" + std::to_string(i) + ".labels.json")).string();
    writeFileAtomic(file, cases[i].first);
    try {
      loadLabels(file);
      ADD_FAILURE() << "accepted: " << cases[i].first;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), file);
      EXPECT_NE(std::string(e.what()).find(cases[i].second), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(loadLabels((dir / "missing.labels.json").string()), InputError);
  EXPECT_THROW(AnnotationDocument::open((dir / "b0.labels.json").string()), InputError);
}

TEST(Annotation, LabelsDeriveSpecGroundTruth) {
  const fs::path dir = freshDir("derive");
  LabelledTarget t;
  t.fruit_top = LabelPoint{Vector3d(0, 0, 0.4)};
  t.centerline = {LabelPoint{Vector3d(0, 0, 0.4)}, LabelPoint{Vector3d(0, -0.012, 0.4)},
                  LabelPoint{Vector3d(0.009, -0.024, 0.4)}};  // 12 mm + 15 mm = 27 mm: long
  t.widths = {{LabelPoint{Vector3d(-0.002, -0.006, 0.4)}, LabelPoint{Vector3d(0.002, -0.006, 0.4)}},
              {LabelPoint{Vector3d(-0.003, -0.010, 0.4)}, LabelPoint{Vector3d(0.003, -0.010, 0.4)}}};
  t.cutting_point = LabelPoint{Vector3d(0, -0.012, 0.4)};
  CaptureLabels labels;
  labels.capture = "scene_009.pcd";
  labels.up = Vector3d(-2, 0, 0);
  labels.targets = {t};

  const GroundTruth gt = groundTruthFromLabels(labels, "x");
  ASSERT_EQ(gt.targets.size(), 1u);
  const GroundTruthTarget& g = gt.targets[0];
  EXPECT_EQ(gt.cloud, "scene_009.pcd");
  EXPECT_TRUE(gt.up.isApprox(Vector3d(-1, 0, 0)));
  EXPECT_NEAR(g.peduncle_length_m, 0.027, 1e-12);
  EXPECT_NEAR(g.peduncle_radius_m, 0.0025, 1e-12);  // mean width 5 mm / 2
  EXPECT_EQ(g.bin, "long");
  EXPECT_TRUE(g.cutting_point.isApprox(Vector3d(0, -0.012, 0.4)));
  EXPECT_TRUE(g.peduncle_centerline.front().isApprox(Vector3d(0, 0, 0.4)));
  EXPECT_TRUE(g.peduncle_centerline.back().isApprox(Vector3d(0.009, -0.024, 0.4)));
  EXPECT_NEAR(polylineLength(g.peduncle_centerline), 0.027, 1e-9);
  for (std::size_t i = 1; i < g.peduncle_centerline.size(); ++i)
    EXPECT_LE((g.peduncle_centerline[i] - g.peduncle_centerline[i - 1]).norm(), 0.0005 + 1e-12);
  EXPECT_EQ(g.stem_radius_m, 0.0);
  EXPECT_EQ(g.stem_axis.first, g.stem_axis.second);

  // eval reads either kind; a gt file written from the derivation reads back the same.
  const std::string lf = (dir / "scene_009.labels.json").string(), gf = (dir / "scene_009.gt.json").string();
  saveLabels(labels, lf);
  saveGroundTruth(gt, gf);
  for (const auto& f : {lf, gf}) {
    const GroundTruth r = loadGroundTruthOrLabels(f);
    ASSERT_EQ(r.targets.size(), 1u) << f;
    EXPECT_NEAR(r.targets[0].peduncle_length_m, 0.027, 1e-12) << f;
    EXPECT_EQ(r.targets[0].bin, "long") << f;
  }
  EXPECT_THROW(loadGroundTruthOrLabels((dir / "x.json").string()), InputError);

  // Incomplete targets say what they lack.
  labels.targets[0].widths.clear();
  EXPECT_EQ(missingForGroundTruth(labels.targets[0]), "a width measurement");
  try {
    groundTruthFromLabels(labels, lf);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("target 0"), std::string::npos);
  }
}

// --- SIGKILL during saves ---------------------------------------------------

namespace {

constexpr std::int64_t kBigPointCount = 2'000'000;

// Under AddressSanitizer a save is ~10x slower in serialization but not in
// the kernel's write, so a quarter of the kills still checks every outcome
// under it, but few land inside the write: the check that some did (the
// test's power) is the Release suite's.
#if defined(__SANITIZE_ADDRESS__)
constexpr int kKillShare = 4;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr int kKillShare = 4;
#else
constexpr int kKillShare = 1;
#endif
#else
constexpr int kKillShare = 1;
#endif

// Version k of a large labels file (about 1.5 MB): the version is in every
// note and shifts every coordinate, so any mix of two versions equals neither.
// The 150 000 colour samples are the same in every version (the child only
// rewrites the targets, so it spends its time saving, not building).
void setVersion(CaptureLabels& l, int k) {
  l.targets.clear();
  for (int t = 0; t < 20; ++t) {
    LabelledTarget target;
    target.note = "version " + std::to_string(k);
    for (int i = 0; i < 50; ++i)
      target.centerline.push_back(LabelPoint{Vector3d(t * 0.01 + k * 1e-6, -i * 1e-3, 0.4), t * 1000 + i});
    l.targets.push_back(target);
  }
}
CaptureLabels bigVersion(int k) {
  CaptureLabels l;
  l.capture = "big.pcd";
  l.point_count = kBigPointCount;
  setVersion(l, k);
  for (std::uint32_t i = 0; i < 150000; ++i)
    l.color_samples[i * 13] = i % 5 == 0 ? SampleClass::Tomato : SampleClass::Background;
  return l;
}

int versionOf(const CaptureLabels& l) { return std::stoi(l.targets.at(0).note.substr(8)); }

std::vector<std::string> strays(const fs::path& dir, const std::string& keep) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename() != keep) out.push_back(e.path().string());
  return out;
}

// Forks `child(fd)` `kills` times and SIGKILLs it at a random moment. The
// child writes -1 to fd once set up, then each completed step's number. The
// parent waits for -1, sleeps uniformly in [0, window) and kills; the window
// follows 2.5 x the mean step time seen so far, so the kills spread over
// whole steps however loaded the machine is. `check(last_reported)` runs
// after each kill (last_reported = -1 if the child completed no step).
struct KillStats {
  int completed_steps = 0;
  double window_ms = 0;
};
template <class Child, class Check>
KillStats killRepeatedly(int kills, std::uint64_t seed, Child child, Check check) {
  std::mt19937_64 rng(seed);
  double window_us = 20000, slept_us = 0;
  KillStats stats;
  for (int trial = 0; trial < kills; ++trial) {
    int fds[2];
    if (pipe(fds) != 0) {
      ADD_FAILURE() << "pipe failed";
      return stats;
    }
    const pid_t pid = fork();
    if (pid < 0) {
      ADD_FAILURE() << "fork failed";
      return stats;
    }
    if (pid == 0) {
      close(fds[0]);
      try {
        child(fds[1]);
      } catch (...) {
        _exit(1);
      }
      _exit(0);
    }
    close(fds[1]);
    int ready = 0;
    const bool started = read(fds[0], &ready, sizeof ready) == static_cast<ssize_t>(sizeof ready) && ready == -1;
    const double delay = std::uniform_real_distribution<double>(0.0, window_us)(rng);
    std::this_thread::sleep_for(std::chrono::microseconds(static_cast<long>(delay)));
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    int last = -1, v = 0, steps = 0;
    while (read(fds[0], &v, sizeof v) == static_cast<ssize_t>(sizeof v)) last = v, ++steps;
    close(fds[0]);
    if (!started || !WIFSIGNALED(status)) {
      ADD_FAILURE() << "trial " << trial << ": the child failed on its own (status " << status << ")";
      return stats;
    }
    slept_us += delay;
    stats.completed_steps += steps;
    window_us = stats.completed_steps > 0 ? 2.5 * slept_us / stats.completed_steps : 2 * window_us;
    check(trial, last);
    if (::testing::Test::HasFatalFailure()) return stats;
  }
  stats.window_ms = window_us / 1000;
  return stats;
}

void writeInt(int fd, int v) {
  if (write(fd, &v, sizeof v) != static_cast<ssize_t>(sizeof v)) _exit(2);
}

}  // namespace

TEST(AnnotationKill, SigkillDuringSaveLeavesOldOrNewFile) {
  const fs::path dir = freshDir("kill_save");
  const std::string file = (dir / "big.labels.json").string();
  saveLabels(bigVersion(0), file);
  constexpr int kKills = 200 / kKillShare;
  int last = 0, mid_write = 0, newer = 0;
  const KillStats ks = killRepeatedly(
      kKills, 12345,
      [&](int fd) {
        CaptureLabels labels = bigVersion(last + 1);
        writeInt(fd, -1);
        for (int k = last + 1;; ++k) {
          setVersion(labels, k);
          saveLabels(labels, file);
          writeInt(fd, k);
        }
      },
      [&](int trial, int reported) {
        if (reported < 0) reported = last;
        CaptureLabels found;
        ASSERT_NO_THROW(found = loadLabels(file)) << "trial " << trial << ": broken labels file";
        const int k = versionOf(found);
        // Old or new: the last completed save, or the one in flight when killed.
        ASSERT_TRUE(k == reported || k == reported + 1)
            << "trial " << trial << ": version " << k << ", last completed " << reported;
        ASSERT_EQ(found, bigVersion(k)) << "trial " << trial << ": a mix of versions";
        newer += k > last ? 1 : 0;
        last = k;
        const auto left = strays(dir, "big.labels.json");
        if (!left.empty()) ++mid_write;
        EXPECT_EQ(datasetLabelFiles({dir.string()}), std::vector<std::string>{file}) << "a temp file taken as labels";
        for (const auto& f : left) fs::remove(f);
      });
  std::printf(
      "[ kill    ] %d kills (window %.1f ms): %d landed mid-write (temp file left), %d saw a newer version, "
      "last version %d\n",
      kKills, ks.window_ms, mid_write, newer, last);
  if (kKillShare == 1) {
    EXPECT_GT(mid_write, 0) << "no kill landed inside a write: the test did not test anything";
  }
  EXPECT_GT(newer, 0);
}

TEST(AnnotationKill, SigkillDuringEditsLosesAtMostTheEditInFlight) {
  const fs::path dir = freshDir("kill_edit");
  const std::string file = (dir / "big.labels.json").string();
  constexpr std::uint32_t kBlock = 400;
  CaptureLabels base = bigVersion(0);
  base.color_samples.clear();
  saveLabels(base, file);
  // Step s adds block s of samples; the state after s steps is base + blocks [0, s).
  auto stepEdit = [&](int s) {
    std::vector<std::uint32_t> idx;
    for (std::uint32_t i = 0; i < kBlock; ++i) idx.push_back(static_cast<std::uint32_t>(s) * kBlock + i);
    return setSamplesEdit(idx, s % 2 ? SampleClass::Tomato : SampleClass::Background);
  };
  auto stepsIn = [&](const CaptureLabels& l) { return static_cast<int>(l.color_samples.size() / kBlock); };
  DocumentOptions opts;
  opts.autosave_every_edits = 5;
  constexpr int kKills = 100 / kKillShare;
  int last = 0, recovered = 0;
  const KillStats ks = killRepeatedly(
      kKills, 777,
      [&](int fd) {
        AnnotationDocument doc = AnnotationDocument::open(file, "big.pcd", kBigPointCount, opts);
        writeInt(fd, -1);
        for (int s = stepsIn(doc.labels());; ++s) {
          doc.apply(stepEdit(s));
          if (!doc.persistError().empty()) _exit(3);
          writeInt(fd, s + 1);
        }
      },
      [&](int trial, int reported) {
        if (reported < 0) reported = last;
        AnnotationDocument doc = AnnotationDocument::open(file, "big.pcd", kBigPointCount, opts);
        ASSERT_TRUE(doc.recoveryNote().find("broken") == std::string::npos) << doc.recoveryNote();
        const int steps = stepsIn(doc.labels());
        ASSERT_TRUE(steps == reported || steps == reported + 1)
            << "trial " << trial << ": " << steps << " steps recovered, " << reported << " completed";
        CaptureLabels expected = base;
        for (int s = 0; s < steps; ++s) applyEdit(expected, stepEdit(s));
        ASSERT_EQ(doc.labels(), expected) << "trial " << trial;
        recovered += doc.recovered() ? 1 : 0;
        last = steps;
        for (const auto& f : strays(dir, "big.labels.json"))
          if (f != doc.recoveryFile()) fs::remove(f);
      });
  std::printf(
      "[ kill    ] %d kills while editing (window %.1f ms): %d reopened from the journal, %d edits in the end\n",
      kKills, ks.window_ms, recovered, last);
  EXPECT_GT(recovered, 0);
  EXPECT_GT(last, 0);
}
