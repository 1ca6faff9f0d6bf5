// The stem model and the traced peduncle (the default cut search) on small
// built scenes: a fitted stem beside a leaf, and cuts that land on the
// peduncle, clear of the stem, whatever way the peduncle runs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <random>
#include <stdexcept>

#include "cutpoint/eval/evaluation.h"
#include "cutpoint/io/assets.h"
#include "cutpoint/io/cloud_io.h"
#include "cutpoint/io/errors.h"
#include "cutpoint/pipeline/band_count.h"
#include "cutpoint/pipeline/detector.h"
#include "cutpoint/pipeline/peduncle_trace.h"
#include "cutpoint/pipeline/stem_model.h"
#include "cutpoint/synth/synth.h"
#include "scratch_dir.h"
#include "synthetic_shapes.h"

using namespace cutpoint;
using namespace cutpoint::testing;

namespace {

const Eigen::Vector3f kUp(0.f, -1.f, 0.f), kView(0.f, 0.f, 1.f);

// The front half of a cylinder, as one view sees it.
void addVisibleTube(Cloud& c, const Eigen::Vector3f& a, const Eigen::Vector3f& b, float r, const Rgb& rgb) {
  Cloud all;
  addTube(all, a, b, r, rgb);
  const Eigen::Vector3f axis = (b - a).normalized();
  for (std::size_t i = 0; i < all.size(); ++i) {
    const Eigen::Vector3f rel = all.points[i] - a;
    const Eigen::Vector3f radial = rel - rel.dot(axis) * axis;
    if (radial.dot(kView) < 0.f) {  // faces the camera
      c.points.push_back(all.points[i]);
      c.colors.push_back(rgb);
    }
  }
}

// A flat leaf facing the camera: a grid of points in the plane z = `z`.
void addLeaf(Cloud& c, const Eigen::Vector3f& corner, float width, float height) {
  for (float x = 0.f; x <= width; x += 0.001f)
    for (float y = 0.f; y <= height; y += 0.001f) {
      c.points.push_back(corner + Eigen::Vector3f(x, y, 0.f));
      c.colors.push_back(kGreen);
    }
}

std::vector<int> allVoxels(const VoxelGrid& g) {
  std::vector<int> v(g.size());
  for (int i = 0; i < g.size(); ++i) v[i] = i;
  return v;
}

float degreesOffUp(const StemModel& m) {
  return std::acos(std::min(1.f, std::abs(m.direction.dot(kUp)))) * 180.f / static_cast<float>(M_PI);
}

float distanceToSegment(const Eigen::Vector3f& p, const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  const Eigen::Vector3f ab = b - a;
  const float t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.f, 1.f);
  return (a + t * ab - p).norm();
}

}  // namespace

TEST(StemModel, FitsTheStemBesideALeafNotTheLeaf) {
  Cloud c;
  const Eigen::Vector3f axis_top(0.02f, -0.10f, 0.45f), axis_bottom(0.02f, 0.03f, 0.45f);
  addVisibleTube(c, axis_bottom, axis_top, 0.006f, kGreen);
  addLeaf(c, {-0.07f, -0.06f, 0.44f}, 0.06f, 0.05f);  // a leaf larger than the stem's band, left of it
  finish(c);
  const VoxelGrid g = VoxelGrid::build(c, 0.003f, 1);
  const StemModel stem = fitStem(g, allVoxels(g), kUp, kView, DetectorConfig{}, 1);
  ASSERT_TRUE(stem.found) << stem.reason;
  EXPECT_GT(std::abs(stem.direction.dot(kUp)), std::cos(3.f * static_cast<float>(M_PI) / 180.f));
  EXPECT_NEAR(stem.radius, 0.006f, 0.002f);
  // The axis lies behind the visible surface, near the true one.
  EXPECT_LT(stem.distance(Eigen::Vector3f(0.02f, -0.03f, 0.45f)), 0.0025f);
  EXPECT_GT(stem.length, 0.1f);
}

// A leaf lying against the stem's side over 70 of its 130 mm fills the
// shell beside the band more than the whole-band test allows; over the
// rest the shells are free, so it is a stem beside a leaf, not a leaf
// (without the test by stretches the fit is rejected as a leaf).
TEST(StemModel, AStemWithALeafAgainstPartOfItIsTheStem) {
  Cloud c;
  const Eigen::Vector3f axis_top(0.02f, -0.10f, 0.45f), axis_bottom(0.02f, 0.03f, 0.45f);
  addVisibleTube(c, axis_bottom, axis_top, 0.006f, kGreen);
  addLeaf(c, {-0.004f, -0.09f, 0.444f}, 0.018f, 0.07f);  // 6 to 24 mm left of the axis, level with its front
  finish(c);
  const VoxelGrid g = VoxelGrid::build(c, 0.0025f, 1);
  const StemModel stem = fitStem(g, allVoxels(g), kUp, kView, DetectorConfig{}, 1);
  ASSERT_TRUE(stem.found) << stem.reason;
  EXPECT_LT(stem.distance(Eigen::Vector3f(0.02f, -0.03f, 0.45f)), 0.0025f);
}

TEST(StemModel, ALeafAloneIsNoStem) {
  Cloud c;
  addLeaf(c, {-0.03f, -0.05f, 0.44f}, 0.06f, 0.06f);
  finish(c);
  const VoxelGrid g = VoxelGrid::build(c, 0.003f, 1);
  const StemModel stem = fitStem(g, allVoxels(g), kUp, kView, DetectorConfig{}, 1);
  EXPECT_FALSE(stem.found);
  EXPECT_FALSE(stem.reason.empty());
}

// Isolated voxels a line happens to thread (leaf tips, background specks
// every 6 mm over 10 cm) are no stem, however straight: too few inliers
// per voxel length. Without that test the same voxels pass as one.
TEST(StemModel, AScatterAlongALineIsNoStem) {
  Cloud c;
  for (float y = -0.06f; y <= 0.04f; y += 0.006f)
    for (int k = 0; k < 3; ++k) {  // a few points in one voxel
      c.points.emplace_back(0.02f + 0.0003f * static_cast<float>(k), y, 0.45f);
      c.colors.push_back(kGreen);
    }
  finish(c);
  const VoxelGrid g = VoxelGrid::build(c, 0.0025f, 1);
  const StemModel scatter = fitStem(g, allVoxels(g), kUp, kView, DetectorConfig{}, 1);
  EXPECT_FALSE(scatter.found);
  EXPECT_NE(scatter.reason.find("too sparse"), std::string::npos) << scatter.reason;
  DetectorConfig any_density;
  any_density.stem_min_inliers_per_voxel = 0.f;
  EXPECT_TRUE(fitStem(g, allVoxels(g), kUp, kView, any_density, 1).found);
}

TEST(StemModel, TheSameSeedGivesTheSameStem) {
  Cloud c;
  addVisibleTube(c, {0.f, 0.03f, 0.4f}, {0.01f, -0.1f, 0.4f}, 0.005f, kGreen);
  addLeaf(c, {0.02f, -0.05f, 0.39f}, 0.04f, 0.03f);
  finish(c);
  const VoxelGrid g = VoxelGrid::build(c, 0.003f, 1);
  const StemModel a = fitStem(g, allVoxels(g), kUp, kView, DetectorConfig{}, 7);
  const StemModel b = fitStem(g, allVoxels(g), kUp, kView, DetectorConfig{}, 7);
  EXPECT_EQ(a.found, b.found);
  EXPECT_EQ(a.point, b.point);
  EXPECT_EQ(a.direction, b.direction);
  EXPECT_EQ(a.radius, b.radius);
}

