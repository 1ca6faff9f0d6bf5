// Unit tests of the five steps on small clouds built here.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <thread>

#include "cutpoint/io/assets.h"
#include "cutpoint/io/atomic_file.h"
#include "cutpoint/io/errors.h"
#include "cutpoint/pipeline/color_model.h"
#include "cutpoint/pipeline/cut_selection.h"
#include "cutpoint/pipeline/cut_surroundings.h"
#include "cutpoint/pipeline/depth_smoothing.h"
#include "cutpoint/pipeline/expansion.h"
#include "cutpoint/pipeline/fruit_tops.h"
#include "cutpoint/pipeline/peduncle_stats.h"
#include "cutpoint/pipeline/slice_graph.h"
#include "cutpoint/pipeline/stem_model.h"
#include "cutpoint/pipeline/tomato_clusters.h"
#include "cutpoint/pipeline/voxel_grid.h"
#include "cutpoint/pipeline/voxel_neighbours.h"
#include "scratch_dir.h"
#include "synthetic_shapes.h"

using namespace cutpoint;
using namespace cutpoint::testing;

namespace {

// One point at the centre of each voxel of an n x n x n block of size s.
Cloud block(int n, float s, const Rgb& rgb = kGreen) {
  Cloud c;
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        c.points.emplace_back((static_cast<float>(x) + 0.5f) * s, (static_cast<float>(y) + 0.5f) * s,
                              (static_cast<float>(z) + 0.5f) * s);
        c.colors.push_back(rgb);
      }
  finish(c);
  return c;
}

}  // namespace

TEST(VoxelGrid, CountsAdjacencyAndColor) {
  const float s = 0.01f;
  Cloud c = block(3, s);
  c.colors[0] = {0, 0, 0};
  c.points.push_back(c.points[0]);  // a second point in voxel (0,0,0), white
  c.colors.push_back({255, 255, 255});
  finish(c);
  const VoxelGrid g = VoxelGrid::build(c, s, 1);
  ASSERT_EQ(g.size(), 27);
  const int center = g.find({1, 1, 1});
  const int corner = g.find({0, 0, 0});
  ASSERT_GE(center, 0);
  ASSERT_GE(corner, 0);
  EXPECT_EQ(g.neighbours(center).size(), 26u);
  EXPECT_EQ(g.neighbours(corner).size(), 7u);
  EXPECT_EQ(g.pointCount(corner), 2);
  EXPECT_EQ(g.meanColor(corner), (Rgb{128, 128, 128}));  // mean of black and white, rounded
  EXPECT_EQ(g.find({3, 0, 0}), -1);
  EXPECT_EQ(g.findPoint(Eigen::Vector3f(0.015f, 0.015f, 0.015f)), center);
  // Points of a voxel are exactly the ones inside it.
  std::set<int> pts(g.pointsBegin(corner), g.pointsEnd(corner));
  EXPECT_EQ(pts, (std::set<int>{0, 27}));
}

TEST(VoxelGrid, MinPointsNaNAndNegativeCoordinates) {
  Cloud c;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  c.points = {{-0.001f, -0.001f, 0.5f}, {-0.002f, -0.0005f, 0.5f}, {0.004f, 0.f, 0.5f}, {nan, nan, nan}, {1e30f, 0, 0}};
  c.colors.assign(c.points.size(), kGreen);
  finish(c);
  const VoxelGrid g = VoxelGrid::build(c, 0.003f, 2);
  ASSERT_EQ(g.size(), 1);  // the lone point at x = 4 mm is dropped, NaN ignored
  EXPECT_EQ(g.coord(0), Eigen::Vector3i(-1, -1, 166));
  EXPECT_EQ(g.skippedPoints(), 1u);  // 1e30 does not fit a voxel coordinate
}

// A count for near voxels and another beyond a depth, as the far steps
// build the dense grid: the same voxels, ids and points as dropping the
// voxels after a build that keeps every one, with either numbering.
TEST(VoxelGrid, MinPointsByDepthKeepFarSinglePoints) {
  Cloud c;
  const float s = 0.0025f;
  for (const float z : {0.5f, 0.6999f, 0.7001f, 0.9f})  // voxel centres on either side of 0.7 m
    for (int x = 0; x < 4; ++x)
      for (int k = 0; k <= x % 2; ++k)  // one point in even voxels, two in odd ones
        c.points.emplace_back((static_cast<float>(x) + 0.5f) * s, 0.0001f * static_cast<float>(k), z);
  c.colors.assign(c.points.size(), kGreen);
  finish(c);
  const VoxelGrid::MinPoints rule(2, 0.7f, 1);
  for (const auto numbering : {VoxelGrid::Numbering::Sort, VoxelGrid::Numbering::Hash}) {
    const VoxelGrid all = VoxelGrid::build(c, s, 1, nullptr, std::numeric_limits<float>::infinity(), numbering);
    const VoxelGrid g = VoxelGrid::build(c, s, rule, nullptr, std::numeric_limits<float>::infinity(), numbering);
    std::vector<Eigen::Vector3i> expected;
    std::vector<std::vector<int>> expected_points;
    for (int v = 0; v < all.size(); ++v)
      if (all.pointCount(v) >= 2 || all.center(v).z() > 0.7f) {
        expected.push_back(all.coord(v));
        expected_points.emplace_back(all.pointsBegin(v), all.pointsEnd(v));
      }
    EXPECT_EQ(expected.size(), 12u);  // 2 of 4 near voxels on each of two near planes, all 8 far ones
    ASSERT_EQ(g.size(), static_cast<int>(expected.size()));
    for (int v = 0; v < g.size(); ++v) {
      EXPECT_EQ(g.coord(v), expected[v]);
      EXPECT_EQ(std::vector<int>(g.pointsBegin(v), g.pointsEnd(v)), expected_points[v]);
      EXPECT_EQ(g.find(g.coord(v)), v);
    }
  }
}

TEST(VoxelGrid, DenseVoxelsLieInsideTheirSparseVoxel) {
  Cloud c = block(12, 0.003f);  // 36 mm cube sampled at 3 mm
  const VoxelGrid sparse = VoxelGrid::build(c, 0.012f, 1);
  const VoxelGrid dense = VoxelGrid::build(c, 0.003f, 1);
  ASSERT_EQ(sparse.size(), 27);
  ASSERT_EQ(dense.size(), 12 * 12 * 12);
  std::set<int> seen;
  for (int s = 0; s < sparse.size(); ++s) {
    const auto inside = denseVoxelsOfCluster(sparse, dense, {s});
    EXPECT_EQ(inside.size(), 64u);
    for (int d : inside) {
      EXPECT_EQ(sparse.findPoint(dense.center(d)), s);
      seen.insert(d);
    }
  }
  EXPECT_EQ(static_cast<int>(seen.size()), dense.size());  // a partition
}

// forEachInBox gives what find() over the box gives, in the same order, on
// a grid with holes and gaps along z, boxes larger than its cursors too.
TEST(VoxelGrid, ForEachInBoxIsFindOverTheBoxInOrder) {
  Cloud c;
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> coordinate(0, 9), depth(0, 30);
  for (int k = 0; k < 400; ++k)
    c.points.emplace_back(static_cast<float>(coordinate(rng)) + 0.5f, static_cast<float>(coordinate(rng)) + 0.5f,
                          static_cast<float>(depth(rng)) + 0.5f);
  c.colors.assign(c.points.size(), kGreen);
  finish(c);
  const VoxelGrid g = VoxelGrid::build(c, 1.f, 1);
  for (const auto& [lo, hi] : std::vector<std::pair<Eigen::Vector3i, Eigen::Vector3i>>{
           {{0, 0, 0}, {5, 5, 5}}, {{-2, 3, 4}, {4, 9, 20}}, {{-1, -1, -1}, {11, 11, 32}}, {{3, 3, 3}, {3, 5, 5}}}) {
    std::vector<int> expected, got;
    for (int z = lo.z(); z < hi.z(); ++z)
      for (int y = lo.y(); y < hi.y(); ++y)
        for (int x = lo.x(); x < hi.x(); ++x)
          if (g.find(Eigen::Vector3i(x, y, z)) >= 0) expected.push_back(g.find(Eigen::Vector3i(x, y, z)));
    g.forEachInBox(lo, hi, [&](int v) { got.push_back(v); });
    EXPECT_EQ(got, expected) << lo.transpose() << " to " << hi.transpose();
  }
}

