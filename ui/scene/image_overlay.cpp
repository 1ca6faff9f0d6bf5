#include "cutpoint/scene/image_overlay.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>

#include "cutpoint/io/cloud_io.h"
#include "cutpoint/io/errors.h"
#include "cutpoint/io/ground_truth.h"
#include "cutpoint/io/image_file.h"
#include "cutpoint/io/json_file.h"
#include "cutpoint/pipeline/trace.h"
#include "cutpoint/scene/scene_builder.h"

namespace cutpoint::scene {
namespace fs = std::filesystem;

namespace {
constexpr int kMinFitPoints = 3;
constexpr double kDepthLowQuantile = 0.02, kDepthHighQuantile = 0.98;
constexpr double kColorLowQuantile = 0.01, kColorHighQuantile = 0.99;
constexpr float kFruitTopRadiusPx = 5.f, kCutRadiusPx = 6.f, kNodeRadiusPx = 2.5f, kLabelRadiusPx = 4.f;
constexpr float kDimFactor = 0.45f;  // rejected targets' markers

Color dim(const Color& c) { return {c.r * kDimFactor, c.g * kDimFactor, c.b * kDimFactor}; }
}  // namespace

// ------------------------------------------------------------------- intrinsics

std::optional<Pinhole> fitPinhole(const Cloud& cloud) {
  if (!cloud.organized() || cloud.width <= 0) return std::nullopt;
  // Normal equations of u = fx * (x/z) + cx and v = fy * (y/z) + cy.
  Eigen::Matrix2d au = Eigen::Matrix2d::Zero(), av = Eigen::Matrix2d::Zero();
  Eigen::Vector2d bu = Eigen::Vector2d::Zero(), bv = Eigen::Vector2d::Zero();
  std::size_t n = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3f& p = cloud.points[i];
    if (!isFinitePoint(p) || !(p.z() > 0)) continue;
    const double a = p.x() / static_cast<double>(p.z()), b = p.y() / static_cast<double>(p.z());
    const double u = static_cast<double>(i % cloud.width), v = static_cast<double>(i / cloud.width);
    au += Eigen::Vector2d(a, 1) * Eigen::RowVector2d(a, 1);
    bu += Eigen::Vector2d(a, 1) * u;
    av += Eigen::Vector2d(b, 1) * Eigen::RowVector2d(b, 1);
    bv += Eigen::Vector2d(b, 1) * v;
    ++n;
  }
  if (n < kMinFitPoints || std::abs(au.determinant()) < 1e-12 || std::abs(av.determinant()) < 1e-12)
    return std::nullopt;
  const Eigen::Vector2d su = au.ldlt().solve(bu), sv = av.ldlt().solve(bv);
  Pinhole k{su[0], sv[0], su[1], sv[1]};
  if (!(std::isfinite(k.fx) && std::isfinite(k.fy) && std::abs(k.fx) > 1e-9 && std::abs(k.fy) > 1e-9))
    return std::nullopt;
  return k;
}

const char* organName(int label) {
  static const char* const names[kOrganClasses] = {"none", "stem", "fruit", "leaf", "flower"};
  return label >= 0 && label < kOrganClasses ? names[label] : "?";
}

Color organColor(int label) {
  switch (label) {
    case 1:
      return rgb8(140, 90, 40);
    case 2:
      return rgb8(230, 40, 40);
    case 3:
      return rgb8(60, 190, 60);
    case 4:
      return rgb8(250, 230, 40);
    default:
      return rgb8(0, 0, 0);
  }
}

bool CaptureImage::hasDepth(int x, int y) const { return contains(x, y) && isFinitePoint(cloud->points[index(x, y)]); }

std::optional<Eigen::Vector2d> CaptureImage::project(const Eigen::Vector3d& p) const {
  if (!p.allFinite() || !(p.z() > 1e-9)) return std::nullopt;
  return Eigen::Vector2d(k.fx * p.x() / p.z() + k.cx, k.fy * p.y() / p.z() + k.cy);
}

Eigen::Vector3d CaptureImage::backProject(double x, double y, double z) const {
  return {(x - k.cx) * z / k.fx, (y - k.cy) * z / k.fy, z};
}