// A longer, fuller line leaning 30 degrees (a neighbour's stem, a leaf's
// midrib) beside an upright stem: one search over all lines to
// stem_max_tilt_deg takes the leaning one, which holds more voxels; the
// upright-first search takes the stem. Alone, the leaning line is still
// found as the stem, by the wider search.
TEST(StemModel, AnUprightStemWinsOverAFullerLeaningLine) {
  const float lean = 30.f * static_cast<float>(M_PI) / 180.f;
  const Eigen::Vector3f lean_dir(std::sin(lean), -std::cos(lean), 0.f);
  const Eigen::Vector3f lean_bottom(0.03f, 0.05f, 0.45f), lean_top = lean_bottom + 0.18f * lean_dir;
  Cloud both;
  addVisibleTube(both, {-0.04f, 0.03f, 0.45f}, {-0.04f, -0.07f, 0.45f}, 0.005f, kGreen);
  addVisibleTube(both, lean_bottom, lean_top, 0.006f, kGreen);
  finish(both);
  const VoxelGrid g = VoxelGrid::build(both, 0.0025f, 1);
  DetectorConfig one_search;
  one_search.stem_preferred_tilt_deg = one_search.stem_max_tilt_deg;
  for (std::uint32_t seed = 1; seed <= 3; ++seed) {
    const StemModel upright_first = fitStem(g, allVoxels(g), kUp, kView, DetectorConfig{}, seed);
    const StemModel fullest = fitStem(g, allVoxels(g), kUp, kView, one_search, seed);
    ASSERT_TRUE(upright_first.found) << upright_first.reason;
    ASSERT_TRUE(fullest.found) << fullest.reason;
    EXPECT_LT(degreesOffUp(upright_first), 2.f) << "seed " << seed;
    EXPECT_LT(upright_first.distance(Eigen::Vector3f(-0.04f, -0.02f, 0.45f)), 0.0025f) << "seed " << seed;
    EXPECT_NEAR(degreesOffUp(fullest), 30.f, 2.f) << "seed " << seed;
  }
  Cloud leaning_only;
  addVisibleTube(leaning_only, lean_bottom, lean_top, 0.006f, kGreen);
  finish(leaning_only);
  const VoxelGrid lg = VoxelGrid::build(leaning_only, 0.0025f, 1);
  const StemModel leaning = fitStem(lg, allVoxels(lg), kUp, kView, DetectorConfig{}, 1);
  ASSERT_TRUE(leaning.found) << leaning.reason;
  EXPECT_NEAR(degreesOffUp(leaning), 30.f, 2.f);
}

// A peduncle hanging in front of the stem's upper half, 14 mm in front of
// its surface (inside the first band's 15 mm, outside the refit band's
// 10 mm), pulls the first fit's axis 4 degrees off in depth; the refits to
// the narrower band drop it. The fit with a refit band as wide as the first
// is the fit before the refits, so the same cloud shows it tilted.
TEST(StemModel, APeduncleInFrontOfTheStemDoesNotTiltItsAxis) {
  Cloud c;
  addVisibleTube(c, {0.02f, 0.03f, 0.45f}, {0.02f, -0.10f, 0.45f}, 0.006f, kGreen);
  addTube(c, {0.02f, -0.10f, 0.430f}, {0.02f, -0.03f, 0.430f}, 0.0015f, kGreen);
  finish(c);
  const VoxelGrid g = VoxelGrid::build(c, 0.0025f, 1);
  DetectorConfig without_refit;
  without_refit.stem_refit_band_depth = without_refit.stem_band_depth;
  for (std::uint32_t seed = 1; seed <= 3; ++seed) {
    const StemModel refitted = fitStem(g, allVoxels(g), kUp, kView, DetectorConfig{}, seed);
    const StemModel first = fitStem(g, allVoxels(g), kUp, kView, without_refit, seed);
    ASSERT_TRUE(refitted.found) << refitted.reason;
    ASSERT_TRUE(first.found) << first.reason;
    EXPECT_LT(degreesOffUp(refitted), 1.f) << "seed " << seed;
    EXPECT_GT(degreesOffUp(first), 2.5f) << "seed " << seed;
    EXPECT_LT(refitted.distance(Eigen::Vector3f(0.02f, -0.03f, 0.45f)), 0.0025f) << "seed " << seed;
  }
}

TEST(BandCount, DotAddsUpAsEigensDotBitForBit) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  int differs = 0;
  for (int i = 0; i < 10000; ++i) {
    const Eigen::Vector3f a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng));
    differs += dotAsEigen(a.x(), a.y(), a.z(), b.x(), b.y(), b.z()) != a.dot(b);
  }
  EXPECT_EQ(differs, 0);  // left to right, (a0 b0 + a1 b1) + a2 b2, differs for about a third
}

// Random centroids about a line, with the band's and the depth band's
// widths taken from centroids' own offsets so some lie exactly on an edge:
// the counts must be the plain loop's over Eigen vectors.
TEST(BandCount, CountsAsThePlainLoopOverEigenVectors) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-0.02f, 0.02f);
  for (int trial = 0; trial < 50; ++trial) {
    const int n = 1 + trial * 13;
    std::vector<Eigen::Vector3f> c;
    PointColumns columns;
    for (int k = 0; k < n; ++k) {
      c.emplace_back(u(rng), u(rng), 0.45f + u(rng));
      columns.push_back(c.back());
    }
    const Eigen::Vector3f p = c[0] + Eigen::Vector3f(u(rng), u(rng), u(rng)) * 0.1f;
    const Eigen::Vector3f lateral = Eigen::Vector3f(1.f, 0.1f * u(rng), 0.2f).normalized();
    const Eigen::Vector3f depth = lateral.cross(Eigen::Vector3f(0.f, -1.f, 0.f)).normalized();
    const float band = std::abs((c[n / 2] - p).dot(lateral)) * 0.5f;  // c[n / 2] on the shell's outer edge
    const float depth_band = std::abs((c[n / 3] - p).dot(depth));
    BandCounts plain;
    for (const Eigen::Vector3f& q : c) {
      const Eigen::Vector3f r = q - p;
      if (std::abs(r.dot(depth)) > depth_band) continue;
      const float l = r.dot(lateral);
      plain.in += std::abs(l) <= band;
      plain.right += l > band && l <= 2.f * band;
      plain.left += l < -band && l >= -2.f * band;
    }
    const BandCounts soa = countInBand(columns, p, lateral, depth, band, depth_band);
    EXPECT_EQ(soa.in, plain.in) << "trial " << trial;
    EXPECT_EQ(soa.left, plain.left) << "trial " << trial;
    EXPECT_EQ(soa.right, plain.right) << "trial " << trial;
  }
}

// Fruit of radius 20 mm at z = 0.45 m; its peduncle runs from the fruit top
// along `peduncle` to a vertical stem of radius 6 mm through `stem_x`.
struct BuiltScene {
  Cloud cloud;
  std::vector<Eigen::Vector3f> peduncle;
  Eigen::Vector3f stem_x;
};