namespace {

// The grid by its definition, the slow way: voxels in the order their first
// point appears, points in index order, sums in double in that order.
struct ReferenceGrid {
  std::vector<Eigen::Vector3i> coords;
  std::vector<std::vector<int>> points;
  std::vector<Eigen::Vector3f> centroids;
  std::vector<Rgb> colors;
  std::size_t skipped = 0;
};

ReferenceGrid referenceGrid(const Cloud& cloud, float size, int min_points, const std::vector<int>* subset,
                            float max_range) {
  std::map<std::array<int, 3>, int> id;
  ReferenceGrid all;
  const float inv = 1.f / size;
  const std::size_t n = subset ? subset->size() : cloud.size();
  for (std::size_t k = 0; k < n; ++k) {
    const int i = subset ? (*subset)[k] : static_cast<int>(k);
    const Eigen::Vector3f& p = cloud.points[i];
    if (!p.allFinite() || p.z() > max_range) continue;
    const Eigen::Vector3f q = p * inv;
    if ((q.array().abs() >= float(VoxelGrid::kCoordLimit)).any()) {
      ++all.skipped;
      continue;
    }
    const std::array<int, 3> c{int(std::floor(q.x())), int(std::floor(q.y())), int(std::floor(q.z()))};
    auto [it, fresh] = id.emplace(c, static_cast<int>(all.coords.size()));
    if (fresh) {
      all.coords.emplace_back(c[0], c[1], c[2]);
      all.points.emplace_back();
    }
    all.points[it->second].push_back(i);
  }
  ReferenceGrid out;
  out.skipped = all.skipped;
  for (std::size_t v = 0; v < all.coords.size(); ++v) {
    if (static_cast<int>(all.points[v].size()) < min_points) continue;
    Eigen::Vector3d sp = Eigen::Vector3d::Zero(), sc = Eigen::Vector3d::Zero();
    for (int i : all.points[v]) {
      sp += cloud.points[i].cast<double>();
      sc += Eigen::Vector3d(cloud.colors[i][0], cloud.colors[i][1], cloud.colors[i][2]);
    }
    const double count = static_cast<double>(all.points[v].size());
    const Eigen::Vector3d c = sc / count;
    out.coords.push_back(all.coords[v]);
    out.points.push_back(all.points[v]);
    out.centroids.push_back((sp / count).cast<float>());
    out.colors.push_back({std::uint8_t(c.x() + 0.5), std::uint8_t(c.y() + 0.5), std::uint8_t(c.z() + 0.5)});
  }
  return out;
}

void expectSameGrid(const VoxelGrid& g, const ReferenceGrid& ref, const char* what) {
  SCOPED_TRACE(what);
  ASSERT_EQ(g.size(), static_cast<int>(ref.coords.size()));
  EXPECT_EQ(g.skippedPoints(), ref.skipped);
  for (int v = 0; v < g.size(); ++v) {
    ASSERT_EQ(g.coord(v), ref.coords[v]) << "voxel " << v;
    ASSERT_EQ(std::vector<int>(g.pointsBegin(v), g.pointsEnd(v)), ref.points[v]) << "voxel " << v;
    ASSERT_EQ(g.centroid(v), ref.centroids[v]) << "voxel " << v;  // bit for bit
    ASSERT_EQ(g.meanColor(v), ref.colors[v]) << "voxel " << v;
    ASSERT_EQ(g.find(ref.coords[v]), v);
    ASSERT_EQ(g.find(ref.coords[v] + Eigen::Vector3i(0, 0, 1 << 20)), -1);  // out of range
  }
}

// A noisy organized frame: a slanted surface, NaN holes (scattered, a band
// of rows and a run of varying length in every row, as a range image's
// holes come in blocks), a far scattered background, flying pixels, a point
// too far for a coordinate.
Cloud noisyFrame(int width, int height, unsigned seed, bool organized) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.f, 1.f);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  Cloud c;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const float r = u(rng);
      const float px = static_cast<float>(x - width / 2) / 500.f, py = static_cast<float>(y - height / 2) / 500.f;
      Eigen::Vector3f p;
      const bool hole_block = (y >= 40 && y < 48) || (x >= 100 && x < 100 + y % 11);
      if (r < 0.15f || hole_block)
        p = Eigen::Vector3f(nan, nan, nan);
      else if (r < 0.45f)  // background up to 3 m, centimetres of noise
        p = Eigen::Vector3f(px, py, 1.f) * (2.2f + 0.8f * u(rng) + 0.05f * noise(rng));
      else
        p = Eigen::Vector3f(px, py, 1.f) * (0.5f + 0.3f * px + 0.002f * noise(rng));
      if (x == 3 && y == 2) p = Eigen::Vector3f(1e30f, 0.f, 1.f);
      if (!organized && !p.allFinite()) continue;
      c.points.push_back(p);
      c.colors.push_back({std::uint8_t(rng() & 255), std::uint8_t(rng() & 255), std::uint8_t(rng() & 255)});
    }
  if (organized) {
    c.width = width;
    c.height = height;
  } else {
    c.width = static_cast<int>(c.points.size());
    c.height = 1;
  }
  return c;
}

}  // namespace

// Both numberings (radix sort of packed keys, hash table) against the
// definition, on organized and unorganized noisy frames, with subsets,
// range cuts and several minimum counts: same voxels, same order, same
// points, bit-identical centroids.
TEST(VoxelGrid, BothNumberingsMatchTheDefinitionOnNoisyFrames) {
  using N = VoxelGrid::Numbering;
  for (const bool organized : {true, false}) {
    const Cloud c = noisyFrame(160, 120, organized ? 3u : 4u, organized);
    std::vector<int> subset;  // every third point, then a reversed block: any order
    for (int i = 0; i < static_cast<int>(c.size()); i += 3) subset.push_back(i);
    for (int i = static_cast<int>(c.size()) - 1; i > static_cast<int>(c.size()) - 200; --i) subset.push_back(i);
    for (const float size : {0.012f, 0.005f, 0.003f})  // 5 mm: a 26-bit box, sorted on two 13-bit digits
      for (const int min_points : {1, 2, 4})
        for (const float range : {2.0f, std::numeric_limits<float>::infinity()})
          for (const std::vector<int>* sub : std::array<const std::vector<int>*, 2>{nullptr, &subset}) {
            const ReferenceGrid ref = referenceGrid(c, size, min_points, sub, range);
            ASSERT_GT(ref.coords.size(), min_points == 1 ? 100u : 0u);
            expectSameGrid(VoxelGrid::build(c, size, min_points, sub, range, N::Sort), ref, "sort");
            expectSameGrid(VoxelGrid::build(c, size, min_points, sub, range, N::Hash), ref, "hash");
          }
  }
}

// A loader's count of finite points sizes the sort build's per-point
// buffer. A count too small (or a cloud changed after loading) only makes
// the buffer grow, in the pass, keeping the cells written before: the grid
// is the definition's whatever the count. Each build runs on a fresh thread,
// whose scratch starts empty, so the growth runs, and with cells already
// written when it does (the test fails when the growth drops them).
TEST(VoxelGrid, AWrongFiniteCountOnlyCostsAGrowth) {
  Cloud c = noisyFrame(320, 240, 5u, true);
  const std::size_t finite = c.countFinite();
  for (const std::size_t count : {std::size_t(0), std::size_t(1), finite / 2, finite, c.size()}) {
    c.finite_count = count;
    for (const float size : {0.012f, 0.003f}) {
      const ReferenceGrid ref = referenceGrid(c, size, 1, nullptr, 2.0f);
      VoxelGrid grid;
      std::thread([&] { grid = VoxelGrid::build(c, size, 1, nullptr, 2.0f, VoxelGrid::Numbering::Sort); }).join();
      expectSameGrid(grid, ref, ("finite_count " + std::to_string(count)).c_str());
    }
  }
}

// Coordinates across the whole 21-bit range do not fit a box index beside
// the point numbers: the sort numbering falls back to the table.
TEST(VoxelGrid, HugeExtentFallsBackToTheTable) {
  Cloud c;
  const float s = 0.001f;
  for (int i = 0; i < 50; ++i) {
    const float f = (i % 2 ? 1.f : -1.f) * (1000.f - 20.f * static_cast<float>(i));
    c.points.emplace_back(f, -f, 0.5f * f);
    c.points.emplace_back(f, -f, 0.5f * f);
  }
  c.points.emplace_back(0.f, 0.f, std::numeric_limits<float>::quiet_NaN());
  c.colors.assign(c.points.size(), kGreen);
  finish(c);
  const ReferenceGrid ref = referenceGrid(c, s, 2, nullptr, std::numeric_limits<float>::infinity());
  ASSERT_EQ(ref.coords.size(), 50u);
  expectSameGrid(VoxelGrid::build(c, s, 2, nullptr, std::numeric_limits<float>::infinity(), VoxelGrid::Numbering::Sort),
                 ref, "sort");
  expectSameGrid(VoxelGrid::build(c, s, 2), ref, "auto");
}

TEST(VoxelGrid, EmptyAndAllInvalidClouds) {
  Cloud c;
  finish(c);
  for (const auto numbering : {VoxelGrid::Numbering::Sort, VoxelGrid::Numbering::Hash}) {
    const VoxelGrid empty = VoxelGrid::build(c, 0.01f, 1, nullptr, 2.f, numbering);
    EXPECT_EQ(empty.size(), 0);
    EXPECT_EQ(empty.find(Eigen::Vector3i::Zero()), -1);
  }
  Cloud far;
  far.points = {{0.f, 0.f, 3.f}, {std::numeric_limits<float>::infinity(), 0.f, 1.f}};
  far.colors.assign(2, kGreen);
  finish(far);
  const VoxelGrid g = VoxelGrid::build(far, 0.01f, 1, nullptr, 2.f);
  EXPECT_EQ(g.size(), 0);
  EXPECT_EQ(g.findPoint({0.f, 0.f, 3.f}), -1);
  EXPECT_EQ(VoxelGrid().find(Eigen::Vector3i::Zero()), -1);  // default-constructed
}