std::optional<CaptureImage> captureImageOf(std::shared_ptr<const Cloud> cloud) {
  if (!cloud || !cloud->organized()) return std::nullopt;
  const auto k = fitPinhole(*cloud);
  if (!k) return std::nullopt;
  CaptureImage image;
  image.width = cloud->width;
  image.height = cloud->height;
  image.k = *k;
  image.cloud = std::move(cloud);
  return image;
}

std::string organLabelsFileFor(const std::string& capture_file) {
  std::error_code ec;
  const fs::path dir = fs::path(capture_file).parent_path();
  const std::string name = fs::path(capture_file).filename().string();
  if (name.size() > 10 && name.substr(name.size() - 10) == ".rgbd.json" && fs::is_regular_file(capture_file, ec)) {
    const nlohmann::json j = readJsonObject(capture_file, "an RGB-D manifest");
    if (auto it = j.find("label"); it != j.end() && it->is_string()) {
      const fs::path p(it->get<std::string>());
      return (p.is_absolute() ? p : dir / p).string();
    }
  }
  const fs::path beside = dir / (captureStem(capture_file) + ".label.png");
  if (fs::is_regular_file(beside, ec)) return beside.string();
  const fs::path plain = dir / "label.png";
  if (fs::is_regular_file(plain, ec)) return plain.string();
  return "";
}

void loadOrganLabels(CaptureImage& image, const std::string& file) {
  const cv::Mat m = readImageFile(file, ImageRead::Unchanged);
  if (m.cols != image.width || m.rows != image.height)
    throw InputError(file, "organ labels are " + std::to_string(m.cols) + "x" + std::to_string(m.rows) +
                               " but the capture is " + std::to_string(image.width) + "x" +
                               std::to_string(image.height));
  if (m.depth() != CV_8U && m.depth() != CV_16U) throw InputError(file, "organ labels must be 8- or 16-bit");
  image.organ_labels.assign(static_cast<std::size_t>(image.width) * image.height, 0);
  const int channels = m.channels();
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x) {
      const int v = m.depth() == CV_8U ? m.ptr<std::uint8_t>(y)[x * channels] : m.ptr<std::uint16_t>(y)[x * channels];
      image.organ_labels[image.index(x, y)] = static_cast<std::uint8_t>(std::clamp(v, 0, 255));
    }
  image.organ_labels_file = file;
}

// ------------------------------------------------------------------- points from pixels

namespace {
LabelPoint cloudPoint(const CaptureImage& image, int x, int y) {
  LabelPoint p;
  p.index = static_cast<std::int64_t>(image.index(x, y));
  p.position = image.cloud->points[p.index].cast<double>();
  return p;
}

// Nearest pixel with depth to (x, y) within `radius` (Euclidean), or nullopt.
std::optional<Eigen::Vector2i> nearestWithDepth(const CaptureImage& image, int x, int y, int radius) {
  std::optional<Eigen::Vector2i> best;
  int best_d2 = std::numeric_limits<int>::max();
  for (int dy = -radius; dy <= radius; ++dy)
    for (int dx = -radius; dx <= radius; ++dx) {
      const int d2 = dx * dx + dy * dy;
      if (d2 > radius * radius || d2 >= best_d2 || !image.hasDepth(x + dx, y + dy)) continue;
      best_d2 = d2;
      best = Eigen::Vector2i(x + dx, y + dy);
    }
  return best;
}

std::vector<Eigen::Vector2i> pixelsOnSegment(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const int steps = std::max(1, static_cast<int>(std::ceil((b - a).lpNorm<Eigen::Infinity>())));
  std::vector<Eigen::Vector2i> out;
  for (int s = 0; s <= steps; ++s) {
    const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(s) / steps);
    const Eigen::Vector2i q(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y())));
    if (out.empty() || out.back() != q) out.push_back(q);
  }
  return out;
}

LabelPoint estimatedAt(const CaptureImage& image, double x, double y, double z) {
  LabelPoint p;
  p.position = image.backProject(x, y, z);
  p.estimated = true;
  return p;
}
}  // namespace

std::optional<LabelPoint> pointAtPixel(const CaptureImage& image, double x, double y,
                                       const ImageDepthSettings& settings) {
  const int ix = static_cast<int>(std::lround(x)), iy = static_cast<int>(std::lround(y));
  if (!image.contains(ix, iy)) return std::nullopt;
  if (image.hasDepth(ix, iy)) return cloudPoint(image, ix, iy);
  const auto q = nearestWithDepth(image, ix, iy, settings.search_radius_px);
  if (!q) return std::nullopt;
  return estimatedAt(image, ix, iy, image.cloud->points[image.index(q->x(), q->y())].z());
}

