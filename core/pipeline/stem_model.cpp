#include "cutpoint/pipeline/stem_model.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace cutpoint {

namespace {

constexpr int kMinCandidates = 8;          // fewer voxels cannot hold a stem and its surroundings
constexpr int kMaxScoredVoxels = 600;      // hypotheses are scored on an even subsample of this many
constexpr float kMaxShellDensity = 0.3f;   // (2 x fuller shell) / band; table1: same detections, fewer FPs
constexpr float kMeanFrontDepth = 0.785f;  // mean depth of a half cylinder's visible face, in radii (pi/4)
// Voxel centroids at the band's edges sit inside the stem's silhouette; this
// share of a voxel added to the 5-95 % half-width makes the radius unbiased
// on table1 (median error +0.9 mm with half a voxel, about 0 with 0.2).
constexpr float kEdgeVoxelShare = 0.2f;
// Refits to the narrower depth band after the first: the second changes the
// axis by a fraction of a degree, a third not at all (table1, five seeds).
constexpr int kRefitPasses = 2;
constexpr std::size_t kMinRefitInliers = 10;  // fewer: keep the wider band's fit
// A leaf beside the stem fills a shell over part of the stem's length, a
// strip of leaf taken for a stem over all of it: a band this long whose
// shells are free over this share of its stretches is a stem beside a leaf,
// whatever its shells hold in all (table1 seeds 1, 2, 3, 6: 6 fits on the
// true stem, 80-100 mm long, free over 40-70 % of 10 mm stretches, against
// 36 off any target's stem, of which 1 as long and as free).
constexpr float kStretch = 0.01f;
constexpr int kMinStretchesBesideLeaf = 8;
constexpr float kMinFreeShareBesideLeaf = 0.4f;

// Across the line of sight (`lateral`) and along it (`depth`), both
// perpendicular to the line direction `d`.
void bandFrame(const Eigen::Vector3f& d, const Eigen::Vector3f& view_axis, Eigen::Vector3f& lateral,
               Eigen::Vector3f& depth) {
  lateral = d.cross(view_axis);
  if (lateral.norm() < 1e-6f) lateral = d.unitOrthogonal();
  lateral.normalize();
  depth = lateral.cross(d).normalized();
  if (depth.dot(view_axis) < 0.f) depth = -depth;
}

}  // namespace

float StemModel::distance(const Eigen::Vector3f& p) const {
  const Eigen::Vector3f r = p - point;
  return (r - r.dot(direction) * direction).norm();
}

float StemModel::along(const Eigen::Vector3f& p) const { return (p - point).dot(direction); }