BuiltScene builtScene(const std::vector<Eigen::Vector3f>& peduncle, const Eigen::Vector3f& stem_x) {
  BuiltScene s{{}, peduncle, stem_x};
  addSphere(s.cloud, {0.f, 0.f, 0.45f}, 0.02f, kRed);
  for (std::size_t i = 0; i + 1 < peduncle.size(); ++i)
    addVisibleTube(s.cloud, peduncle[i], peduncle[i + 1], 0.0022f, kGreen);
  addVisibleTube(s.cloud, stem_x + Eigen::Vector3f(0, 0.04f, 0), stem_x + Eigen::Vector3f(0, -0.12f, 0), 0.006f,
                 kGreen);
  finish(s.cloud);
  return s;
}

void expectCutOnThePeduncle(const BuiltScene& s, const char* direction, const DetectorConfig& config = {}) {
  const Detector detector(config, shippedStats(), trainedRedModel());
  const Trace t = detector.run(std::make_shared<const Cloud>(s.cloud), kUp);
  ASSERT_EQ(t.targets.size(), 1u);
  const TargetTrace& target = t.targets[0];
  ASSERT_TRUE(target.accepted) << target.reason;
  ASSERT_TRUE(target.stem.found) << target.stem.reason;
  // The scoring rules (docs/format.md "Scoring"): within radius + 4 mm of the centreline, between 15 and
  // 85 % of its length, and more than stem radius + 3 mm from the stem axis.
  float best = 1e9f, at = 0.f, length = 0.f;
  for (std::size_t i = 0; i + 1 < s.peduncle.size(); ++i) {
    const float dist = distanceToSegment(target.cutting_point, s.peduncle[i], s.peduncle[i + 1]);
    const Eigen::Vector3f ab = s.peduncle[i + 1] - s.peduncle[i];
    if (dist < best) {
      best = dist;
      at = length + std::clamp((target.cutting_point - s.peduncle[i]).dot(ab) / ab.squaredNorm(), 0.f, 1.f) * ab.norm();
    }
    length += ab.norm();
  }
  EXPECT_LT(best, 0.0022f + 0.004f);
  EXPECT_GT(at / length, 0.15f);
  EXPECT_LT(at / length, 0.85f);
  const Eigen::Vector3f off_axis = target.cutting_point - s.stem_x;
  EXPECT_GT(std::hypot(off_axis.x(), off_axis.z()), 0.006f + 0.003f) << "a stem cut";
  // The trace is a chain from a fruit node through peduncle nodes to a stem node.
  const DirectionTrace& d = target.directions[target.chosen_direction];
  EXPECT_EQ(d.name, "traced");
  EXPECT_EQ(d.node_roles.front(), NodeRole::Fruit);
  EXPECT_EQ(d.node_roles.back(), NodeRole::Stem);
  EXPECT_EQ(d.node_roles[d.choice.node], NodeRole::Peduncle);
  EXPECT_EQ(d.paths.paths.size(), 1u);
  const auto j = nlohmann::json::parse(detectionJson(t, "x.pcd"));
  ASSERT_EQ(j["targets"].size(), 1u);
  // Reported "vertical" when the chain at the cut is within 45 degrees of up.
  Eigen::Vector3f axis;
  for (int k = 0; k < 3; ++k) axis[k] = j["targets"][0]["search_axis"][k].get<float>();
  const bool vertical = std::abs(axis.normalized().dot(kUp.normalized())) >= std::cos(0.25f * 3.14159265f);
  EXPECT_EQ(j["targets"][0]["direction"], vertical ? "vertical" : "horizontal");
  if (direction) {
    EXPECT_EQ(j["targets"][0]["direction"], direction);
  }
}

// The scene's one target is rejected, for a reason holding `reason`.
void expectOneTargetRejected(const BuiltScene& s, const DetectorConfig& config, const char* reason) {
  const Detector detector(config, shippedStats(), trainedRedModel());
  const Trace t = detector.run(std::make_shared<const Cloud>(s.cloud), kUp);
  ASSERT_EQ(t.targets.size(), 1u);
  EXPECT_FALSE(t.targets[0].accepted);
  EXPECT_NE(t.targets[0].reason.find(reason), std::string::npos) << t.targets[0].reason;
}

TEST(TracedPeduncle, VerticalPeduncleToAStemBeside) {
  const Eigen::Vector3f top(0.f, -0.02f, 0.45f);
  expectCutOnThePeduncle(builtScene({top, {0.004f, -0.046f, 0.45f}, {0.018f, -0.052f, 0.45f}}, {0.026f, 0.f, 0.45f}),
                         "vertical");
}

TEST(TracedPeduncle, LandscapePeduncleToAStemFarToTheSide) {
  const Eigen::Vector3f top(0.f, -0.02f, 0.45f);
  expectCutOnThePeduncle(builtScene({top, {0.f, -0.024f, 0.45f}, {0.034f, -0.027f, 0.45f}}, {0.042f, 0.f, 0.45f}),
                         "horizontal");
}

TEST(TracedPeduncle, AFruitHangingAgainstTheStemIsCutOnItsPeduncleNotAtTheContact) {
  // The fruit's side nearly touches the stem (2 mm gap), the peduncle arcs
  // up and over to it: the shortest way from fruit to stem is the contact.
  // The arc turns from vertical to horizontal near its middle, so either
  // direction may be reported, as long as it is the chain's at the cut.
  const Eigen::Vector3f top(0.f, -0.02f, 0.45f);
  expectCutOnThePeduncle(builtScene({top, {0.004f, -0.036f, 0.45f}, {0.016f, -0.044f, 0.45f}, {0.022f, -0.046f, 0.45f}},
                                    {0.028f, 0.f, 0.45f}),
                         nullptr);
}

// The peduncle comes within 5.5 mm of the stem's surface 6 mm above the
// fruit top and runs up beside it to join it 27 mm up: the cut must fall on
// it, clear of the stem.
BuiltScene peduncleAlongTheStem() {
  const Eigen::Vector3f top(0.f, -0.02f, 0.45f);
  return builtScene({top, {0.0085f, -0.026f, 0.45f}, {0.0085f, -0.042f, 0.45f}, {0.013f, -0.047f, 0.45f}},
                    {0.020f, 0.f, 0.45f});
}

TEST(TracedPeduncle, APeduncleRunningBesideTheStemIsCutClearOfIt) {
  expectCutOnThePeduncle(peduncleAlongTheStem(), nullptr);
}

TEST(TracedPeduncle, OfTwoWaysToTheStemTheLongerFreeOneIsCut) {
  // A short green stub (a sepal or a leaf's edge) joins the fruit's side to
  // the stem low down; it is the nearest junction, and a cut fits on it. The
  // peduncle leaves the fruit top and arcs over to the stem higher up.
  const Eigen::Vector3f top(0.f, -0.02f, 0.45f), stem_x(0.036f, 0.f, 0.45f);
  BuiltScene s =
      builtScene({top, {0.004f, -0.046f, 0.45f}, {0.018f, -0.054f, 0.45f}, {0.028f, -0.056f, 0.45f}}, stem_x);
  Cloud stub;
  addVisibleTube(stub, {0.0185f, -0.008f, 0.45f}, {0.031f, -0.008f, 0.45f}, 0.0022f, kGreen);
  s.cloud.points.insert(s.cloud.points.end(), stub.points.begin(), stub.points.end());
  s.cloud.colors.insert(s.cloud.colors.end(), stub.colors.begin(), stub.colors.end());
  finish(s.cloud);
  expectCutOnThePeduncle(s, nullptr);
}