std::optional<double> foregroundDepthAlong(const CaptureImage& image, const Eigen::Vector2d& a,
                                           const Eigen::Vector2d& b, const ImageDepthSettings& settings) {
  std::vector<double> depths;
  for (const Eigen::Vector2i& q : pixelsOnSegment(a, b))
    if (image.hasDepth(q.x(), q.y())) depths.push_back(image.cloud->points[image.index(q.x(), q.y())].z());
  if (depths.empty()) return std::nullopt;
  std::sort(depths.begin(), depths.end());
  const auto end = std::upper_bound(depths.begin(), depths.end(), depths.front() + settings.foreground_band_m);
  const std::size_t n = static_cast<std::size_t>(end - depths.begin());
  return depths[(n - 1) / 2];
}

std::optional<std::pair<LabelPoint, LabelPoint>> widthOnImage(const CaptureImage& image, const Eigen::Vector2d& a,
                                                              const Eigen::Vector2d& b,
                                                              const ImageDepthSettings& settings) {
  std::optional<double> z = foregroundDepthAlong(image, a, b, settings);
  if (!z) {  // no pixel on the line has depth: the nearest one around its middle
    const Eigen::Vector2d mid = (a + b) * 0.5;
    const auto q = nearestWithDepth(image, static_cast<int>(std::lround(mid.x())),
                                    static_cast<int>(std::lround(mid.y())), settings.search_radius_px);
    if (!q) return std::nullopt;
    z = image.cloud->points[image.index(q->x(), q->y())].z();
  }
  auto end = [&](const Eigen::Vector2d& p) {
    const int ix = static_cast<int>(std::lround(p.x())), iy = static_cast<int>(std::lround(p.y()));
    if (image.hasDepth(ix, iy) &&
        std::abs(image.cloud->points[image.index(ix, iy)].z() - *z) <= settings.foreground_band_m * 0.5)
      return cloudPoint(image, ix, iy);
    return estimatedAt(image, p.x(), p.y(), *z);
  };
  return std::make_pair(end(a), end(b));
}

std::optional<LabelPoint> pointOnLine(const CaptureImage& image, const Eigen::Vector2d& from, const Eigen::Vector2d& at,
                                      const ImageDepthSettings& settings) {
  const int ix = static_cast<int>(std::lround(at.x())), iy = static_cast<int>(std::lround(at.y()));
  if (!image.contains(ix, iy)) return std::nullopt;
  if (image.hasDepth(ix, iy)) return cloudPoint(image, ix, iy);
  // The nearest pixel with depth along the drawn line, walking back from `at`.
  std::vector<Eigen::Vector2i> line = pixelsOnSegment(at, from);
  for (const Eigen::Vector2i& q : line)
    if (image.hasDepth(q.x(), q.y()))
      return estimatedAt(image, ix, iy, image.cloud->points[image.index(q.x(), q.y())].z());
  return pointAtPixel(image, at.x(), at.y(), settings);
}

std::vector<std::uint32_t> pixelsInCircle(const CaptureImage& image, double x, double y, double radius) {
  std::vector<std::uint32_t> out;
  const int x0 = std::max(0, static_cast<int>(std::floor(x - radius)));
  const int x1 = std::min(image.width - 1, static_cast<int>(std::ceil(x + radius)));
  const int y0 = std::max(0, static_cast<int>(std::floor(y - radius)));
  const int y1 = std::min(image.height - 1, static_cast<int>(std::ceil(y + radius)));
  for (int py = y0; py <= y1; ++py)
    for (int px = x0; px <= x1; ++px)
      if ((px - x) * (px - x) + (py - y) * (py - y) <= radius * radius && image.hasDepth(px, py))
        out.push_back(static_cast<std::uint32_t>(image.index(px, py)));
  return out;
}

std::vector<std::uint32_t> pixelsInRectangle(const CaptureImage& image, double x0, double y0, double x1, double y1) {
  std::vector<std::uint32_t> out;
  const int lx = std::max(0, static_cast<int>(std::ceil(std::min(x0, x1))));
  const int hx = std::min(image.width - 1, static_cast<int>(std::floor(std::max(x0, x1))));
  const int ly = std::max(0, static_cast<int>(std::ceil(std::min(y0, y1))));
  const int hy = std::min(image.height - 1, static_cast<int>(std::floor(std::max(y0, y1))));
  for (int py = ly; py <= hy; ++py)
    for (int px = lx; px <= hx; ++px)
      if (image.hasDepth(px, py)) out.push_back(static_cast<std::uint32_t>(image.index(px, py)));
  return out;
}