// Cells decided on first use, one at a time or in batches, from several
// threads, agree with the SVM at each cell's centre (what the whole table
// built at load gave).
TEST(ColorModel, LazyCellsMatchTheSvmAtTheCellCenter) {
  // A copy without its table beside it: every cell is decided on first use.
  const std::filesystem::path dir = freshDir("lazy_cells");
  std::filesystem::copy_file(resolveAsset("svm.yml"), dir / "svm.yml");
  const ColorModel model = ColorModel::load((dir / "svm.yml").string(), 5);
  ASSERT_EQ(model.decidedCells(), 0u);
  std::vector<Rgb> colors;  // every 7th cell of the 2^15, at a corner of the cell
  for (int cell = 0; cell < (1 << 15); cell += 7)
    colors.push_back(
        {std::uint8_t((cell >> 10) << 3), std::uint8_t(((cell >> 5) & 31) << 3), std::uint8_t((cell & 31) << 3)});
  std::vector<std::uint8_t> expected(colors.size());
  for (std::size_t i = 0; i < colors.size(); ++i)
    expected[i] = model.predictExact(
        {std::uint8_t(colors[i][0] + 4), std::uint8_t(colors[i][1] + 4), std::uint8_t(colors[i][2] + 4)});
  ASSERT_NE(std::count(expected.begin(), expected.end(), 1), 0);
  ASSERT_NE(std::count(expected.begin(), expected.end(), 0), 0);
  const ColorModel copy = model;  // shares the cells
  std::vector<std::uint8_t> batch(colors.size()), single(colors.size());
  std::thread other([&] { copy.classify(colors.data(), colors.size(), batch.data()); });
  for (std::size_t i = colors.size(); i-- > 0;) single[i] = model.isTomato(colors[i]);
  other.join();
  EXPECT_EQ(batch, expected);
  EXPECT_EQ(single, expected);
}

// The shipped model's decided table (assets/svm.yml.lut) is read at load, so
// a fresh process predicts nothing, and it is the SVM's at every cell's
// centre. Fails when svm.yml changed without its table: train-svm (or the
// studio's refit) writes both.
TEST(ColorModel, TheShippedTableIsReadAtLoadAndIsTheSvms) {
  const ColorModel model = ColorModel::load(resolveAsset("svm.yml"), 5);
  ASSERT_EQ(model.decidedCells(), std::size_t(1) << 15) << "assets/svm.yml.lut is missing or stale";
  for (int cell = 0; cell < (1 << 15); cell += 5) {
    const Rgb corner{std::uint8_t((cell >> 10) << 3), std::uint8_t(((cell >> 5) & 31) << 3),
                     std::uint8_t((cell & 31) << 3)};
    const Rgb center{std::uint8_t(corner[0] + 4), std::uint8_t(corner[1] + 4), std::uint8_t(corner[2] + 4)};
    ASSERT_EQ(model.isTomato(corner), model.predictExact(center)) << "cell " << cell;
  }
}

TEST(ColorModel, SaveWritesTheTableAnotherModelsIsPassedOverABrokenOneIsAnError) {
  const std::filesystem::path dir = freshDir("lut_files");
  const std::string red = (dir / "red.yml").string(), shipped = (dir / "svm.yml").string();
  trainedRedModel().save(red);
  ASSERT_TRUE(std::filesystem::exists(red + ".lut"));
  EXPECT_EQ(ColorModel::load(red, 5).decidedCells(), std::size_t(1) << 15);
  EXPECT_EQ(ColorModel::load(red, 4).decidedCells(), 0u);  // a table for another grid
  // Another model's table beside this model: passed over, cells decided as they come.
  std::filesystem::copy_file(resolveAsset("svm.yml"), shipped);
  std::filesystem::copy_file(red + ".lut", shipped + ".lut");
  const ColorModel other = ColorModel::load(shipped, 5);
  EXPECT_EQ(other.decidedCells(), 0u);
  const std::string table = readFileText(red + ".lut");
  writeFileAtomic(red + ".lut", table.substr(0, table.size() - 10));  // cut short
  try {
    ColorModel::load(red, 5);
    FAIL() << "a cut-short table loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("red.yml.lut"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("wrong size"), std::string::npos) << e.what();
  }
  writeFileAtomic(red + ".lut", "not a table\n");
  EXPECT_THROW(ColorModel::load(red, 5), InputError);
}

TEST(TomatoClusters, TwoSeparatedSpheresGiveTwoClusters) {
  const ColorModel model = trainedRedModel();
  Cloud c;
  addSphere(c, {0.f, 0.f, 0.5f}, 0.02f, kRed);
  addSphere(c, {0.1f, 0.f, 0.5f}, 0.02f, kRed);
  addSphere(c, {-0.1f, 0.f, 0.5f}, 0.02f, kGreen);  // unripe: not tomato
  addSphere(c, {0.f, 0.1f, 0.5f}, 0.003f, kRed);    // a red speck: too small
  finish(c);
  const VoxelGrid g = VoxelGrid::build(c, 0.012f, 1);
  const auto labels = classifyVoxels(g, model);
  std::vector<int> owner;
  const auto clusters = growTomatoClusters(c, g, labels, model, Eigen::Vector3f(0, -1, 0), 3, &owner);
  ASSERT_EQ(clusters.size(), 2u);
  // Each cluster's fruit top is its sphere's top (y down, so top = min y).
  for (const auto& cl : clusters) {
    EXPECT_NEAR(cl.fruit_top.y(), -0.02f, 0.0015f);
    EXPECT_TRUE(std::abs(cl.centroid.x()) < 0.01f || std::abs(cl.centroid.x() - 0.1f) < 0.01f);
  }
  EXPECT_NE(clusters[0].centroid.x() < 0.05f, clusters[1].centroid.x() < 0.05f);
  for (int v = 0; v < g.size(); ++v)
    if (owner[v] >= 0) {
      EXPECT_TRUE(labels[v]);
    }
}

TEST(TomatoClusters, TouchingSpheresMergeIntoOneTruss) {
  const ColorModel model = trainedRedModel();
  Cloud c;
  addSphere(c, {0.f, 0.f, 0.5f}, 0.02f, kRed);
  addSphere(c, {0.038f, 0.01f, 0.5f}, 0.02f, kRed);
  finish(c);
  const VoxelGrid g = VoxelGrid::build(c, 0.012f, 1);
  const auto clusters = growTomatoClusters(c, g, classifyVoxels(g, model), model, {0, -1, 0}, 3, nullptr);
  EXPECT_EQ(clusters.size(), 1u);
}

// Two trusses' fruit grown into one cluster: each fruit's top is a target
// (second_top_min_distance); one fruit alone has one top, and a fruit far
// below the cluster's top (second_top_max_drop) gives none.
TEST(TomatoClusters, ASecondFruitTopInOneClusterIsFound) {
  const ColorModel model = trainedRedModel();
  const Eigen::Vector3f up(0, -1, 0);
  auto otherTops = [&](float second_y, float min_distance, float max_drop, bool second) {
    Cloud c;
    addSphere(c, {0.f, 0.f, 0.5f}, 0.02f, kRed);
    if (second) addSphere(c, {0.042f, second_y, 0.5f}, 0.02f, kRed);
    finish(c);
    const VoxelGrid g = VoxelGrid::build(c, 0.012f, 1);
    auto clusters = growTomatoClusters(c, g, classifyVoxels(g, model), model, up, 3, nullptr);
    EXPECT_EQ(clusters.size(), 1u);
    std::vector<Eigen::Vector3f> tops;
    if (clusters.empty()) return tops;
    findOtherFruitTops(c, g, model, up, min_distance, max_drop, clusters[0]);
    for (int p : clusters[0].other_top_points) tops.push_back(c.points[p] - clusters[0].fruit_top);
    return tops;
  };
  const auto side_by_side = otherTops(0.f, 0.03f, 0.02f, true);
  ASSERT_EQ(side_by_side.size(), 1u);
  EXPECT_NEAR(std::abs(side_by_side[0].x()), 0.042f, 0.004f);  // the other sphere's top
  EXPECT_NEAR(side_by_side[0].y(), 0.f, 0.0015f);
  EXPECT_TRUE(otherTops(0.f, 0.f, 0.02f, true).empty());         // 0: one target per cluster
  EXPECT_TRUE(otherTops(0.f, 0.05f, 0.02f, true).empty());       // the tops lie nearer than that
  EXPECT_TRUE(otherTops(0.f, 0.03f, 0.02f, false).empty());      // one fruit, one top
  EXPECT_TRUE(otherTops(0.008f, 0.025f, 0.005f, true).empty());  // 8 mm below the cluster's top
  EXPECT_EQ(otherTops(0.008f, 0.025f, 0.01f, true).size(), 1u);
}