TEST(TracedPeduncle, AStepInDepthAfterTheAttachmentCountsAsLength) {
  // A peduncle leaves the fruit's silhouette sideways towards a stem beside
  // it; a voxel past its attachment (the stub) it continues 5 mm further
  // back along the line of sight, with no points in between, and beyond the
  // fruit's reach. That first step of the chain is along the peduncle, not
  // off the fruit's front surface: its length counts.
  const Eigen::Vector3f side(0.016f, -0.012f, 0.4495f), stem_x(0.0395f, 0.f, 0.4586f);
  BuiltScene s{
      {}, {side, {0.0224f, -0.012f, 0.4495f}, {0.0228f, -0.012f, 0.4548f}, {0.0335f, -0.012f, 0.4548f}}, stem_x};
  addSphere(s.cloud, {0.f, 0.f, 0.45f}, 0.02f, kRed);
  addVisibleTube(s.cloud, s.peduncle[0], s.peduncle[1], 0.0022f, kGreen);
  addVisibleTube(s.cloud, s.peduncle[2], s.peduncle[3], 0.0022f, kGreen);
  addVisibleTube(s.cloud, stem_x + Eigen::Vector3f(0, 0.04f, 0), stem_x + Eigen::Vector3f(0, -0.12f, 0), 0.006f,
                 kGreen);
  finish(s.cloud);
  expectCutOnThePeduncle(s, nullptr);
  const Trace t =
      Detector(DetectorConfig{}, shippedStats(), trainedRedModel()).run(std::make_shared<const Cloud>(s.cloud), kUp);
  const SliceGraph& chain = t.targets.at(0).directions.at(0).graph;
  ASSERT_GE(chain.nodes.size(), 3u);
  // The chain starts on the stub; its first step is the one back in depth.
  EXPECT_GT(std::abs(chain.nodes[1].center.z() - chain.nodes[0].center.z()), 0.004f);
  EXPECT_GT(chain.nodes[1].distance, 0.001f) << "the step in depth after the attachment added no length";
}

TEST(TracedPeduncle, SepalsBesideTheAttachmentDoNotHideAShortPeduncle) {
  // A short peduncle leaves the fruit's side for a stem 16 mm away; a
  // sepal 10 mm long lies across it just past the attachment. The free part
  // holds two nodes, the sepal's (wider than a peduncle) and a thin one: the
  // thinner says a peduncle is there (the upper median rejected it).
  const Eigen::Vector3f side(0.016f, -0.012f, 0.4495f), stem_x(0.038f, 0.f, 0.45f);
  BuiltScene s = builtScene({side, {0.032f, -0.012f, 0.45f}}, stem_x);
  for (float y = -0.017f; y <= -0.007f; y += 0.0008f)
    for (float x = 0.023f; x <= 0.026f; x += 0.0008f) {
      s.cloud.points.push_back({x, y, 0.4475f});
      s.cloud.colors.push_back(kGreen);
    }
  finish(s.cloud);
  expectCutOnThePeduncle(s, nullptr);
  const Trace t =
      Detector(DetectorConfig{}, shippedStats(), trainedRedModel()).run(std::make_shared<const Cloud>(s.cloud), kUp);
  const DirectionTrace& d = t.targets.at(0).directions.at(0);
  const PeduncleStats stats = shippedStats();
  const double peduncle_max_width = stats.mu_w + DetectorConfig{}.stem_min_width_sigmas * stats.sigma_w;
  ASSERT_EQ(d.choice.segment_end - d.choice.segment_begin, 1) << "a free part of two nodes";
  EXPECT_GT(d.graph.nodes[static_cast<std::size_t>(d.choice.segment_begin)].width, peduncle_max_width) << "the sepal";
  EXPECT_LE(d.graph.nodes[static_cast<std::size_t>(d.choice.segment_end)].width, peduncle_max_width);
}

TEST(TracedPeduncle, RedVoxelsTheExpansionFoundTouchingTheFruitAreTheFruit) {
  // The fruit's top cap (its red voxels within 6 mm of the top) is not in
  // the cluster, as when the sparse voxels there mix the calyx's green with
  // red: the expansion finds those voxels, and the peduncle leaves from
  // them. Taken for another fruit they wall the peduncle off ("no path");
  // touching the cluster's voxels, they are its fruit.
  const Eigen::Vector3f top(0.f, -0.02f, 0.45f);
  const BuiltScene s = builtScene({top, {0.004f, -0.046f, 0.45f}, {0.018f, -0.052f, 0.45f}}, {0.026f, 0.f, 0.45f});
  const DetectorConfig config;
  const VoxelGrid g = VoxelGrid::build(s.cloud, config.dense_voxel_size, 1);
  const ColorModel model = trainedRedModel();
  std::vector<std::uint8_t> tomato(static_cast<std::size_t>(g.size()));
  PeduncleTraceInput in;
  in.dense = &g;
  in.cloud = &s.cloud;
  in.dense_is_tomato = &tomato;
  in.fruit_top = top;
  std::vector<int> cap, others;
  for (int v = 0; v < g.size(); ++v) {
    tomato[static_cast<std::size_t>(v)] = model.isTomato(g.meanColor(v)) ? 1 : 0;
    if (!tomato[static_cast<std::size_t>(v)])
      others.push_back(v);
    else if (g.centroid(v).y() < top.y() + 0.006f)
      cap.push_back(v);
    else
      in.region.push_back(v);
  }
  ASSERT_FALSE(cap.empty());
  in.cluster_voxel_count = static_cast<int>(in.region.size());
  in.region.insert(in.region.end(), cap.begin(), cap.end());
  in.region.insert(in.region.end(), others.begin(), others.end());
  const StemModel stem = fitStem(g, others, kUp, kView, config, 1);
  ASSERT_TRUE(stem.found) << stem.reason;
  const DirectionTrace d = tracePeduncle(in, stem, shippedStats(), config, 1);
  ASSERT_TRUE(d.choice.accepted) << d.choice.reason;
  const Eigen::Vector3f cut = d.graph.nodes.at(static_cast<std::size_t>(d.choice.node)).center;
  float nearest = 1e9f;
  for (std::size_t i = 0; i + 1 < s.peduncle.size(); ++i)
    nearest = std::min(nearest, distanceToSegment(cut, s.peduncle[i], s.peduncle[i + 1]));
  EXPECT_LT(nearest, 0.0022f + 0.004f);
}