// ------------------------------------------------------------------- layers

namespace {
const char* const kLayerNames[kImageLayerCount] = {"colour",     "depth", "organs", "svm", "clusters", "expanded",
                                                   "fruit-tops", "dag",   "path",   "cut", "labels",   "ground-truth"};
}

const char* imageLayerName(ImageLayer layer) { return kLayerNames[static_cast<int>(layer)]; }

std::optional<ImageLayer> imageLayerFromName(const std::string& name) {
  for (int i = 0; i < kImageLayerCount; ++i)
    if (name == kLayerNames[i]) return static_cast<ImageLayer>(i);
  if (name == "color") return ImageLayer::Color;
  if (name == "paths") return ImageLayer::KeptPath;
  if (name == "gt") return ImageLayer::GroundTruth;
  return std::nullopt;
}

bool isPixelLayer(ImageLayer layer) { return static_cast<int>(layer) <= static_cast<int>(ImageLayer::Expanded); }

ImageLayerSettings::ImageLayerSettings() {
  on.fill(false);
  opacity.fill(1.f);
  enabled(ImageLayer::Color) = true;
  enabled(ImageLayer::FruitTops) = true;
  enabled(ImageLayer::CuttingPoints) = true;
  enabled(ImageLayer::Labels) = true;
  enabled(ImageLayer::GroundTruth) = true;
  for (ImageLayer l : {ImageLayer::Organs, ImageLayer::SvmMask, ImageLayer::Clusters, ImageLayer::Expanded})
    alpha(l) = 0.5f;
}

DepthRange depthRangeOf(const CaptureImage& image) {
  std::vector<float> z;
  z.reserve(image.cloud->size());
  for (const auto& p : image.cloud->points)
    if (isFinitePoint(p)) z.push_back(p.z());
  DepthRange r;
  if (z.empty()) return r;
  auto quantile = [&](double q) {
    const std::size_t i = std::min(z.size() - 1, static_cast<std::size_t>(q * static_cast<double>(z.size() - 1)));
    std::nth_element(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(i), z.end());
    return static_cast<double>(z[i]);
  };
  r.near_m = quantile(kDepthLowQuantile);
  r.far_m = quantile(kDepthHighQuantile);
  if (!(r.far_m > r.near_m)) r.far_m = r.near_m + 1e-3;
  return r;
}

Color depthColor(double z, const DepthRange& range) {
  const double t = std::clamp((z - range.near_m) / (range.far_m - range.near_m), 0.0, 1.0);
  // A piecewise-linear rainbow: blue, cyan, green, yellow, red.
  static const float stops[5][3] = {
      {0.19f, 0.07f, 0.75f}, {0.1f, 0.7f, 0.95f}, {0.2f, 0.85f, 0.3f}, {0.98f, 0.85f, 0.15f}, {0.85f, 0.1f, 0.05f}};
  const double s = t * 4.0;
  const int i = std::min(3, static_cast<int>(s));
  const float f = static_cast<float>(s - i);
  return {stops[i][0] + (stops[i + 1][0] - stops[i][0]) * f, stops[i][1] + (stops[i + 1][1] - stops[i][1]) * f,
          stops[i][2] + (stops[i + 1][2] - stops[i][2]) * f};
}

ColorLevels colorLevelsOf(const CaptureImage& image) {
  ColorLevels levels;
  const std::vector<Rgb>& colors = image.cloud->colors;
  if (colors.empty()) return levels;
  for (int c = 0; c < 3; ++c) {
    std::array<std::size_t, 256> histogram{};
    for (const Rgb& rgb : colors) ++histogram[rgb[c]];
    const auto level = [&](double q) {
      const double rank = q * static_cast<double>(colors.size());
      double seen = 0;
      for (int v = 0; v < 256; ++v)
        if ((seen += static_cast<double>(histogram[v])) > rank) return static_cast<std::uint8_t>(v);
      return std::uint8_t{255};
    };
    levels.low[c] = level(kColorLowQuantile);
    levels.high[c] = std::max<std::uint8_t>(level(kColorHighQuantile), static_cast<std::uint8_t>(levels.low[c] + 1));
  }
  return levels;
}