// A further top's trace that leaves the cluster's fruit beside another top
// is that top's peduncle (or a way off its fruit), not this top's.
TEST(FruitTops, AChainLeavingBesideAnotherTopIsNotThisTops) {
  Cloud c;
  c.points = {{0.f, 0.f, 0.5f}, {0.04f, 0.f, 0.5f}};
  TomatoCluster cluster;
  cluster.fruit_top_point = 0;
  cluster.fruit_top = c.points[0];
  cluster.other_top_points = {1};
  TargetTrace target;  // the further top's
  target.fruit_top = c.points[1];
  target.accepted = true;
  target.chosen_direction = 0;
  target.directions.resize(1);
  target.directions[0].graph.nodes.resize(1);
  Eigen::Vector3f& attachment = target.directions[0].graph.nodes[0].center;
  const Eigen::Vector3f up(0, -1, 0);
  attachment = {0.005f, -0.01f, 0.5f};  // beside the cluster's first top
  EXPECT_TRUE(leavesNearerAnotherTop(c, up, cluster, target));
  attachment = {0.035f, -0.03f, 0.51f};  // beside its own, however high above it
  EXPECT_FALSE(leavesNearerAnotherTop(c, up, cluster, target));
}

TEST(Expansion, GrowsUpTheStemAndNeverBelowTheFruitTop) {
  DetectorConfig config;
  Cloud c;
  const Eigen::Vector3f up(0, -1, 0);
  addSphere(c, {0.f, 0.f, 0.5f}, 0.02f, kRed);
  addTube(c, {0.f, -0.02f, 0.5f}, {0.f, -0.045f, 0.5f}, 0.002f, kGreen);      // peduncle
  addTube(c, {0.02f, 0.06f, 0.5f}, {0.02f, -0.2f, 0.5f}, 0.006f, kGreen);     // stem beside, far above and below
  addTube(c, {0.f, -0.045f, 0.5f}, {0.014f, -0.045f, 0.5f}, 0.002f, kGreen);  // peduncle joins stem
  addTube(c, {-0.03f, 0.0f, 0.5f}, {-0.03f, 0.05f, 0.5f}, 0.003f, kGreen);    // hangs below, touches nothing above
  finish(c);
  const VoxelGrid dense = VoxelGrid::build(c, 0.003f, 1);
  const Eigen::Vector3f top(0.f, -0.02f, 0.5f);
  std::vector<int> seeds;
  for (int v = 0; v < dense.size(); ++v)
    if ((dense.center(v) - Eigen::Vector3f(0, 0, 0.5f)).norm() < 0.022f) seeds.push_back(v);
  const Expansion e = expandUpward(dense, seeds, top, up, config);
  ASSERT_GT(e.voxels.size(), seeds.size());
  EXPECT_EQ(e.cluster_voxel_count, static_cast<int>(seeds.size()));
  float highest = 0;
  bool reached_stem = false;
  for (std::size_t i = e.cluster_voxel_count; i < e.voxels.size(); ++i) {
    const Eigen::Vector3f p = dense.center(e.voxels[i]);
    const float h = (p - top).dot(up);
    EXPECT_GE(h, -config.growth_floor_below_top - 1e-6f) << "grown voxel below the fruit top";
    EXPECT_LE(h, config.max_growth_height + 1e-6f);
    highest = std::max(highest, h);
    if (std::abs(p.x() - 0.02f) < 0.008f && h > 0.05f) reached_stem = true;
  }
  EXPECT_TRUE(reached_stem);
  EXPECT_GT(highest, config.max_growth_height - 0.004f);  // up the stem to the height bound
}

TEST(SliceGraph, YShapedTubeBranches) {
  Cloud c;
  // Trunk from y = 0 up to y = -0.03 (up is -y), then two arms apart.
  addTube(c, {0.f, 0.f, 0.5f}, {0.f, -0.03f, 0.5f}, 0.002f, kGreen);
  addTube(c, {0.f, -0.03f, 0.5f}, {-0.03f, -0.06f, 0.5f}, 0.002f, kGreen);
  addTube(c, {0.f, -0.03f, 0.5f}, {0.03f, -0.06f, 0.5f}, 0.002f, kGreen);
  finish(c);
  const VoxelGrid dense = VoxelGrid::build(c, 0.003f, 1);
  std::vector<int> all(dense.size());
  for (int v = 0; v < dense.size(); ++v) all[v] = v;
  const SliceGraph g = buildSliceGraph(dense, all, {0, -1, 0}, {0, 0, 1}, 0.003f);
  ASSERT_GT(g.slice_count, 15);
  int branching = 0;
  for (std::size_t n = 0; n < g.nodes.size(); ++n) {
    if (g.children[n].size() == 2) ++branching;
    for (int ch : g.children[n]) EXPECT_GT(g.nodes[ch].slice, g.nodes[n].slice);
  }
  EXPECT_GE(branching, 1);
  // The top slices hold two separate nodes (the arms).
  int top_nodes = 0;
  for (const auto& n : g.nodes) top_nodes += n.slice == g.slice_count - 1;
  EXPECT_EQ(top_nodes, 2);
  const PathSet paths = enumerateLongestPaths(g, 100);
  EXPECT_EQ(paths.paths.size(), 2u);
  EXPECT_EQ(paths.longest_paths, 2.0);
}

namespace {

// A graph given by its slices and edges, for path tests.
SliceGraph handGraph(const std::vector<int>& slices, const std::vector<std::pair<int, int>>& edges) {
  SliceGraph g;
  for (int s : slices) {
    SliceNode n;
    n.slice = s;
    g.nodes.push_back(n);
    g.slice_count = std::max(g.slice_count, s + 1);
  }
  g.edges = edges;
  g.children.assign(slices.size(), {});
  g.parent_count.assign(slices.size(), 0);
  for (auto [a, b] : edges) {
    g.children[a].push_back(b);
    ++g.parent_count[b];
  }
  return g;
}

void allPaths(const SliceGraph& g, int u, std::vector<int>& path, std::vector<std::vector<int>>& out) {
  path.push_back(u);
  if (g.children[u].empty()) out.push_back(path);
  for (int c : g.children[u]) allPaths(g, c, path, out);
  path.pop_back();
}

}  // namespace

TEST(Paths, BacktrackingFindsEveryLongestPathAndDropsCalyxTips) {
  //      slice: 0   1     2     3
  //      nodes: 0 -> 1 -> 3 -> 5
  //               \-> 2 -> 4 -> 5      (diamond: two full paths through 1/2..)
  //                   2 -> 6 (slice 2, dead end: a calyx tip)
  //             7 -> 2                  (second source)
  const SliceGraph g =
      handGraph({0, 1, 1, 2, 2, 3, 2, 0}, {{0, 1}, {0, 2}, {1, 3}, {2, 4}, {2, 3}, {3, 5}, {4, 5}, {2, 6}, {7, 2}});
  const PathSet ps = enumerateLongestPaths(g, 100);
  // Brute force: every source-to-sink path, keep those ending on slice 3.
  std::vector<std::vector<int>> brute, path_buf;
  std::vector<int> buf;
  for (int s : {0, 7}) allPaths(g, s, buf, path_buf);
  for (auto& p : path_buf)
    if (g.nodes[p.back()].slice == 3) brute.push_back(p);
  auto sorted = ps.paths;
  std::sort(sorted.begin(), sorted.end());
  std::sort(brute.begin(), brute.end());
  EXPECT_EQ(sorted, brute);
  EXPECT_EQ(ps.paths.size(), 5u);  // 0-1-3-5, 0-2-4-5, 0-2-3-5, 7-2-4-5, 7-2-3-5
  EXPECT_EQ(ps.total_paths, static_cast<double>(path_buf.size()));
  EXPECT_EQ(ps.dropped_short, 2.0);  // 0-2-6 and 7-2-6 end at a tip
  EXPECT_EQ(ps.longest_length, 4);
  EXPECT_FALSE(ps.truncated);
}

TEST(Paths, CapHoldsOnADenseLattice) {
  // 12 slices of 10 nodes, every node linked to every node of the next
  // slice: 10^12 paths.
  const int layers = 12, width = 10;
  std::vector<int> slices;
  std::vector<std::pair<int, int>> edges;
  for (int l = 0; l < layers; ++l)
    for (int k = 0; k < width; ++k) slices.push_back(l);
  for (int l = 0; l + 1 < layers; ++l)
    for (int a = 0; a < width; ++a)
      for (int b = 0; b < width; ++b) edges.emplace_back(l * width + a, (l + 1) * width + b);
  const SliceGraph g = handGraph(slices, edges);
  const PathSet ps = enumerateLongestPaths(g, 500);
  EXPECT_TRUE(ps.truncated);
  EXPECT_EQ(ps.paths.size(), 500u);
  EXPECT_DOUBLE_EQ(ps.longest_paths, 1e12);
  for (const auto& p : ps.paths) EXPECT_EQ(p.size(), static_cast<std::size_t>(layers));
}