TEST(TracedPeduncle, NoCutWithinMinFruitClearanceOfTheAttachment) {
  const Eigen::Vector3f top(0.f, -0.02f, 0.45f);
  const BuiltScene s = builtScene({top, {0.004f, -0.046f, 0.45f}, {0.018f, -0.052f, 0.45f}}, {0.026f, 0.f, 0.45f});
  const auto cloud = std::make_shared<const Cloud>(s.cloud);
  // Half the traced length: the nodes before it may not be the cut, so the
  // cut moves past the middle, and no node before it is a peduncle node.
  const Trace base = Detector(DetectorConfig{}, shippedStats(), trainedRedModel()).run(cloud, kUp);
  ASSERT_TRUE(base.targets.at(0).accepted) << base.targets.at(0).reason;
  const SliceGraph& chain = base.targets[0].directions[0].graph;
  DetectorConfig config;
  config.min_fruit_clearance = 0.5f * chain.nodes.back().distance;
  const Trace t = Detector(config, shippedStats(), trainedRedModel()).run(cloud, kUp);
  ASSERT_TRUE(t.targets.at(0).accepted) << t.targets.at(0).reason;
  const DirectionTrace& d = t.targets[0].directions[0];
  EXPECT_GE(d.graph.nodes[d.choice.node].distance, config.min_fruit_clearance);
  int peduncle_nodes = 0;
  for (std::size_t k = 0; k < d.graph.nodes.size(); ++k) {
    if (d.node_roles[k] != NodeRole::Peduncle) continue;
    ++peduncle_nodes;
    EXPECT_GE(d.graph.nodes[k].distance, config.min_fruit_clearance) << "node " << k;
  }
  EXPECT_GT(peduncle_nodes, 0);
  // Clearance beyond the stem: no node may be cut, and the target says why.
  config.min_fruit_clearance = 1.f;
  const Trace none = Detector(config, shippedStats(), trainedRedModel()).run(cloud, kUp);
  EXPECT_FALSE(none.targets.at(0).accepted);
  EXPECT_FALSE(none.targets[0].reason.empty());
}

TEST(TracedPeduncle, RejectsWithAReasonWhenNoPeduncleJoinsFruitAndStem) {
  Cloud c;
  addSphere(c, {0.f, 0.f, 0.45f}, 0.02f, kRed);
  addVisibleTube(c, {0.05f, 0.04f, 0.45f}, {0.05f, -0.12f, 0.45f}, 0.006f, kGreen);  // a stem, nothing joins it
  finish(c);
  const Detector detector(DetectorConfig{}, shippedStats(), trainedRedModel());
  const Trace t = detector.run(std::make_shared<const Cloud>(c), kUp);
  ASSERT_EQ(t.targets.size(), 1u);
  EXPECT_FALSE(t.targets[0].accepted);
  EXPECT_NE(t.targets[0].reason.find("not visible"), std::string::npos) << t.targets[0].reason;
}

TEST(TracedPeduncle, AFruitBeyondTheTargetRangeIsRejectedAsNotVisible) {
  // The vertical scene, 0.6 m farther away (1.05 m, beyond max_target_range):
  // where a peduncle is a pixel or two wide.
  const Eigen::Vector3f top(0.f, -0.02f, 0.45f);
  BuiltScene s = builtScene({top, {0.004f, -0.046f, 0.45f}, {0.018f, -0.052f, 0.45f}}, {0.026f, 0.f, 0.45f});
  for (auto& p : s.cloud.points) p.z() += 0.6f;
  const Detector detector(DetectorConfig{}, shippedStats(), trainedRedModel());
  const Trace far = detector.run(std::make_shared<const Cloud>(s.cloud), kUp);
  ASSERT_EQ(far.targets.size(), 1u);
  EXPECT_FALSE(far.targets[0].accepted);
  EXPECT_NE(far.targets[0].reason.find("not visible at this range"), std::string::npos) << far.targets[0].reason;
  // With no range limit the same fruit is traced and cut.
  DetectorConfig unlimited;
  unlimited.max_target_range = 0.f;
  const Trace t =
      Detector(unlimited, shippedStats(), trainedRedModel()).run(std::make_shared<const Cloud>(s.cloud), kUp);
  ASSERT_EQ(t.targets.size(), 1u);
  EXPECT_TRUE(t.targets[0].accepted) << t.targets[0].reason;
}

TEST(TracedPeduncle, PaperMethodStaysSelectable) {
  const DetectorConfig paper = paperMethodConfig();
  EXPECT_EQ(paper.cut_search, "dag");
  EXPECT_FLOAT_EQ(paper.growth_floor_below_top, 0.003f);
  EXPECT_FLOAT_EQ(paper.occlusion_bridge_depth, 0.f);
  EXPECT_FLOAT_EQ(paper.max_target_range, 0.f);
  EXPECT_FLOAT_EQ(paper.far_from, 0.f);  // no far steps: the paper's voxels everywhere
  EXPECT_EQ(DetectorConfig{}.cut_search, "trace");
  // A config file can select either; anything else is an error.
  EXPECT_EQ(configFromJsonText(R"({"cut_search": "dag"})", "x.json").cut_search, "dag");
  EXPECT_THROW(configFromJsonText(R"({"cut_search": "both"})", "x.json"), InputError);
}

TEST(TracedPeduncle, APeduncleJoiningTheStemJustAboveTheContactIsFoundRoundIt) {
  // The fruit's side rests 1 mm from the stem and its peduncle arcs up and
  // comes down to join the stem just above that contact: the shortest-path
  // tree from the fruit gives the peduncle's junction to the contact (a step
  // or two), so every path is too short. Barring the contact and searching
  // again finds the way round by the peduncle.
  const Eigen::Vector3f top(0.f, -0.02f, 0.45f);
  const BuiltScene s = builtScene({top,
                                   {0.0063f, -0.0237f, 0.45f},
                                   {0.0123f, -0.0212f, 0.45f},
                                   {0.0164f, -0.0182f, 0.45f},
                                   {0.0188f, -0.0157f, 0.45f}},
                                  {0.027f, 0.f, 0.45f});
  DetectorConfig config;
  config.trace_contact_passes = 0;
  expectOneTargetRejected(s, config, "touches the stem");
  config.trace_contact_passes = 2;
  expectCutOnThePeduncle(s, nullptr, config);
}

// The scene without the points `missing` says the camera lost.
template <typename Missing>
void removePoints(BuiltScene& s, Missing missing) {
  Cloud kept;
  for (std::size_t i = 0; i < s.cloud.size(); ++i) {
    if (missing(s.cloud.points[i])) continue;
    kept.points.push_back(s.cloud.points[i]);
    kept.colors.push_back(s.cloud.colors[i]);
  }
  finish(kept);
  s.cloud = kept;
}

// No path from fruit to stem without jumping missing voxels; with the
// default jump the peduncle is cut.
void expectFoundOnlyByJumpingGaps(const BuiltScene& s) {
  DetectorConfig config;
  config.trace_gap_voxels = 0;
  expectOneTargetRejected(s, config, "no path");
  config.trace_gap_voxels = DetectorConfig{}.trace_gap_voxels;
  expectCutOnThePeduncle(s, nullptr, config);
}

TEST(TracedPeduncle, AOneVoxelHoleInThePeduncleIsJumpedWhereNoPathExists) {
  // A peduncle 3 to 5 pixels wide loses a voxel's points to noise or a thin
  // occluder: a band across its middle holds no points. Without jumping the
  // hole no path leads from the fruit to the stem.
  const Eigen::Vector3f top(0.f, -0.02f, 0.45f);
  BuiltScene s = builtScene({top, {0.004f, -0.046f, 0.45f}, {0.018f, -0.052f, 0.45f}}, {0.026f, 0.f, 0.45f});
  const float hole_y = -0.036f, hole_height = 0.003f;
  removePoints(
      s, [&](const Eigen::Vector3f& p) { return std::abs(p.y() - hole_y) < 0.5f * hole_height && p.x() < 0.012f; });
  expectFoundOnlyByJumpingGaps(s);
}