RgbBuffer composeImage(const CaptureImage& image, const Trace* trace, const ImageLayerSettings& layers) {
  RgbBuffer out;
  out.width = image.width;
  out.height = image.height;
  const std::size_t n = static_cast<std::size_t>(image.width) * image.height;
  std::vector<float> acc(n * 3, 0.f);
  const Cloud& cloud = *image.cloud;
  auto blend = [&](std::size_t i, const Color& c, float a) {
    acc[i * 3] += (c.r - acc[i * 3]) * a;
    acc[i * 3 + 1] += (c.g - acc[i * 3 + 1]) * a;
    acc[i * 3 + 2] += (c.b - acc[i * 3 + 2]) * a;
  };
  if (layers.enabled(ImageLayer::Color)) {
    const float a = layers.alpha(ImageLayer::Color);
    const ColorLevels levels = layers.stretch_color ? colorLevelsOf(image) : ColorLevels{};
    auto stretched = [&](const Rgb& rgb, int c) {
      const float t = static_cast<float>(rgb[c] - levels.low[c]) / static_cast<float>(levels.high[c] - levels.low[c]);
      return std::clamp(t, 0.f, 1.f);
    };
    for (std::size_t i = 0; i < n; ++i) {
      const Rgb& rgb = cloud.colors[i];
      blend(i, Color{stretched(rgb, 0), stretched(rgb, 1), stretched(rgb, 2)}, a);
    }
  }
  if (layers.enabled(ImageLayer::Depth)) {
    const float a = layers.alpha(ImageLayer::Depth);
    const DepthRange range = depthRangeOf(image);
    for (std::size_t i = 0; i < n; ++i)
      if (isFinitePoint(cloud.points[i])) blend(i, depthColor(cloud.points[i].z(), range), a);
  }
  if (layers.enabled(ImageLayer::Organs) && !image.organ_labels.empty()) {
    const float a = layers.alpha(ImageLayer::Organs);
    for (std::size_t i = 0; i < n; ++i)
      if (image.organ_labels[i] > 0) blend(i, organColor(image.organ_labels[i]), a);
  }
  if (trace) {
    const bool svm = layers.enabled(ImageLayer::SvmMask), clusters = layers.enabled(ImageLayer::Clusters);
    if ((svm || clusters) && !trace->sparse.empty()) {
      for (std::size_t i = 0; i < n; ++i) {
        if (!isFinitePoint(cloud.points[i])) continue;
        const int v = trace->sparse.findPoint(cloud.points[i]);
        if (v < 0) continue;
        if (svm && v < static_cast<int>(trace->sparse_is_tomato.size()) && trace->sparse_is_tomato[v])
          blend(i, palette::tomato(), layers.alpha(ImageLayer::SvmMask));
        if (clusters && v < static_cast<int>(trace->sparse_cluster.size()) && trace->sparse_cluster[v] >= 0)
          blend(i, palette::cluster(trace->sparse_cluster[v]), layers.alpha(ImageLayer::Clusters));
      }
    }
    if (layers.enabled(ImageLayer::Expanded) && !trace->dense.empty()) {
      std::vector<int> owner(static_cast<std::size_t>(trace->dense.size()), -1);
      for (int t = 0; t < static_cast<int>(trace->targets.size()); ++t)
        for (int v : trace->targets[t].expanded_voxels)
          if (v >= 0 && v < trace->dense.size() && owner[v] < 0) owner[v] = t;
      for (std::size_t i = 0; i < n; ++i) {
        if (!isFinitePoint(cloud.points[i])) continue;
        const int v = trace->dense.findPoint(cloud.points[i]);
        if (v >= 0 && owner[v] >= 0)
          blend(i, palette::grown(palette::cluster(trace->targets[owner[v]].cluster)),
                layers.alpha(ImageLayer::Expanded));
      }
    }
  }
  out.pixels.resize(n * 3);
  for (std::size_t i = 0; i < n * 3; ++i)
    out.pixels[i] = static_cast<std::uint8_t>(std::lround(std::clamp(acc[i], 0.f, 1.f) * 255.f));
  return out;
}

// ------------------------------------------------------------------- markers

