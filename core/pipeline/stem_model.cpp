#include "cutpoint/pipeline/stem_model.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "cutpoint/pipeline/band_count.h"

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

// The candidate voxels' centroids and the band every test of a line uses:
// stem_band_half_width across the line of sight, stem_band_depth along it,
// and the shells of the same width on either side.
class LineSearch {
 public:
  LineSearch(const VoxelGrid& dense, const std::vector<int>& candidates, const Eigen::Vector3f& up,
             const Eigen::Vector3f& view_axis, const DetectorConfig& config)
      : voxel_size_(dense.voxelSize()),
        u_(up.normalized()),
        view_axis_(view_axis),
        config_(config),
        n_(static_cast<int>(candidates.size())),
        step_(std::max(1, n_ / kMaxScoredVoxels)),
        band_(config.stem_band_half_width),
        depth_band_(config.stem_band_depth) {
    c_.resize(candidates.size());
    for (int i = 0; i < n_; ++i) {
      c_[i] = dense.centroid(candidates[i]);
      all_.push_back(c_[i]);
      if (i % step_ == 0) scored_.push_back(c_[i]);  // the RANSAC's subsample, contiguous for the packed loop
    }
  }

  // One search among the lines within a tilt of `up` (cosine cos_tilt).
  StemModel fitWithin(float cos_tilt, std::uint32_t seed) const {
    StemModel m;
    Eigen::Vector3f p, d;
    if (!bestLine(cos_tilt, seed, p, d)) {
      m.reason = "no near-vertical line of voxels around the fruit (no stem in view)";
      return m;
    }
    // Refit the axis direction to the inliers (principal axis), then to the
    // inliers within the narrower refit band of that axis, then read the
    // band's centre and half-width across the line of sight.
    std::vector<int> inliers;
    Eigen::Vector3f mean;
    std::vector<int> all(n_);
    for (int k = 0; k < n_; ++k) all[k] = k;
    refit(all, p, depth_band_, cos_tilt, d, inliers, mean);
    for (int pass = 0; pass < kRefitPasses; ++pass)
      if (!refit(std::vector<int>(inliers), mean, config_.stem_refit_band_depth, cos_tilt, d, inliers, mean)) break;
    Eigen::Vector3f lateral, depth;
    bandFrame(d, view_axis_, lateral, depth);
    std::vector<float> offsets;
    float lo = std::numeric_limits<float>::infinity(), hi = -lo;
    for (int k : inliers) {
      const Eigen::Vector3f r = c_[k] - mean;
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
    const Eigen::Vector3f on_axis = mean + 0.5f * (q05 + q95) * lateral;
    m.radius = 0.5f * (q95 - q05) + kEdgeVoxelShare * voxel_size_;
    m.direction = d;
    m.point = on_axis + kMeanFrontDepth * m.radius * depth;
    m.length = hi - lo;
    m.inliers = static_cast<int>(inliers.size());
    m.reason = whyNoStem(m, on_axis, lo, hi);
    m.found = m.reason.empty();
    return m;
  }

 private:
  // Voxels in the band, and twice those in the fuller shell beside it: a
  // band along a leaf's edge (empty on one side only) scores no better than
  // one inside the leaf. Over `points`: scored_ (every step_-th) or all_.
  void count(const Eigen::Vector3f& p, const Eigen::Vector3f& d, const PointColumns& points, int& in,
             int& shell) const {
    Eigen::Vector3f lateral, depth;
    bandFrame(d, view_axis_, lateral, depth);
    const BandCounts counts = countInBand(points, p, lateral, depth, band_, depth_band_);
    in = counts.in;
    shell = 2 * std::max(counts.left, counts.right);
  }

  // RANSAC over lines through pairs of candidates within the tilt; false
  // when no line scores above zero.
  bool bestLine(float cos_tilt, std::uint32_t seed, Eigen::Vector3f& best_p, Eigen::Vector3f& best_d) const {
    std::mt19937 rng(seed);
    int best_score = 0;
    best_p = best_d = Eigen::Vector3f::Zero();
    for (int it = 0; it < config_.stem_fit_iterations; ++it) {
      const int i = static_cast<int>(rng() % static_cast<std::uint32_t>(n_));
      const int j = static_cast<int>(rng() % static_cast<std::uint32_t>(n_));
      Eigen::Vector3f d = c_[j] - c_[i];
      const float len = d.norm();
      if (len < 0.5f * config_.stem_min_length) continue;
      d /= len;
      if (d.dot(u_) < 0.f) d = -d;
      if (d.dot(u_) < cos_tilt) continue;
      int in = 0, shell = 0;
      count(c_[i], d, scored_, in, shell);
      if (in - shell > best_score) {
        best_score = in - shell;
        best_p = c_[i];
        best_d = d;
      }
    }
    return best_score > 0;
  }

  // Keeps those of `from` within the band about the line through p along d
  // (depth_limit along the line of sight) as `inliers`, and refits d to
  // them; false, changing nothing, when too few are left to refit.
  bool refit(const std::vector<int>& from, const Eigen::Vector3f& p, float depth_limit, float cos_tilt,
             Eigen::Vector3f& d, std::vector<int>& inliers, Eigen::Vector3f& mean) const {
    Eigen::Vector3f lateral, depth;
    bandFrame(d, view_axis_, lateral, depth);
    std::vector<int> kept;
    for (int k : from) {
      const Eigen::Vector3f r = c_[k] - p;
      if (std::abs(r.dot(depth)) <= depth_limit && std::abs(r.dot(lateral)) <= band_) kept.push_back(k);
    }
    if (kept.size() < kMinRefitInliers && !inliers.empty()) return false;  // keep the wider fit
    inliers = std::move(kept);
    mean = Eigen::Vector3f::Zero();
    for (int k : inliers) mean += c_[k];
    mean /= static_cast<float>(inliers.size());
    Eigen::Matrix3f cov = Eigen::Matrix3f::Zero();
    for (int k : inliers) cov += (c_[k] - mean) * (c_[k] - mean).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> eig(cov);
    Eigen::Vector3f axis = eig.eigenvectors().col(2).normalized();
    if (axis.dot(u_) < 0.f) axis = -axis;
    if (axis.dot(u_) >= cos_tilt) d = axis;  // else a short, wide band: keep the line
    return true;
  }

  // Why the measured line is no stem, or "" when it is one.
  std::string whyNoStem(const StemModel& m, const Eigen::Vector3f& on_axis, float lo, float hi) const {
    if (m.length < config_.stem_min_length) return "the most stem-like line of voxels is too short to be the stem";
    // A stem's visible face is a surface several voxels wide: along its axis
    // it holds several inliers per voxel length (table1: at least 5.3 for
    // the fits on the true stem), a scatter of voxels across leaves and
    // background a line happens to thread holds one or two.
    if (static_cast<float>(m.inliers) < config_.stem_min_inliers_per_voxel * m.length / voxel_size_)
      return "the most stem-like line of voxels is too sparse to be the stem (a scatter, not a surface)";
    if (m.radius > config_.stem_max_radius) return "the most stem-like line of voxels is too wide to be a stem";
    // The fitted band must stand free: voxels filling a shell beside it (at
    // kMaxShellDensity of the band's density or more, over the whole candidate
    // set) make it a strip of a leaf, not a stem.
    int in = 0, shell = 0;
    count(on_axis, m.direction, all_, in, shell);
    if (static_cast<float>(shell) > kMaxShellDensity * static_cast<float>(in) &&
        !freeOverEnoughStretches(on_axis, m.direction, lo, hi))
      return "the most stem-like line of voxels has a surface beside it (a leaf, not a stem)";
    return "";
  }

  // Whether the band about the line through p along d, from lo to hi along
  // it, has both shells as free as the whole-band test asks over enough of
  // its 10 mm stretches (kMinStretchesBesideLeaf, kMinFreeShareBesideLeaf).
  bool freeOverEnoughStretches(const Eigen::Vector3f& p, const Eigen::Vector3f& d, float lo, float hi) const {
    Eigen::Vector3f lateral, depth;
    bandFrame(d, view_axis_, lateral, depth);
    const int bins = std::max(1, static_cast<int>(std::ceil((hi - lo) / kStretch)));
    std::vector<int> in(bins, 0), left(bins, 0), right(bins, 0);
    for (int k = 0; k < n_; ++k) {
      const Eigen::Vector3f r = c_[k] - p;
      const int b = static_cast<int>(std::floor((r.dot(d) - lo) / kStretch));
      if (b < 0 || b >= bins || std::abs(r.dot(depth)) > depth_band_) continue;
      const float l = r.dot(lateral);
      in[b] += std::abs(l) <= band_;
      right[b] += l > band_ && l <= 2.f * band_;
      left[b] += l < -band_ && l >= -2.f * band_;
    }
    int stretches = 0, free = 0;
    for (int b = 0; b < bins; ++b) {
      if (in[b] == 0) continue;
      ++stretches;
      free += 2.f * static_cast<float>(std::max(left[b], right[b])) <= kMaxShellDensity * static_cast<float>(in[b]);
    }
    return stretches >= kMinStretchesBesideLeaf &&
           static_cast<float>(free) >= kMinFreeShareBesideLeaf * static_cast<float>(stretches);
  }

  float voxel_size_;
  Eigen::Vector3f u_, view_axis_;
  const DetectorConfig& config_;
  std::vector<Eigen::Vector3f> c_;
  int n_, step_;
  PointColumns all_, scored_;  // c_ as columns: all of it, and the RANSAC's subsample
  float band_, depth_band_;
};

}  // namespace