TEST(TracedPeduncle, AJumpOverMissingVoxelsMayLandOnTheStem) {
  // Where the peduncle joins the stem a thin structure loses its points
  // (noise, a hole at the junction): the peduncle's last voxels stop short
  // of the stem, farther than trace_stem_contact from its surface and not
  // beside a stem voxel. Where no path exists, a jump over missing voxels
  // onto the stem ends the path as a step onto it would (table1 seeds
  // 1-29: 10 such peduncles found).
  const Eigen::Vector3f top(0.f, -0.02f, 0.45f);
  BuiltScene s = builtScene({top, {0.004f, -0.046f, 0.45f}, {0.020f, -0.052f, 0.45f}}, {0.026f, 0.f, 0.45f});
  const float stem_surface_x = 0.026f - 0.006f, missing = 0.0045f;
  removePoints(s, [&](const Eigen::Vector3f& p) {
    return p.x() > stem_surface_x - missing && p.x() < stem_surface_x && p.y() < -0.042f;
  });
  expectFoundOnlyByJumpingGaps(s);
}

TEST(TracedPeduncle, APeduncleJoiningTheStemsBackEndsWhereTheStemHidesIt) {
  // The stem stands 35 mm nearer the camera than the fruit's centre, and the
  // peduncle runs forward to join the stem's back: its last stretch lies
  // behind the stem's silhouette, out of view. Its last visible voxels lie
  // farther than trace_stem_contact from the stem's surface and, in depth,
  // more than a jump behind the stem's visible (front) voxels: without
  // trace_hidden_contact no path ends at the stem.
  const Eigen::Vector3f top(0.f, -0.02f, 0.45f), stem_x(0.024f, 0.f, 0.415f);
  const float stem_radius = 0.006f, junction_angle = 0.35f;  // from straight behind the axis, in radians
  BuiltScene s = builtScene({top,
                             {0.006f, -0.032f, 0.447f},
                             {stem_x.x() - stem_radius * std::sin(junction_angle), -0.038f,
                              stem_x.z() + stem_radius * std::cos(junction_angle)}},
                            stem_x);
  removePoints(s, [&](const Eigen::Vector3f& p) {  // behind the stem, as the camera at the origin sees it
    const float ray_to_axis = std::abs(stem_x.x() * p.z() - stem_x.z() * p.x()) / std::hypot(p.x(), p.z());
    return p.z() > stem_x.z() && ray_to_axis < stem_radius;
  });
  DetectorConfig config;
  config.trace_hidden_contact = 0.f;
  expectOneTargetRejected(s, config, "no path");
  expectCutOnThePeduncle(s, nullptr);
}

// A table1 scene made by the generator and read back through its files, as
// `cutpoint detect` meets it (RGB-D PNGs).
struct GeneratedCapture {
  synth::GeneratedScene scene;
  Capture capture;
};
GeneratedCapture generatedTable1Scene(std::uint64_t seed, std::size_t index, const char* dir_name) {
  synth::PlanRequest request;
  request.preset = "table1";
  request.seed = seed;
  const std::vector<synth::ScenePlan> plans = synth::planScenes(request);
  if (plans.size() <= index) throw std::runtime_error("table1 plans fewer scenes than asked");
  const std::filesystem::path dir = freshDir(dir_name);
  GeneratedCapture out{synth::generateScene(plans[index]), {}};
  synth::writeScene(out.scene, plans[index], dir.string());
  out.capture = loadCapture((dir / (plans[index].name + ".rgbd.json")).string());
  return out;
}

// The accepted cutting points of a trace, scored against the ground truth.
SceneScore scoreAccepted(const Trace& t, const GroundTruth& gt) {
  std::vector<Eigen::Vector3d> points;
  for (const TargetTrace& target : t.targets)
    if (target.accepted) points.push_back(target.cutting_point.cast<double>());
  return scoreScene(gt, points);
}

// A generated scene's accepted cutting points with `config`, scored.
SceneScore scoreGenerated(const GeneratedCapture& g, const DetectorConfig& config) {
  const Trace t = Detector::fromConfig(config).run(std::make_shared<const Cloud>(g.capture.cloud),
                                                   g.capture.up.value_or(g.scene.up));
  return scoreAccepted(t, g.scene.gt);
}

// The default detector on a generated table1 scene: no stem cut, no false
// positive, and ground-truth target `target` detected.
void expectDetectedCleanly(std::uint64_t seed, std::size_t index, const char* dir_name, std::size_t target) {
  const GeneratedCapture g = generatedTable1Scene(seed, index, dir_name);
  ASSERT_GT(g.scene.gt.targets.size(), target);
  const SceneScore score = scoreGenerated(g, DetectorConfig{});
  EXPECT_EQ(score.count(PointOutcome::StemCut), 0);
  EXPECT_EQ(score.count(PointOutcome::FalsePositive), 0);
  EXPECT_TRUE(score.target_detected[target]);
}

// Table1 seed 6, scene 139, target 1: a peduncle that runs along its stem's
// side over its last third; the fit is 1.7 mm off and its radius 0.8 mm
// small, so part of that stretch reads as clear of the stem. With it counted
// in the free part, the cut fell 2.8 mm from the true surface: a stem cut.
// Ending the free part where it first meets the stem cuts the peduncle.
// (Made by the generator: if a generator change moves this scene, pick
// another stem cut of a held-out seed from `eval --csv`.)
TEST(TracedPeduncle, AFreePartEndsWhereItFirstMeetsTheStem) {
  expectDetectedCleanly(6, 139, "free_part_meets_stem", 1);
}

// Table1 seed 7, scene 125: a ripe truss that is no target (too few
// visible peduncle points) beside target 0. With d(n)'s expected value at
// half the whole trace its chain held a node within the statistics and
// was cut, a false positive; centred, as the cut is, on half the way to
// where the free part meets the stem, its lowest D is 9.35, over the 9.21
// limit. (A marginal case made by the generator: if a generator change
// moves it, pick another from `eval --csv`.)
TEST(TracedPeduncle, DIsCentredWhereTheCutAims) { expectDetectedCleanly(7, 125, "d_centred_on_free_part", 0); }