TEST(Mahalanobis, MatchesHandComputedValues) {
  PeduncleStats s;
  s.mu_w = 0.0045;
  s.sigma_w = 0.001;
  s.mu_d = 0.013;
  s.sigma_d = 0.004;
  EXPECT_NEAR(mahalanobis(s, 0.0045, 0.013), 0.0, 1e-12);
  EXPECT_NEAR(mahalanobis(s, 0.0065, 0.013), 4.0, 1e-9);  // two sigma in w
  EXPECT_NEAR(mahalanobis(s, 0.0065, 0.005), 8.0, 1e-9);  // plus two sigma in d
  EXPECT_NEAR(mahalanobis(s, 0.0035, 0.019), 1.0 + 2.25, 1e-9);
}

TEST(HillClimb, FindsTheFirstLocalMinimumOfAKnownSequence) {
  const std::vector<double> v{9, 7, 4, 5, 6, 2, 1, 3, 8};  // minima at 2 (value 4) and 6 (value 1)
  EXPECT_EQ(firstLocalMinimum(v), 2);
  const HillClimbResult r = hillClimbFirstMinimum(v, 1, 32, 42);
  EXPECT_EQ(r.position, 2);
  EXPECT_EQ(r.local_minima, (std::vector<int>{2, 6}));
  // Same seed, same answer; a single restart from a start beyond the first
  // basin finds the later minimum, so restarts matter.
  EXPECT_EQ(hillClimbFirstMinimum(v, 1, 32, 42).local_minima, r.local_minima);
  bool some_seed_finds_only_the_second = false;
  for (std::uint32_t seed = 0; seed < 50; ++seed) {
    const auto single = hillClimbFirstMinimum(v, 1, 1, seed);
    ASSERT_EQ(single.local_minima.size(), 1u);
    EXPECT_TRUE(single.position == 2 || single.position == 6);
    some_seed_finds_only_the_second |= single.position == 6;
  }
  EXPECT_TRUE(some_seed_finds_only_the_second);
  // A wider window steps over the shallow first dip (the paper's "consecutive
  // local values"): with window 3 the search sees past index 3.
  EXPECT_EQ(firstLocalMinimum({3, 2, 1}), 2);
  EXPECT_EQ(firstLocalMinimum({1, 2, 3}), 0);
}

TEST(VoxelGrid, BridgedNeighboursCrossADepthGapOnlyWhereTheColumnIsEmpty) {
  const float s = 0.003f;
  Cloud c;
  auto at = [&](int x, int y, int z) {
    c.points.emplace_back((static_cast<float>(x) + 0.5f) * s, (static_cast<float>(y) + 0.5f) * s,
                          (static_cast<float>(z) + 0.5f) * s);
    c.colors.push_back(kGreen);
  };
  at(0, 0, 100);  // the voxel
  at(1, 0, 104);  // beside it in the image, 4 voxels deeper: across a gap
  at(0, 1, 101);  // beside it and directly adjacent
  at(0, 1, 105);  // behind the direct neighbour: its column is not empty
  finish(c);
  const VoxelGrid g = VoxelGrid::build(c, s, 1);
  const int v = g.find({0, 0, 100});
  std::set<int> plain, bridged, short_bridge;
  g.forEachBridgedNeighbour(v, 0, [&](int n) { plain.insert(n); });
  g.forEachBridgedNeighbour(v, 4, [&](int n) { bridged.insert(n); });
  g.forEachBridgedNeighbour(v, 2, [&](int n) { short_bridge.insert(n); });
  EXPECT_EQ(plain, (std::set<int>{g.find({0, 1, 101})}));
  EXPECT_EQ(bridged, (std::set<int>{g.find({0, 1, 101}), g.find({1, 0, 104})}));
  EXPECT_EQ(short_bridge, plain);  // 4 voxels deep is beyond a 2-voxel bridge
}

// The column index: voxels found by (x, y) column, then by z within it. On
// random grids around the origin, at negative coordinates, against both ends
// of the coordinate range and in tall columns with gaps along z, find()
// agrees with the set of voxels built, and each neighbourhood (plain and
// bridged) is the one find() gives offset by offset, in the same order.
// Both column indexes: the hash (corners at the coordinate limits) and the
// table over the columns' box (corners side by side).
namespace {
void checkColumnIndex(const std::vector<Eigen::Vector3i>& corners, const Eigen::Vector3i& tall, bool in_box) {
  const int box = 6;  // voxels per axis around each corner
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> offset(0, box - 1);
  std::set<std::array<int, 3>> truth;
  Cloud c;
  auto add = [&](const Eigen::Vector3i& v) {
    truth.insert({v.x(), v.y(), v.z()});
    c.points.emplace_back(static_cast<float>(v.x()) + 0.5f, static_cast<float>(v.y()) + 0.5f,
                          static_cast<float>(v.z()) + 0.5f);
    c.colors.push_back(kGreen);
  };
  for (const Eigen::Vector3i& corner : corners)
    for (int k = 0; k < 120; ++k) add(corner + Eigen::Vector3i(offset(rng), offset(rng), offset(rng)));
  // Tall columns: one voxel in three along 60 voxels of depth, some gaps
  // wider than a bridge.
  std::uniform_int_distribution<int> depth_step(1, 12);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 3; ++x)
      for (int z = depth_step(rng); z < 60; z += depth_step(rng)) add(tall + Eigen::Vector3i(x, y, z));
  finish(c);
  std::vector<Eigen::Vector3i> probed = corners;
  probed.push_back(tall);
  for (const auto numbering : {VoxelGrid::Numbering::Sort, VoxelGrid::Numbering::Hash}) {
    const VoxelGrid g = VoxelGrid::build(c, 1.f, 1, nullptr, std::numeric_limits<float>::infinity(), numbering);
    ASSERT_EQ(g.size(), static_cast<int>(truth.size()));
    EXPECT_EQ(g.skippedPoints(), 0u);
    EXPECT_EQ(g.columnsInBox(), in_box);
    for (const Eigen::Vector3i& corner : probed)
      for (int z = -2; z <= 62; ++z)
        for (int y = -2; y <= box + 1; ++y)
          for (int x = -2; x <= box + 1; ++x) {
            const Eigen::Vector3i q = corner + Eigen::Vector3i(x, y, z);
            const int v = g.find(q);
            EXPECT_EQ(v >= 0, truth.count({q.x(), q.y(), q.z()}) == 1) << q.transpose();
            if (v >= 0) {
              EXPECT_EQ(g.coord(v), q);
            }
          }
    auto at = [&](const Eigen::Vector3i& q) { return g.find(q); };
    // The kept lists, asked in turn for every reach up to the widest listed.
    VoxelNeighbours neighbours(g, 8);
    for (int v = 0; v < g.size(); ++v) {
      const Eigen::Vector3i q = g.coord(v);
      std::vector<int> expected, got;
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx)
            if ((dx || dy || dz) && at(q + Eigen::Vector3i(dx, dy, dz)) >= 0)
              expected.push_back(at(q + Eigen::Vector3i(dx, dy, dz)));
      g.forEachNeighbour(v, [&](int n) { got.push_back(n); });
      EXPECT_EQ(got, expected) << q.transpose();
      for (const int depth : {0, 2, 8}) {
        expected.clear();
        got.clear();
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            bool direct = false;
            for (int dz = -1; dz <= 1; ++dz)
              if ((dx || dy || dz) && at(q + Eigen::Vector3i(dx, dy, dz)) >= 0) {
                expected.push_back(at(q + Eigen::Vector3i(dx, dy, dz)));
                direct = true;
              }
            for (int side = -1; !direct && side <= 1; side += 2)
              for (int k = 2; k <= depth + 1; ++k)
                if (at(q + Eigen::Vector3i(dx, dy, side * k)) >= 0) {
                  expected.push_back(at(q + Eigen::Vector3i(dx, dy, side * k)));
                  break;
                }
          }
        g.forEachBridgedNeighbour(v, depth, [&](int n) { got.push_back(n); });
        EXPECT_EQ(got, expected) << q.transpose() << " depth " << depth;
        got.clear();
        neighbours.forEachBridged(v, depth, [&](int n) { got.push_back(n); });
        EXPECT_EQ(got, expected) << q.transpose() << " depth " << depth << " (kept lists)";
      }
    }
  }
}
}  // namespace