ImageOverlay buildImageOverlay(const CaptureImage& image, const Trace* trace, const CaptureLabels* labels,
                               const GroundTruth* ground_truth, const ImageLayerSettings& layers) {
  ImageOverlay out;
  auto marker = [&](ImageLayer layer, const Eigen::Vector3d& p, const Color& c, float r) -> ImageMarker* {
    const auto px = image.project(p);
    if (!px) return nullptr;
    ImageMarker m;
    m.layer = layer;
    m.pixel = *px;
    m.color = c;
    m.radius_px = r;
    out.markers.push_back(std::move(m));
    return &out.markers.back();
  };
  if (trace) {
    for (int t = 0; t < static_cast<int>(trace->targets.size()); ++t) {
      const TargetTrace& target = trace->targets[t];
      const std::string id = "T" + std::to_string(t);
      const int d = target.chosen_direction;
      if (layers.enabled(ImageLayer::DagNodes) || layers.enabled(ImageLayer::KeptPath)) {
        // The chosen direction, else the first one searched.
        const int shown = d >= 0 ? d : (target.directions.empty() ? -1 : 0);
        if (shown >= 0) {
          const DirectionTrace& dir = target.directions[shown];
          if (layers.enabled(ImageLayer::DagNodes))
            for (int k = 0; k < static_cast<int>(dir.graph.nodes.size()); ++k) {
              const int role = k < static_cast<int>(dir.node_roles.size()) ? static_cast<int>(dir.node_roles[k]) : 0;
              if (ImageMarker* m = marker(ImageLayer::DagNodes, dir.graph.nodes[k].center.cast<double>(),
                                          palette::role(role), kNodeRadiusPx)) {
                m->pick = {PickKind::Node, k, t, shown};
                char tip[160];
                std::snprintf(tip, sizeof tip, "%s node %d: w %.1f mm, d %.1f mm, D %.2f", id.c_str(), k,
                              dir.graph.nodes[k].width * 1e3, dir.graph.nodes[k].distance * 1e3,
                              dir.graph.nodes[k].mahalanobis);
                m->tooltip = tip;
              }
            }
          const PathChoice& choice = dir.choice;
          if (layers.enabled(ImageLayer::KeptPath) && choice.path >= 0 &&
              choice.path < static_cast<int>(dir.paths.paths.size())) {
            ImagePolyline line;
            line.layer = ImageLayer::KeptPath;
            line.color = palette::keptPath();
            for (int node : dir.paths.paths[choice.path])
              if (const auto px = image.project(dir.graph.nodes[node].center.cast<double>()))
                line.pixels.push_back(*px);
            if (line.pixels.size() >= 2) out.lines.push_back(std::move(line));
          }
        }
      }
      if (layers.enabled(ImageLayer::FruitTops))
        if (ImageMarker* m =
                marker(ImageLayer::FruitTops, target.fruit_top.cast<double>(), rgb8(255, 150, 40), kFruitTopRadiusPx)) {
          m->dimmed = !target.accepted;
          if (m->dimmed) m->color = dim(m->color);
          m->pick = {PickKind::CuttingPoint, t, t, d};
          m->text = target.accepted ? "" : id;
          m->tooltip = id + (target.accepted ? ": fruit top (accepted)" : ": rejected: " + target.reason);
        }
      if (layers.enabled(ImageLayer::CuttingPoints) && target.accepted)
        if (ImageMarker* m = marker(ImageLayer::CuttingPoints, target.cutting_point.cast<double>(),
                                    palette::cutMarker(), kCutRadiusPx)) {
          m->bold = true;
          m->text = id;
          m->pick = {PickKind::CuttingPoint, t, t, d};
          char tip[160];
          std::snprintf(tip, sizeof tip, "%s cutting point: D %.2f, w %.1f mm, d %.1f mm", id.c_str(),
                        target.mahalanobis, target.width * 1e3, target.distance * 1e3);
          m->tooltip = tip;
        }
    }
  }
  if (labels && layers.enabled(ImageLayer::Labels)) {
    const Color top = rgb8(255, 150, 40), line_c = rgb8(255, 235, 60), width_c = rgb8(60, 220, 255),
                cut = rgb8(255, 60, 200);
    for (int t = 0; t < static_cast<int>(labels->targets.size()); ++t) {
      const LabelledTarget& l = labels->targets[t];
      const std::string id = "L" + std::to_string(t);
      if (l.centerline.size() >= 2) {
        ImagePolyline line;
        line.layer = ImageLayer::Labels;
        line.color = line_c;
        for (const auto& p : l.centerline)
          if (const auto px = image.project(p.position)) line.pixels.push_back(*px);
        char text[64];
        std::snprintf(text, sizeof text, "%s %.1f mm", id.c_str(), l.length() * 1e3);
        line.text = text;
        out.lines.push_back(std::move(line));
      }
      for (const auto& w : l.widths) {
        ImagePolyline line;
        line.layer = ImageLayer::Labels;
        line.color = width_c;
        line.width_px = 1.5f;
        for (const LabelPoint* p : {&w.a, &w.b})
          if (const auto px = image.project(p->position)) line.pixels.push_back(*px);
        char text[32];
        std::snprintf(text, sizeof text, "%.1f mm", w.width() * 1e3);
        line.text = text;
        out.lines.push_back(std::move(line));
      }
      if (l.fruit_top)
        if (ImageMarker* m = marker(ImageLayer::Labels, l.fruit_top->position, top, kLabelRadiusPx)) {
          m->text = l.peduncle_visible ? id : id + " (peduncle not visible)";
          m->tooltip = id + " fruit top" + (l.fruit_top->estimated ? " (depth estimated)" : "");
        }
      if (l.cutting_point)
        if (ImageMarker* m = marker(ImageLayer::Labels, l.cutting_point->position, cut, kLabelRadiusPx)) {
          m->cross = true;
          m->tooltip = id + " labelled cutting point" + (l.cutting_point->estimated ? " (depth estimated)" : "");
        }
    }
  }
  if (ground_truth && layers.enabled(ImageLayer::GroundTruth)) {
    for (const GroundTruthTarget& g : ground_truth->targets) {
      ImagePolyline line;
      line.layer = ImageLayer::GroundTruth;
      line.color = palette::groundTruth();
      line.width_px = 1.5f;
      for (const auto& p : g.peduncle_centerline)
        if (const auto px = image.project(p)) line.pixels.push_back(*px);
      if (line.pixels.size() >= 2) out.lines.push_back(std::move(line));
      if (ImageMarker* m = marker(ImageLayer::GroundTruth, g.cutting_point, palette::groundTruth(), kCutRadiusPx)) {
        m->cross = true;
        m->text = "GT" + std::to_string(g.id);
        m->tooltip = "ground truth " + std::to_string(g.id) + " (" + g.bin + ")";
        m->pick = {PickKind::GroundTruth, g.id, -1, -1};
      }
    }
  }
  return out;
}