StemModel fitStem(const VoxelGrid& dense, const std::vector<int>& candidates, const Eigen::Vector3f& up,
                  const Eigen::Vector3f& view_axis, const DetectorConfig& config, std::uint32_t seed) {
  const int n = static_cast<int>(candidates.size());
  if (n < kMinCandidates) {
    StemModel none;
    none.reason = "too few non-fruit voxels around the fruit to look for a stem";
    return none;
  }
  std::vector<Eigen::Vector3f> c(n);
  for (int i = 0; i < n; ++i) c[i] = dense.centroid(candidates[i]);
  const int step = std::max(1, n / kMaxScoredVoxels);
  const float band = config.stem_band_half_width, depth_band = config.stem_band_depth;
  const Eigen::Vector3f u = up.normalized();

  // Voxels in the band, and in the shells of the same width on either side
  // of it: the fuller shell counts, so a band along a leaf's edge (empty on
  // one side only) scores no better than one inside the leaf.
  auto count = [&](const Eigen::Vector3f& p, const Eigen::Vector3f& d, int stride, int& in, int& shell) {
    Eigen::Vector3f lateral, depth;
    bandFrame(d, view_axis, lateral, depth);
    in = 0;
    int left = 0, right = 0;
    // Counted without branches: which band a voxel falls in is a coin toss
    // to the branch predictor, and this runs for every hypothesis.
    const float shell_edge = 2.f * band;
    for (int k = 0; k < n; k += stride) {
      const Eigen::Vector3f r = c[k] - p;
      const bool in_depth = !(std::abs(r.dot(depth)) > depth_band);
      const float l = r.dot(lateral);
      in += in_depth & (std::abs(l) <= band);
      right += in_depth & (l > band) & (l <= shell_edge);
      left += in_depth & (l < -band) & (l >= -shell_edge);
    }
    shell = 2 * std::max(left, right);
  };

  // Whether the band about the line through p along d, from lo to hi along
  // it, has both shells as free as the whole-band test asks over enough of
  // its 10 mm stretches (kMinStretchesBesideLeaf, kMinFreeShareBesideLeaf).
  auto freeOverEnoughStretches = [&](const Eigen::Vector3f& p, const Eigen::Vector3f& d, float lo, float hi) {
    Eigen::Vector3f lateral, depth;
    bandFrame(d, view_axis, lateral, depth);
    const int bins = std::max(1, static_cast<int>(std::ceil((hi - lo) / kStretch)));
    std::vector<int> in(bins, 0), left(bins, 0), right(bins, 0);
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector3f r = c[k] - p;
      const int b = static_cast<int>(std::floor((r.dot(d) - lo) / kStretch));
      if (b < 0 || b >= bins || std::abs(r.dot(depth)) > depth_band) continue;
      const float l = r.dot(lateral);
      in[b] += std::abs(l) <= band;
      right[b] += l > band && l <= 2.f * band;
      left[b] += l < -band && l >= -2.f * band;
    }
    int stretches = 0, free = 0;
    for (int b = 0; b < bins; ++b) {
      if (in[b] == 0) continue;
      ++stretches;
      free += 2.f * static_cast<float>(std::max(left[b], right[b])) <= kMaxShellDensity * static_cast<float>(in[b]);
    }
    return stretches >= kMinStretchesBesideLeaf &&
           static_cast<float>(free) >= kMinFreeShareBesideLeaf * static_cast<float>(stretches);
  };

  // One search among the lines within a tilt of `u` (cosine cos_tilt).
  auto fitWithin = [&](float cos_tilt) {
    StemModel m;
    std::mt19937 rng(seed);
    int best_score = 0;
    Eigen::Vector3f best_p = Eigen::Vector3f::Zero(), best_d = Eigen::Vector3f::Zero();
    for (int it = 0; it < config.stem_fit_iterations; ++it) {
      const int i = static_cast<int>(rng() % static_cast<std::uint32_t>(n));
      const int j = static_cast<int>(rng() % static_cast<std::uint32_t>(n));
      Eigen::Vector3f d = c[j] - c[i];
      const float len = d.norm();
      if (len < 0.5f * config.stem_min_length) continue;
      d /= len;
      if (d.dot(u) < 0.f) d = -d;
      if (d.dot(u) < cos_tilt) continue;
      int in = 0, shell = 0;
      count(c[i], d, step, in, shell);
      if (in - shell > best_score) {
        best_score = in - shell;
        best_p = c[i];
        best_d = d;
      }
    }
    if (best_score == 0) {
      m.reason = "no near-vertical line of voxels around the fruit (no stem in view)";
      return m;
    }

    // Refit the axis direction to the inliers (principal axis), then to the
    // inliers within the narrower refit band of that axis, then read the
    // band's centre and half-width across the line of sight.
    Eigen::Vector3f lateral, depth, mean, d = best_d;
    std::vector<int> inliers;
    std::vector<int> all(n);
    for (int k = 0; k < n; ++k) all[k] = k;
    // Keeps those of `from` within the band about the line through p along d.
    auto refit = [&](const std::vector<int>& from, const Eigen::Vector3f& p, float depth_limit) {
      bandFrame(d, view_axis, lateral, depth);
      std::vector<int> kept;
      for (int k : from) {
        const Eigen::Vector3f r = c[k] - p;
        if (std::abs(r.dot(depth)) <= depth_limit && std::abs(r.dot(lateral)) <= band) kept.push_back(k);
      }
      if (kept.size() < kMinRefitInliers && !inliers.empty()) return false;  // keep the wider fit
      inliers = std::move(kept);
      mean = Eigen::Vector3f::Zero();
      for (int k : inliers) mean += c[k];
      mean /= static_cast<float>(inliers.size());
      Eigen::Matrix3f cov = Eigen::Matrix3f::Zero();
      for (int k : inliers) cov += (c[k] - mean) * (c[k] - mean).transpose();
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> eig(cov);
      Eigen::Vector3f axis = eig.eigenvectors().col(2).normalized();
      if (axis.dot(u) < 0.f) axis = -axis;
      if (axis.dot(u) >= cos_tilt) d = axis;  // else a short, wide band: keep the line
      return true;
    };
    refit(all, best_p, depth_band);
    for (int pass = 0; pass < kRefitPasses; ++pass)
      if (!refit(std::vector<int>(inliers), mean, config.stem_refit_band_depth)) break;
    bandFrame(d, view_axis, lateral, depth);
    std::vector<float> offsets;
    float lo = std::numeric_limits<float>::infinity(), hi = -lo;
    for (int k : inliers) {
      const Eigen::Vector3f r = c[k] - mean;
      offsets.push_back(r.dot(lateral));
      lo = std::min(lo, r.dot(d));
      hi = std::max(hi, r.dot(d));
    }
    std::sort(offsets.begin(), offsets.end());
    const auto quantile = [&](float q) {
      return offsets[std::min(offsets.size() - 1,
                              static_cast<std::size_t>(q * static_cast<float>(offsets.size() - 1) + 0.5f))];
    };
    const float q05 = quantile(0.05f), q95 = quantile(0.95f);
    m.radius = 0.5f * (q95 - q05) + kEdgeVoxelShare * dense.voxelSize();
    m.direction = d;
    m.point = mean + 0.5f * (q05 + q95) * lateral + kMeanFrontDepth * m.radius * depth;
    m.length = hi - lo;
    m.inliers = static_cast<int>(inliers.size());
    if (m.length < config.stem_min_length) {
      m.reason = "the most stem-like line of voxels is too short to be the stem";
      return m;
    }
    // A stem's visible face is a surface several voxels wide: along its axis
    // it holds several inliers per voxel length (table1: at least 5.3 for
    // the fits on the true stem), a scatter of voxels across leaves and
    // background a line happens to thread holds one or two.
    if (static_cast<float>(m.inliers) < config.stem_min_inliers_per_voxel * m.length / dense.voxelSize()) {
      m.reason = "the most stem-like line of voxels is too sparse to be the stem (a scatter, not a surface)";
      return m;
    }
    if (m.radius > config.stem_max_radius) {
      m.reason = "the most stem-like line of voxels is too wide to be a stem";
      return m;
    }
    // The fitted band must stand free: voxels filling a shell beside it (at
    // kMaxShellDensity of the band's density or more, over the whole candidate
    // set) make it a strip of a leaf, not a stem.
    int in = 0, shell = 0;
    const Eigen::Vector3f on_axis = mean + 0.5f * (q05 + q95) * lateral;
    count(on_axis, d, 1, in, shell);
    if (static_cast<float>(shell) > kMaxShellDensity * static_cast<float>(in) &&
        !freeOverEnoughStretches(on_axis, d, lo, hi)) {
      m.reason = "the most stem-like line of voxels has a surface beside it (a leaf, not a stem)";
      return m;
    }
    m.found = true;
    return m;
  };
  // The most upright line that qualifies: the search among lines within
  // stem_preferred_tilt_deg first, and only where it finds no stem among
  // all up to stem_max_tilt_deg. A line leaning further across the
  // candidates is more often a leaf's midrib, a peduncle or a neighbour's
  // stem than the stem: table1 stems lean at most 20 degrees from `up`, and
  // of the fits more than 10 degrees off the true axis (3 to 6 per seed),
  // most lean 25 to 35 degrees.
  const auto cosOf = [](float deg) { return std::cos(deg * static_cast<float>(M_PI) / 180.f); };
  if (config.stem_preferred_tilt_deg < config.stem_max_tilt_deg) {
    StemModel upright = fitWithin(cosOf(config.stem_preferred_tilt_deg));
    if (upright.found) return upright;
  }
  return fitWithin(cosOf(config.stem_max_tilt_deg));
}

}  // namespace cutpoint