TEST(VoxelNeighbours, ListsOnceAndRefusesAReachBeyondTheListedOne) {
  Cloud c;
  auto at = [&](float x, float z) {
    c.points.emplace_back(x, 0.5f, z);
    c.colors.push_back(kGreen);
  };
  for (float z : {0.5f, 1.5f, 5.5f}) at(0.5f, z);
  at(1.5f, 4.5f);
  finish(c);
  const VoxelGrid g = VoxelGrid::build(c, 1.f, 1);
  VoxelNeighbours neighbours(g, 2);
  const int v = g.find({0, 0, 1});
  std::vector<int> first, again;
  neighbours.forEachBridged(v, 2, [&](int n) { first.push_back(n); });
  neighbours.forEachBridged(v, 2, [&](int n) { again.push_back(n); });
  // Its own column's voxel at z 0 is direct; the one beside it, 3 deeper,
  // is across a gap within 2 steps.
  EXPECT_EQ(first, (std::vector<int>{g.find({0, 0, 0}), g.find({1, 0, 4})}));
  EXPECT_EQ(again, first);
  EXPECT_THROW(neighbours.forEachBridged(v, 3, [](int) {}), std::logic_error);
}

TEST(VoxelGrid, ColumnIndexMatchesFindOffsetByOffset) {
  const int lim = VoxelGrid::kCoordLimit, box = 6;
  checkColumnIndex({{0, 0, 0},
                    {-40, -3, 17},
                    {-lim, -lim, -lim},
                    {lim - box, 5, -lim},
                    {lim - box, lim - box, lim - box},
                    {-3, lim - box, 200}},
                   Eigen::Vector3i(300, -200, 0), false);
  checkColumnIndex({{0, 0, 0}, {3, -4, 17}, {-5, 2, -30}}, Eigen::Vector3i(7, 1, 0), true);
}

// GrowthCylinders answers as testing every cylinder in turn would: a
// hundred (or three) fruit tops over a real frame's extent, positions scattered over
// it and placed just inside and just outside each cylinder's top, floor and
// side, for an up along an axis (real frames: -x) and a tilted one.
TEST(Expansion, GrowthCylindersMatchTestingEveryCylinder) {
  DetectorConfig config;
  const float margin = 0.013f;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> across(-0.6f, 0.6f), deep(0.3f, 1.8f), unit(-1.f, 1.f);
  // Three tops too: most probes then lie outside the box around all
  // cylinders, some just outside it (the rims of the outermost).
  for (const int top_count : {100, 3})
    for (const Eigen::Vector3f& up : {Eigen::Vector3f(-1, 0, 0), Eigen::Vector3f(0.1f, -0.97f, 0.2f).normalized()}) {
      std::vector<Eigen::Vector3f> tops;
      for (int k = 0; k < top_count; ++k) tops.emplace_back(across(rng), across(rng), deep(rng));
      const GrowthCylinders cylinders(tops, up, config, margin);
      auto inAny = [&](const Eigen::Vector3f& p) {
        for (const Eigen::Vector3f& top : tops) {
          const Eigen::Vector3f rel = p - top;
          const float h = rel.dot(up);
          if (h >= -config.growth_floor_below_top - margin && h <= config.max_growth_height + margin &&
              (rel - h * up).norm() <= config.max_growth_radius + margin)
            return true;
        }
        return false;
      };
      std::vector<Eigen::Vector3f> probes;
      for (int k = 0; k < 20000; ++k) probes.emplace_back(across(rng), across(rng), deep(rng));
      const Eigen::Vector3f side = up.unitOrthogonal();
      for (const Eigen::Vector3f& top : tops)
        for (const float nudge : {-1e-4f, 1e-4f}) {
          probes.push_back(top + (config.max_growth_height + margin + nudge) * up);
          probes.push_back(top - (config.growth_floor_below_top + margin + nudge) * up);
          probes.push_back(top + (config.max_growth_radius + margin + nudge) * side);
          probes.push_back(top + (config.max_growth_height + margin - 1e-4f) * up +
                           (config.max_growth_radius + margin + nudge) * side);  // the top rim
        }
      int inside = 0;
      for (const Eigen::Vector3f& p : probes) {
        const bool expected = inAny(p);
        inside += expected;
        EXPECT_EQ(cylinders.contain(p), expected) << p.transpose();
      }
      EXPECT_GE(inside, 4 * top_count);  // the probes hit cylinders (four just inside each), not only the space between
    }
}

TEST(Expansion, HalfSpaceGrowthFollowsASaggingLandscapePeduncle) {
  Cloud c;
  const Eigen::Vector3f up(0, -1, 0), top(0.f, -0.02f, 0.5f);
  addSphere(c, {0.f, 0.f, 0.5f}, 0.02f, kRed);
  // Up 10 mm from the top, then 40 mm sideways sagging 9 mm down, far more
  // than the tube is thick.
  addTube(c, top, top + Eigen::Vector3f(0, -0.010f, 0), 0.0015f, kGreen);
  addTube(c, top + Eigen::Vector3f(0, -0.010f, 0), top + Eigen::Vector3f(0.04f, -0.001f, 0), 0.0015f, kGreen);
  finish(c);
  const VoxelGrid dense = VoxelGrid::build(c, 0.003f, 1);
  std::vector<int> seeds;
  for (int v = 0; v < dense.size(); ++v)
    if ((dense.center(v) - Eigen::Vector3f(0, 0, 0.5f)).norm() < 0.022f) seeds.push_back(v);
  auto reach = [&](bool never_down) {
    DetectorConfig config;
    config.growth_steps_never_down = never_down;
    float far = 0;
    for (int v : expandUpward(dense, seeds, top, up, config).voxels) far = std::max(far, dense.center(v).x());
    return far;
  };
  EXPECT_GT(reach(false), 0.036f);  // to the end of the sag
  EXPECT_LT(reach(true), 0.030f);   // stops where the first step must go down
}

TEST(CutSelection, CalyxNextToTheFruitAnchorsTheFruitSideOnly) {
  DetectorConfig config;
  PeduncleStats stats;
  // Nodes along one path: fruit, calyx (wide, low), three peduncle nodes,
  // then stem (wide, high). Heights in metres above the fruit top.
  struct Spec {
    float w, h, d;
    bool fruit;
  };
  const std::vector<Spec> specs{{0.02f, 0.f, 0.002f, true},       {0.012f, 0.004f, 0.005f, false},
                                {0.0045f, 0.008f, 0.009f, false}, {0.0045f, 0.012f, 0.013f, false},
                                {0.0045f, 0.016f, 0.017f, false}, {0.012f, 0.02f, 0.021f, false}};
  SliceGraph g;
  std::vector<std::uint8_t> fruit;
  for (std::size_t i = 0; i < specs.size(); ++i) {
    SliceNode n;
    n.slice = static_cast<int>(i);
    n.width = specs[i].w;
    n.height = specs[i].h;
    n.distance = specs[i].d;
    n.mahalanobis = mahalanobis(stats, n.width, n.distance);
    g.nodes.push_back(n);
    fruit.push_back(specs[i].fruit);
  }
  g.children.assign(specs.size(), {});
  g.parent_count.assign(specs.size(), 0);
  for (std::size_t i = 0; i + 1 < specs.size(); ++i) {
    g.edges.emplace_back(i, i + 1);
    g.children[i].push_back(static_cast<int>(i + 1));
    ++g.parent_count[i + 1];
  }
  const auto roles = classifyNodes(g, fruit, stats, config);
  EXPECT_EQ(roles[1], NodeRole::Calyx);
  EXPECT_EQ(roles[5], NodeRole::Stem);
  const PathSet paths = enumerateLongestPaths(g, 10);
  const PathChoice choice = choosePathNode(g, paths, roles, config, 1);
  ASSERT_TRUE(choice.accepted) << choice.reason;
  EXPECT_EQ(choice.node, 3);  // d = 13 mm, w = 4.5 mm: D = 0, the minimum
  EXPECT_EQ(choice.segment_begin, 2);
  EXPECT_EQ(choice.segment_end, 4);

  // Without the fruit node the calyx-like node is a low stem: nothing to cut.
  fruit[0] = 0;
  const auto no_fruit = classifyNodes(g, fruit, stats, config);
  EXPECT_FALSE(choosePathNode(g, paths, no_fruit, config, 1).accepted);
}