int markerAt(const ImageOverlay& overlay, double x, double y, double tolerance_px) {
  int best = -1;
  double best_d = tolerance_px;
  for (int i = 0; i < static_cast<int>(overlay.markers.size()); ++i) {
    const ImageMarker& m = overlay.markers[i];
    const double d = (m.pixel - Eigen::Vector2d(x, y)).norm();
    // Equal distance: the later (drawn on top) wins, so a cut beats its node.
    if (d <= best_d) {
      best_d = d;
      best = i;
    }
  }
  return best;
}

PickId pickOnImage(const CaptureImage& image, const ImageOverlay& overlay, double x, double y, double tolerance_px) {
  const int m = markerAt(overlay, x, y, tolerance_px);
  if (m >= 0 && overlay.markers[m].pick.valid()) return overlay.markers[m].pick;
  const int ix = static_cast<int>(std::lround(x)), iy = static_cast<int>(std::lround(y));
  if (!image.hasDepth(ix, iy)) return {};
  PickId id;
  id.kind = PickKind::Point;
  id.index = static_cast<int>(image.index(ix, iy));
  return id;
}

std::optional<PixelInfo> pixelInfo(const CaptureImage& image, double x, double y) {
  const int ix = static_cast<int>(std::lround(x)), iy = static_cast<int>(std::lround(y));
  if (!image.contains(ix, iy)) return std::nullopt;
  PixelInfo info;
  info.x = ix;
  info.y = iy;
  const std::size_t i = image.index(ix, iy);
  info.color = image.cloud->colors[i];
  if (image.hasDepth(ix, iy)) {
    info.point = image.cloud->points[i].cast<double>();
    info.depth_m = info.point->z();
  }
  if (!image.organ_labels.empty()) info.organ = image.organ_labels[i];
  return info;
}

}  // namespace cutpoint::scene