// Table1 seed 3, scene 30: a fruit 1 mm from its stem, with an 11 mm
// peduncle leaving its top 22 mm from the stem's surface. Without the
// contact passes the chains found leave the fruit's side near the contact
// (the one reported 15 mm from the top) and reach the stem within a
// millimetre of trace: too short to cut clear of it. Treated as a contact
// too, such a chain is barred and the search goes round by the peduncle.
// (Made by the generator and the shipped colour model: if a change to
// either moves this scene, pick another target that `eval --csv` reports
// "too short" with trace_contact_passes 0 and detected with the default.)
TEST(TracedPeduncle, AChainTooShortToCutAtAContactIsBarredLikeTheContact) {
  const GeneratedCapture g = generatedTable1Scene(3, 30, "too_short_at_contact");
  ASSERT_FALSE(g.scene.gt.targets.empty());
  const auto cloud = std::make_shared<const Cloud>(g.capture.cloud);
  // The shipped statistics and colour model, as `cutpoint detect` runs.
  auto detectedTargetZero = [&](const DetectorConfig& config, std::string& reason) {
    const Trace t = Detector::fromConfig(config).run(cloud, g.capture.up.value_or(g.scene.up));
    const SceneScore score = scoreAccepted(t, g.scene.gt);
    EXPECT_EQ(score.count(PointOutcome::StemCut), 0);
    EXPECT_EQ(score.count(PointOutcome::FalsePositive), 0);
    reason.clear();
    for (const TargetTrace& target : t.targets)
      if ((target.fruit_top.cast<double>() - g.scene.gt.targets[0].fruit_top).norm() < 0.02) reason = target.reason;
    return bool(score.target_detected[0]);
  };
  DetectorConfig config;
  config.trace_contact_passes = 0;
  std::string reason;
  EXPECT_FALSE(detectedTargetZero(config, reason));
  EXPECT_NE(reason.find("too short"), std::string::npos) << reason;
  config.trace_contact_passes = DetectorConfig{}.trace_contact_passes;
  EXPECT_TRUE(detectedTargetZero(config, reason)) << reason;
}

// Table1 seed 24, scene 74, target 1: a 36 mm peduncle in plain view beside
// a stem leaning 20 degrees, its fruit 1.4 mm from the stem. The first
// search reaches the stem at the contact, needing no jump over missing
// voxels; the contact passes, with the contact barred, found no way round,
// for the way round by the peduncle has a hole that only a jump crosses.
// Now any search that finds nothing jumps holes, a contact pass's too.
// (Made by the generator: if a generator change moves this scene,
// pick another target of `eval --csv` that trace_contact_passes 0 leaves
// "touches the stem" and the default detects.)
TEST(TracedPeduncle, AContactPassJumpsHolesInTheWayRound) {
  expectDetectedCleanly(24, 74, "contact_pass_jumps_holes", 1);
}

// Table1 seed 8, scene 29, target 0: a fruit 1.2 mm from its stem with a
// 32 mm peduncle in plain view. The first search's chains cross the
// contact; one of them was long enough to be judged by its width or D and
// was rejected, and a judged chain ended the contact passes: the target
// was rejected as "too short to cut clear of the stem" (the first chain's
// reason). Now such a chain is barred whole and the passes go on round it
// to the peduncle.
// (Made by the generator: if a generator change moves this scene, pick
// another target of `eval --csv` that the detector before 'barred whole'
// left "too short" and the default detects.)
TEST(TracedPeduncle, AJudgedChainIsBarredAndThePassesGoRoundIt) {
  expectDetectedCleanly(8, 29, "judged_chain_barred", 0);
}

// Table1 seed 18, scene 59, target 1: a 36 mm peduncle whose chosen node
// lies 6.8 mm in front of its centreline, 1.4 mm beside it: off the
// peduncle by the 6.9 mm tolerance, a false positive. Moved back along its
// ray to its free part's axis it lies 1.6 mm from the centreline.
// (Made by the generator: if a generator change moves this scene, pick
// another target of `eval --csv` that near_cut_axis_clearance 0 leaves
// "off the peduncle" and the default detects.)
TEST(TracedPeduncle, ANearCutMovesBackOntoItsFreePartsAxis) {
  const GeneratedCapture g = generatedTable1Scene(18, 59, "near_cut_on_axis");
  ASSERT_GT(g.scene.gt.targets.size(), 1u);
  const auto score = [&](float clearance) {
    DetectorConfig config;
    config.near_cut_axis_clearance = clearance;
    return scoreGenerated(g, config);
  };
  const SceneScore on_face = score(0.f);
  EXPECT_FALSE(on_face.target_detected[1]);
  EXPECT_EQ(on_face.count(PointOutcome::FalsePositive), 1);
  const SceneScore on_axis = score(DetectorConfig{}.near_cut_axis_clearance);
  EXPECT_TRUE(on_axis.target_detected[1]);
  EXPECT_EQ(on_axis.count(PointOutcome::FalsePositive), 0);
  EXPECT_EQ(on_axis.count(PointOutcome::StemCut), 0);
}

// No stem cut and no false positive in generated table1 scene `index` of
// `seed` (whatever its targets' fate).
void expectNoWrongCut(std::uint64_t seed, std::size_t index, const char* dir_name) {
  const GeneratedCapture g = generatedTable1Scene(seed, index, dir_name);
  const SceneScore score = scoreGenerated(g, DetectorConfig{});
  EXPECT_EQ(score.count(PointOutcome::StemCut), 0);
  EXPECT_EQ(score.count(PointOutcome::FalsePositive), 0);
}

// Table1 seed 23, scene 4: a fruit against its stem whose traced path
// leaves it 2.7 mm from the fitted stem surface and runs up the stem's
// flank; one node of it read 7 mm clear (the fit a little narrow) and was
// cut, a false positive. A chain that leaves the fruit where it already
// meets the stem is no peduncle. (Made by the generator: if a generator
// change moves this scene, pick another such false positive from `eval
// --csv`.)
TEST(TracedPeduncle, AChainLeavingTheFruitAtTheStemIsNotCut) { expectNoWrongCut(23, 4, "leaves_at_the_stem"); }

// Table1 seed 22, scene 120, at 0.61 m: the trace follows a peduncle along
// the stem's side and its one clear node lies 4.2 mm from the fitted
// surface but 1.6 mm from the true one (fit radius 5.9 mm against 6.7):
// at that range the 4 mm clearance must grow with depth
// (stem_clearance_full_range), or it is a stem cut.
TEST(TracedPeduncle, StemClearanceGrowsWithRange) {
  expectNoWrongCut(22, 120, "clearance_by_range");
  const GeneratedCapture g = generatedTable1Scene(22, 120, "clearance_by_range_off");
  DetectorConfig fixed;
  fixed.stem_clearance_full_range = 0.f;
  const Trace t = Detector::fromConfig(fixed).run(std::make_shared<const Cloud>(g.capture.cloud),
                                                  g.capture.up.value_or(g.scene.up));
  EXPECT_EQ(scoreAccepted(t, g.scene.gt).count(PointOutcome::StemCut), 1) << "the case this test guards moved";
}

// Table1 seed 12, scene 22: a trace that runs about 65 mm from one fruit
// to the stem, its middle 32 mm from that fruit and 3 mm from another's
// surface, was cut there: a false positive. The peduncle
// statistics put a cut within mu_d + 3 sigma_d (24.8 mm) of the fruit, and
// a middle beyond that is no peduncle's. With sigma_d widened tenfold the
// bound no longer holds it and the cut comes back.
TEST(TracedPeduncle, AWayLongerThanAPeduncleIsNotCut) {
  const GeneratedCapture g = generatedTable1Scene(12, 22, "longer_than_a_peduncle");
  const DetectorConfig config;
  const ColorModel color = ColorModel::load(resolveAsset(config.svm_file), config.color_lut_bits);
  PeduncleStats stats = loadStats(resolveAsset(config.stats_file));
  auto falsePositives = [&](const PeduncleStats& s) {
    const Trace t = Detector(config, s, color)
                        .run(std::make_shared<const Cloud>(g.capture.cloud), g.capture.up.value_or(g.scene.up));
    const SceneScore score = scoreAccepted(t, g.scene.gt);
    EXPECT_EQ(score.count(PointOutcome::StemCut), 0);
    return score.count(PointOutcome::FalsePositive);
  };
  EXPECT_EQ(falsePositives(stats), 0);
  stats.sigma_d *= 10.0;
  EXPECT_EQ(falsePositives(stats), 1) << "the case this test guards moved";
}