TEST(CutSelection, TheCutKeepsClearOfTheStemNode) {
  // A vertical peduncle whose last node sits one slice under a wide stem
  // node: with the clearance on, the cut moves off the junction node.
  Cloud c;
  const Eigen::Vector3f up(0, -1, 0), top(0.f, -0.02f, 0.45f);
  addSphere(c, {0.f, 0.f, 0.45f}, 0.02f, kRed);
  addTube(c, top, top + Eigen::Vector3f(0, -0.012f, 0), 0.002f, kGreen);
  addTube(c, top + Eigen::Vector3f(-0.02f, -0.0135f, 0), top + Eigen::Vector3f(0.02f, -0.0135f, 0), 0.006f, kGreen);
  finish(c);
  const VoxelGrid dense = VoxelGrid::build(c, 0.003f, 1);
  std::vector<int> voxels;
  for (int v = 0; v < dense.size(); ++v)
    if ((dense.center(v) - top).dot(up) >= -0.003f) voxels.push_back(v);
  SliceGraph g = buildSliceGraph(dense, voxels, up, {0, 0, 1}, 0.003f);
  PeduncleStats stats;
  stats.mu_d = 0.012;  // pulls the first minimum up to the junction
  measureNodes(g, dense, c, top, up, stats);
  std::vector<std::uint8_t> fruit(g.nodes.size(), 0);
  for (std::size_t n = 0; n < g.nodes.size(); ++n) fruit[n] = g.nodes[n].slice == 0;
  DetectorConfig config;
  const auto roles = classifyNodes(g, fruit, stats, config);
  const PathSet paths = enumerateLongestPaths(g, 10);
  config.min_stem_clearance = 0.f;
  const PathChoice at_junction = choosePathNode(g, paths, roles, config, 1, &dense);
  config.min_stem_clearance = 0.004f;
  const PathChoice clear = choosePathNode(g, paths, roles, config, 1, &dense);
  ASSERT_TRUE(at_junction.accepted) << at_junction.reason;
  ASSERT_TRUE(clear.accepted) << clear.reason;
  EXPECT_EQ(at_junction.position, at_junction.segment_end);  // right under the stem
  EXPECT_LT(clear.position, at_junction.position);
  EXPECT_LT(g.nodes[clear.node].height, g.nodes[at_junction.node].height);
}

// --- Far targets: the organized image grid.

namespace {

constexpr float kFx = 600.f, kFy = 590.f, kCx = 40.5f, kCy = 30.25f;  // not the generator's, on purpose
constexpr int kWidth = 80, kHeight = 60;

// An organized cloud seen through the pinhole above, depth per pixel from
// `depth` (NaN or <= 0: no return).
Cloud organizedCloud(const std::function<float(int, int)>& depth) {
  Cloud c;
  c.width = kWidth;
  c.height = kHeight;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < kHeight; ++v)
    for (int u = 0; u < kWidth; ++u) {
      const float z = depth(u, v);
      c.points.push_back(
          z > 0.f ? Eigen::Vector3f((static_cast<float>(u) - kCx) / kFx * z, (static_cast<float>(v) - kCy) / kFy * z, z)
                  : Eigen::Vector3f(nan, nan, nan));
      c.colors.push_back(kGreen);
    }
  return c;
}

std::size_t pixelIndex(int u, int v) { return static_cast<std::size_t>(v) * kWidth + static_cast<std::size_t>(u); }

}  // namespace

TEST(DepthSmoothing, AFarPixelTakesItsNeighboursMedianAnEdgeAndANearPixelKeepTheirs) {
  // Left of column 40 a plane at 0.9 m with one pixel 6 mm nearer (noise,
  // within the 14.6 mm tolerance there); right of it a wall at 1.2 m; below
  // row 30 a plane at 0.5 m with one pixel 6 mm nearer.
  const Cloud c = organizedCloud([](int u, int v) {
    if (v >= 30) return u == 10 && v == 40 ? 0.494f : 0.5f;
    if (u == 10 && v == 10) return 0.894f;
    return u < 40 ? 0.9f : 1.2f;
  });
  std::vector<int> all(c.points.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  EXPECT_TRUE(anyFartherThan(c, all, 0.7f));
  EXPECT_FALSE(anyFartherThan(c, {static_cast<int>(pixelIndex(10, 40))}, 0.7f));
  const Cloud s = smoothFarDepth(c, all, 0.7f, 0.018f);
  const Eigen::Vector3f& spike = s.points[pixelIndex(10, 10)];
  EXPECT_FLOAT_EQ(spike.z(), 0.9f);
  // Moved along its ray: x / z unchanged.
  EXPECT_NEAR(spike.x() / spike.z(), c.points[pixelIndex(10, 10)].x() / c.points[pixelIndex(10, 10)].z(), 1e-6f);
  // Its neighbours keep their depth (the spike is one of nine), and so do
  // the plane's edge beside the wall and the wall's beside the plane: 300 mm
  // apart, beyond the tolerance.
  EXPECT_FLOAT_EQ(s.points[pixelIndex(11, 10)].z(), 0.9f);
  EXPECT_FLOAT_EQ(s.points[pixelIndex(39, 10)].z(), 0.9f);
  EXPECT_FLOAT_EQ(s.points[pixelIndex(40, 10)].z(), 1.2f);
  // Near pixels, and far pixels not asked for, are left as they are.
  EXPECT_EQ(s.points[pixelIndex(10, 40)], c.points[pixelIndex(10, 40)]);
  const Cloud others = smoothFarDepth(c, {static_cast<int>(pixelIndex(11, 10))}, 0.7f, 0.018f);
  EXPECT_EQ(others.points[pixelIndex(10, 10)], c.points[pixelIndex(10, 10)]);
  // Unorganized: nothing to take neighbours from.
  Cloud unorganized = c;
  unorganized.width = static_cast<int>(c.points.size());
  unorganized.height = 1;
  EXPECT_EQ(smoothFarDepth(unorganized, all, 0.7f, 0.018f).points[pixelIndex(10, 10)].z(), 0.894f);
}

// Every pixel, the image's edges and corners among them, against the
// smoothing as its definition reads: the median of the depths within the
// tolerance in the 3x3 neighbourhood, clipped to the image, bit for bit.
TEST(DepthSmoothing, EveryPixelAsTheDefinitionReadsInsideAndAtTheEdges) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> noise(-0.01f, 0.01f);
  std::uniform_int_distribution<int> kind(0, 9);
  // Planes at 0.9 and 1.2 m with noise, some holes, some near pixels.
  Cloud c = organizedCloud([&](int u, int v) {
    const int k = kind(rng);
    if (k == 0) return 0.f;
    if (k == 1) return 0.5f;
    return (u + v) % 17 < 9 ? 0.9f + noise(rng) : 1.2f + noise(rng);
  });
  c.labels.assign(c.points.size(), 3);
  c.source = "noisy planes";
  c.finite_count = 1234;
  std::vector<int> all(c.points.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  const float from = 0.7f, tolerance_per_m2 = 0.018f;
  const Cloud s = smoothFarDepth(c, all, from, tolerance_per_m2);
  // All else copied as it is.
  EXPECT_EQ(s.colors, c.colors);
  EXPECT_EQ(s.labels, c.labels);
  EXPECT_EQ(s.width, c.width);
  EXPECT_EQ(s.height, c.height);
  EXPECT_EQ(s.source, c.source);
  EXPECT_EQ(s.finite_count, c.finite_count);
  ASSERT_EQ(s.points.size(), c.points.size());
  int moved = 0;
  for (int v = 0; v < kHeight; ++v)
    for (int u = 0; u < kWidth; ++u) {
      const Eigen::Vector3f& p = c.points[pixelIndex(u, v)];
      Eigen::Vector3f expected = p;
      if (p.allFinite() && p.z() > from) {
        std::vector<float> near;
        for (int y = std::max(0, v - 1); y <= std::min(kHeight - 1, v + 1); ++y)
          for (int x = std::max(0, u - 1); x <= std::min(kWidth - 1, u + 1); ++x) {
            const float q = c.points[pixelIndex(x, y)].z();
            if (std::abs(q - p.z()) <= tolerance_per_m2 * p.z() * p.z()) near.push_back(q);
          }
        std::sort(near.begin(), near.end());
        expected = p * (near[near.size() / 2] / p.z());
      }
      const Eigen::Vector3f& got = s.points[pixelIndex(u, v)];
      if (!p.allFinite()) {
        EXPECT_FALSE(got.allFinite()) << u << ", " << v;
        continue;
      }
      EXPECT_EQ(got, expected) << u << ", " << v;
      moved += got != p;
    }
  EXPECT_GT(moved, kWidth * kHeight / 4);  // the noise moves most far pixels
}

// The nine values of 0-1 pattern `bits` (bit k is value k); returns how many are 1.
static int zeroOnePattern(int bits, float (&values)[kMedianNeighbourhood]) {
  int ones = 0;
  for (int k = 0; k < kMedianNeighbourhood; ++k) {
    values[k] = static_cast<float>((bits >> k) & 1);
    ones += (bits >> k) & 1;
  }
  return ones;
}

TEST(DepthSmoothing, MedianOfNineSortsEveryPatternAndPicksTheFiniteValuesMiddle) {
  // A compare-exchange network sorts every input if it sorts every input of
  // zeros and ones (Knuth's 0-1 principle): all 512 of them.
  for (int bits = 0; bits < (1 << kMedianNeighbourhood); ++bits) {
    float values[kMedianNeighbourhood];
    const int ones = zeroOnePattern(bits, values);
    medianOfNine(values, kMedianNeighbourhood);
    for (int k = 0; k < kMedianNeighbourhood; ++k)
      ASSERT_EQ(values[k], k >= kMedianNeighbourhood - ones ? 1.f : 0.f) << "pattern " << bits;
  }
  // Against nth_element over the finite values, padded with infinities as
  // the smoothing pads a neighbourhood at an edge or a depth jump; ties too.
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> depth_mm(880, 890);
  for (int trial = 0; trial < 2000; ++trial) {
    const int count = 1 + trial % kMedianNeighbourhood;
    float values[kMedianNeighbourhood];
    std::vector<float> finite;
    for (int k = 0; k < kMedianNeighbourhood; ++k) values[k] = std::numeric_limits<float>::infinity();
    for (int k = 0; k < count; ++k) finite.push_back(values[k] = 1e-3f * static_cast<float>(depth_mm(rng)));
    std::shuffle(values, values + kMedianNeighbourhood, rng);
    std::nth_element(finite.begin(), finite.begin() + count / 2, finite.end());
    ASSERT_EQ(medianOfNine(values, count), finite[count / 2]) << "trial " << trial;
  }
  // Nine finite values by the shorter network: every 0-1 pattern (the
  // principle holds for min-max networks that select, too), and ties.
  for (int bits = 0; bits < (1 << kMedianNeighbourhood); ++bits) {
    float values[kMedianNeighbourhood];
    const int ones = zeroOnePattern(bits, values);
    ASSERT_EQ(medianOfAllNine(values), ones > kMedianNeighbourhood / 2 ? 1.f : 0.f) << "pattern " << bits;
  }
  for (int trial = 0; trial < 2000; ++trial) {
    float values[kMedianNeighbourhood], sorted[kMedianNeighbourhood];
    for (int k = 0; k < kMedianNeighbourhood; ++k) sorted[k] = values[k] = 1e-3f * static_cast<float>(depth_mm(rng));
    ASSERT_EQ(medianOfAllNine(values), medianOfNine(sorted, kMedianNeighbourhood)) << "trial " << trial;
  }
}

TEST(PixelProjection, ReadsThePinholeOfAnOrganizedCloudFromItsPoints) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> depth(0.3f, 1.5f);
  const Cloud c = organizedCloud([&](int u, int v) { return (u * 7 + v * 3) % 5 == 0 ? 0.f : depth(rng); });
  const PixelProjection p = PixelProjection::of(c);
  ASSERT_TRUE(p.valid);
  EXPECT_NEAR(p.fx, kFx, 0.05f);
  EXPECT_NEAR(p.fy, kFy, 0.05f);
  EXPECT_NEAR(p.cx, kCx, 0.01f);
  EXPECT_NEAR(p.cy, kCy, 0.01f);
  const Eigen::Vector2f px = p.pixel(c.points[pixelIndex(17, 23)]);
  EXPECT_NEAR(px.x(), 17.f, 1e-3f);
  EXPECT_NEAR(px.y(), 23.f, 1e-3f);
  Cloud unorganized = c;
  unorganized.width = static_cast<int>(c.points.size());
  unorganized.height = 1;
  EXPECT_FALSE(PixelProjection::of(unorganized).valid);
}