float StemModel::distance(const Eigen::Vector3f& p) const {
  const Eigen::Vector3f r = p - point;
  return (r - r.dot(direction) * direction).norm();
}

float StemModel::silhouetteDistance(const Eigen::Vector3f& p) const {
  const Eigen::Vector3f normal = p.cross(direction);  // perpendicular to both the ray and the axis
  const float n = normal.norm();
  if (n < 1e-9f) return -radius;  // looking along the axis
  return std::abs((p - point).dot(normal)) / n - radius;
}

bool StemModel::inFrontOfAxis(const Eigen::Vector3f& p) const {
  const float range = p.norm();
  if (range < 1e-9f) return false;
  const Eigen::Vector3f ray = p / range;
  const float b = ray.dot(direction);
  const float denom = 1.f - b * b;
  if (denom < 1e-9f) return false;   // looking along the axis
  const Eigen::Vector3f w = -point;  // from the axis's point to the camera
  const float t = (b * direction.dot(w) - ray.dot(w)) / denom;
  return range < t;
}

float StemModel::along(const Eigen::Vector3f& p) const { return (p - point).dot(direction); }

StemModel fitStem(const VoxelGrid& dense, const std::vector<int>& candidates, const Eigen::Vector3f& up,
                  const Eigen::Vector3f& view_axis, const DetectorConfig& config, std::uint32_t seed) {
  if (static_cast<int>(candidates.size()) < kMinCandidates) {
    StemModel none;
    none.reason = "too few non-fruit voxels around the fruit to look for a stem";
    return none;
  }
  const LineSearch search(dense, candidates, up, view_axis, config);
  // The most upright line that qualifies: the search among lines within
  // stem_preferred_tilt_deg first, and only where it finds no stem among
  // all up to stem_max_tilt_deg. A line leaning further across the
  // candidates is more often a leaf's midrib, a peduncle or a neighbour's
  // stem than the stem: table1 stems lean at most 20 degrees from `up`, and
  // of the fits more than 10 degrees off the true axis (3 to 6 per seed),
  // most lean 25 to 35 degrees.
  const auto cosOf = [](float deg) { return std::cos(deg * static_cast<float>(M_PI) / 180.f); };
  if (config.stem_preferred_tilt_deg < config.stem_max_tilt_deg) {
    StemModel upright = search.fitWithin(cosOf(config.stem_preferred_tilt_deg), seed);
    if (upright.found) return upright;
  }
  return search.fitWithin(cosOf(config.stem_max_tilt_deg), seed);
}

}  // namespace cutpoint