// Table1 seed 3, scene 78, target 1: a fruit 0.88 m away, where one view's
// depth noise (3.6 mm there) leaves hardly a 2.5 mm dense voxel two points
// of its peduncle. The far steps of assets/far_fruit.json (depth smoothed
// over 3x3 pixels, dense voxels of a single point, the stem clearance
// across the line of sight, the surface test) find and cut it; with the
// same range and without them (far_from 0) it is rejected.
TEST(TracedPeduncle, AFarFruitIsCutWithTheFarSteps) {
  const GeneratedCapture g = generatedTable1Scene(3, 78, "far_fruit");
  ASSERT_GT(g.scene.gt.targets.size(), 1u);
  ASSERT_GT(g.scene.gt.targets[1].fruit_top.z(), 0.85);
  const auto cloud = std::make_shared<const Cloud>(g.capture.cloud);
  auto detected = [&](const DetectorConfig& config) {
    const Trace t = Detector::fromConfig(config).run(cloud, g.capture.up.value_or(g.scene.up));
    const SceneScore score = scoreAccepted(t, g.scene.gt);
    EXPECT_EQ(score.count(PointOutcome::StemCut), 0);
    EXPECT_EQ(score.count(PointOutcome::FalsePositive), 0);
    return bool(score.target_detected[1]);
  };
  DetectorConfig far = loadConfig(resolveAsset("far_fruit.json"));
  EXPECT_TRUE(detected(far));
  far.far_from = 0.f;
  EXPECT_FALSE(detected(far));
  EXPECT_FALSE(detected(DetectorConfig{}));  // the default: beyond max_target_range
}

// Table1 seed 2, scene 33: of the chains the trace tries, the one with the
// longest free part steps off the fruit onto the peduncle's base and runs on
// along a sepal to the stem; its middle, on the sepal, lies 11 mm beside the
// peduncle (a false positive, and the target missed). A sepal is the
// calyx's darker green, not the stem's colour: with the colour test that
// chain is rejected and the next one cuts the peduncle. (Made by the
// generator: if a generator change moves this scene, pick another cut on
// a calyx from `eval --csv`.)
TEST(TracedPeduncle, ACutOffTheStemsColourIsNoPeduncle) {
  const GeneratedCapture g = generatedTable1Scene(2, 33, "cut_off_stem_colour");
  ASSERT_FALSE(g.scene.gt.targets.empty());
  const SceneScore with = scoreGenerated(g, DetectorConfig{});
  EXPECT_EQ(with.count(PointOutcome::StemCut), 0);
  EXPECT_EQ(with.count(PointOutcome::FalsePositive), 0);
  EXPECT_TRUE(with.target_detected[0]);
  DetectorConfig no_colour;
  no_colour.trace_max_stem_chroma_gap = 0.f;
  const SceneScore without = scoreGenerated(g, no_colour);
  EXPECT_EQ(without.count(PointOutcome::FalsePositive), 1);
  EXPECT_FALSE(without.target_detected[0]);
}

// A generated table1 scene scored with the far config, and with one knob of
// it changed by `change`.
struct FarScores {
  SceneScore far, changed;
};
template <class Change>
FarScores farScores(std::uint64_t seed, std::size_t index, const char* dir_name, Change change) {
  const GeneratedCapture g = generatedTable1Scene(seed, index, dir_name);
  const auto cloud = std::make_shared<const Cloud>(g.capture.cloud);
  const Eigen::Vector3f up = g.capture.up.value_or(g.scene.up);
  DetectorConfig far = loadConfig(resolveAsset("far_fruit.json"));
  FarScores out;
  out.far = scoreAccepted(Detector::fromConfig(far).run(cloud, up), g.scene.gt);
  change(far);
  out.changed = scoreAccepted(Detector::fromConfig(far).run(cloud, up), g.scene.gt);
  return out;
}

// With the far config, `target` is detected cleanly (no stem cut, no false
// positive); with the far step changed it is not.
void expectOnlyTheFarStepFinds(const FarScores& s, std::size_t target) {
  EXPECT_EQ(s.far.count(PointOutcome::StemCut), 0);
  EXPECT_EQ(s.far.count(PointOutcome::FalsePositive), 0);
  EXPECT_TRUE(s.far.target_detected[target]);
  EXPECT_FALSE(s.changed.target_detected[target]);
}

// Table1 seed 16, scene 81, target 1 (at 0.83 m): a peduncle 4.8 mm wide
// is 3 to 4 pixels (1.35 mm each) there. Its nodes read as their points'
// extent, a pixel short of the strip they sample, and none clear of the
// stem matches the peduncle statistics ("no node ... matches"). Read a
// pixel wider, one does and is cut. (Made by the generator: if a generator
// change moves this scene, pick another far target that far_width_pixels 0
// rejects that way from `eval --csv`. The scene this test had before, seed
// 6 `scene_106`, is now found either way: a judged chain no longer ends
// the contact passes.)
TEST(TracedPeduncle, AFarNodesWidthCountsItsLastPixel) {
  const FarScores s = farScores(16, 81, "far_width_pixel", [](DetectorConfig& c) { c.far_width_pixels = 0.f; });
  expectOnlyTheFarStepFinds(s, 1);
}

// Table1 seed 7, scene 41, target 1 (at 0.86 m): the trace follows the
// peduncle, but the smooth part of the depth noise puts the middle node
// 8 mm in front of its centreline (the tolerance is 6 mm), while the free
// part's nodes together lie 4.5 mm in front, the visible face's 1.8 of it.
// At their mean depth, moved back to the axis, the cut is a hit. (Made by
// the generator: if a generator change moves this scene, pick another far
// false positive off the centreline in depth from `eval --csv`.)
TEST(TracedPeduncle, AFarCutTakesItsFreePartsDepth) {
  const FarScores s =
      farScores(7, 41, "far_cut_depth", [](DetectorConfig& c) { c.far_cut_depth_from_free_part = false; });
  expectOnlyTheFarStepFinds(s, 1);
  EXPECT_EQ(s.changed.count(PointOutcome::FalsePositive), 1);
}

// Table1 seed 14, scene 74, target 1 (at 0.9 m): the fruit hangs against
// its stem and the peduncle arcs in front of it, over the stem's
// silhouette, 10 to 17 mm in front of its surface. Across the line of sight
// no node is clear of the stem ("too short to cut clear of the stem"); in
// front of the stem by more than the clearance plus far_front_clearance the
// nodes are, and the middle one is cut. (Made by the generator: if a
// generator change moves this scene, pick another far target that
// far_front_clearance 0 rejects that way from `eval --csv`.)
TEST(TracedPeduncle, AFarPeduncleInFrontOfTheStemIsClearOfIt) {
  const FarScores s = farScores(14, 74, "far_front", [](DetectorConfig& c) { c.far_front_clearance = 0.f; });
  expectOnlyTheFarStepFinds(s, 1);
}