// A stem model as a fit would give it: the axis through `point` along
// `direction`, of `radius`.
StemModel fittedStem(const Eigen::Vector3f& point, const Eigen::Vector3f& direction, float radius) {
  StemModel stem;
  stem.found = true;
  stem.point = point;
  stem.direction = direction;
  stem.radius = radius;
  return stem;
}

TEST(SurfaceBeside, APeduncleStandsFreeALeafsFaceDoesNotAndTheStemBesideItIsLeftOut) {
  // A horizontal strip 3 pixels high (rows 29-31, 4.5 mm at 0.9 m) at 0.9 m.
  const auto strip = [](int v) { return v >= 29 && v <= 31; };
  const DetectorConfig config;
  const Eigen::Vector3f along = Eigen::Vector3f::UnitX(), across = Eigen::Vector3f::UnitY();
  const float offset = 0.00375f;  // the widest peduncle's half width
  auto test = [&](const Cloud& c, const StemModel& stem) {
    const PixelProjection p = PixelProjection::of(c);
    const Eigen::Vector3f center = c.points[pixelIndex(40, 30)];
    return surfaceBeside(c, p, stem, center, along, across, offset, config);
  };
  const StemModel no_stem;
  // In front of a wall 0.3 m behind, or of nothing: free on both sides.
  const SurfaceBeside free = test(organizedCloud([&](int, int v) { return strip(v) ? 0.9f : 1.2f; }), no_stem);
  EXPECT_FALSE(free.inside_surface);
  EXPECT_GT(free.sampled_left, 0);
  EXPECT_EQ(free.open_left, free.sampled_left);
  EXPECT_FALSE(test(organizedCloud([&](int, int v) { return strip(v) ? 0.9f : 0.f; }), no_stem).inside_surface);
  // A leaf's face: the same depth above the strip, or tilting nearer below it.
  EXPECT_TRUE(
      test(organizedCloud([&](int, int v) { return strip(v) || v < 29 ? 0.9f : 1.2f; }), no_stem).inside_surface);
  EXPECT_TRUE(test(organizedCloud([&](int, int v) {
                     return strip(v) ? 0.9f : v > 31 ? 0.9f - 0.002f * static_cast<float>(v - 31) : 1.2f;
                   }),
                   no_stem)
                  .inside_surface);
  // The surface above is the stem's face: those samples are left out.
  const Cloud beside_stem = organizedCloud([&](int, int v) { return strip(v) || v < 29 ? 0.9f : 1.2f; });
  const StemModel stem = fittedStem(beside_stem.points[pixelIndex(40, 25)] + Eigen::Vector3f(0.f, 0.f, 0.006f),
                                    Eigen::Vector3f::UnitX(), 0.006f);  // axis behind its face
  const SurfaceBeside s = test(beside_stem, stem);
  EXPECT_FALSE(s.inside_surface);
  EXPECT_EQ(s.sampled_left + s.sampled_right, s.open_left + s.open_right);
}

TEST(SurfaceBeside, ACutInFrontOfTheStemsSilhouetteLeavesTheStemBehindItOut) {
  // A horizontal strip (rows 29-31) at 0.9 m crossing in front of a
  // vertical stem (columns 37-43, 4.5 mm either side of the cut) that ends
  // at the strip: above it the stem's pixels at 0.905 m, 4 mm in front of
  // the fitted surface (the smooth part of the depth noise), below it
  // nothing nearer than 1.2 m.
  const Cloud c = organizedCloud([](int u, int v) {
    if (v >= 29 && v <= 31) return 0.9f;
    return v < 29 && std::abs(u - 40) <= 3 ? 0.905f : 1.2f;
  });
  const PixelProjection p = PixelProjection::of(c);
  const Eigen::Vector3f center = c.points[pixelIndex(40, 30)];
  const StemModel stem = fittedStem(Eigen::Vector3f(center.x(), 0.f, 0.915f), Eigen::Vector3f::UnitY(), 0.006f);
  ASSERT_LT(stem.silhouetteDistance(center), 0.f);
  auto inside = [&](float far_front_clearance) {
    DetectorConfig config;
    config.far_front_clearance = far_front_clearance;
    return surfaceBeside(c, p, stem, center, Eigen::Vector3f::UnitX(), Eigen::Vector3f::UnitY(), 0.00375f, config)
        .inside_surface;
  };
  EXPECT_FALSE(inside(0.003f));
  EXPECT_TRUE(inside(0.f));  // the stem's pixels 4 mm off its fit read as a surface above the cut
}

TEST(StemModel, SilhouetteDistanceIsAcrossTheLineOfSightOnly) {
  const StemModel stem = fittedStem(Eigen::Vector3f(0.f, 0.f, 1.f), Eigen::Vector3f::UnitY(), 0.005f);
  // 8 mm in front of the axis, on its line of sight: 3 mm clear in 3D, on the silhouette.
  const Eigen::Vector3f in_front(0.f, 0.02f, 0.992f);
  EXPECT_NEAR(stem.surfaceDistance(in_front), 0.003f, 1e-6f);
  EXPECT_NEAR(stem.silhouetteDistance(in_front), -0.005f, 1e-6f);
  // 9 mm to its side at its depth: 4 mm clear either way.
  const Eigen::Vector3f beside(0.009f, 0.02f, 1.f);
  EXPECT_NEAR(stem.surfaceDistance(beside), 0.004f, 1e-6f);
  EXPECT_NEAR(stem.silhouetteDistance(beside), 0.004f, 1e-4f);
}

TEST(StemModel, InFrontOfAxisIsNearerTheCameraAlongTheRay) {
  const StemModel stem = fittedStem(Eigen::Vector3f(0.f, 0.f, 1.f), Eigen::Vector3f::UnitY(), 0.005f);
  EXPECT_TRUE(stem.inFrontOfAxis(Eigen::Vector3f(0.f, 0.02f, 0.99f)));
  EXPECT_FALSE(stem.inFrontOfAxis(Eigen::Vector3f(0.f, 0.02f, 1.01f)));
  // Off to the side, the ray's closest approach to the axis decides, not z alone.
  EXPECT_TRUE(stem.inFrontOfAxis(Eigen::Vector3f(0.02f, 0.f, 0.995f)));
  EXPECT_FALSE(stem.inFrontOfAxis(Eigen::Vector3f(0.02f, 0.f, 1.005f)));
}
