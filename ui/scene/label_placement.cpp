#include "cutpoint/scene/label_placement.h"

#include <algorithm>
#include <cmath>

namespace cutpoint::scene {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDiagonal = 0.7071067811865476;
constexpr double kLegendFontPx = 13, kLegendRow = 1.45, kLegendSwatch = 0.9, kLegendPad = 6, kLegendInset = 8;
constexpr double kCaptionFontPx = 18, kCaptionInset = 0.008;  // as the backends' caption

bool inside(const LabelBox& b, int width, int height, double margin) {
  return b.x >= margin && b.y >= margin && b.x + b.w <= width - margin && b.y + b.h <= height - margin;
}

bool coversCircle(const LabelBox& b, const Eigen::Vector2d& c, double r) {
  const double dx = std::max({b.x - c.x(), 0.0, c.x() - (b.x + b.w)});
  const double dy = std::max({b.y - c.y(), 0.0, c.y() - (b.y + b.h)});
  return dx * dx + dy * dy < r * r;
}

double distanceToBox(const LabelBox& b, const Eigen::Vector2d& p) {
  const double dx = std::max({b.x - p.x(), 0.0, p.x() - (b.x + b.w)});
  const double dy = std::max({b.y - p.y(), 0.0, p.y() - (b.y + b.h)});
  return std::sqrt(dx * dx + dy * dy);
}

LabelBox centered(const Eigen::Vector2d& c, const Eigen::Vector2d& size) {
  return {c.x() - size.x() * 0.5, c.y() - size.y() * 0.5, size.x(), size.y()};
}

// Candidate spots for a box of `size` at anchor `a`, best first.
std::vector<LabelBox> candidates(const Eigen::Vector2d& a, const Eigen::Vector2d& size, int width, int height,
                                 const LabelPlacementOptions& o) {
  std::vector<LabelBox> out;
  const double k = o.keep_out, w = size.x(), h = size.y();
  // Next to the anchor: right, left, above, below, then the diagonals.
  out.push_back({a.x() + k, a.y() - h * 0.5, w, h});
  out.push_back({a.x() - k - w, a.y() - h * 0.5, w, h});
  out.push_back({a.x() - w * 0.5, a.y() - k - h, w, h});
  out.push_back({a.x() - w * 0.5, a.y() + k, w, h});
  out.push_back({a.x() + k * kDiagonal, a.y() - k * kDiagonal - h, w, h});
  out.push_back({a.x() - k * kDiagonal - w, a.y() - k * kDiagonal - h, w, h});
  out.push_back({a.x() + k * kDiagonal, a.y() + k * kDiagonal, w, h});
  out.push_back({a.x() - k * kDiagonal - w, a.y() + k * kDiagonal, w, h});
  // Rings further out, reached by a leader line; up to the image's diagonal.
  const double reach = std::hypot(width, height);
  const int dirs = std::max(4, o.ring_directions);
  for (double r = o.ring_step; r <= reach; r += std::max(1.0, o.ring_step))
    for (int j = 0; j < dirs; ++j) {
      const double angle = 2.0 * kPi * j / dirs;
      const Eigen::Vector2d d(std::cos(angle), -std::sin(angle));
      const double half = 0.5 * (std::abs(d.x()) * w + std::abs(d.y()) * h);
      out.push_back(centered(a + d * (k + r + half), size));
    }
  return out;
}
}  // namespace

Eigen::Vector2d labelSize(const std::string& text, double font_px, const LabelPlacementOptions& o) {
  // UTF-8 continuation bytes do not start a character.
  std::size_t chars = 0;
  for (unsigned char c : text) chars += (c & 0xC0) != 0x80;
  return {static_cast<double>(chars) * font_px * o.char_width + 2 * o.padding, font_px * o.line_height + 2 * o.padding};
}

std::vector<PlacedLabel> placeLabels(const std::vector<Eigen::Vector2d>& anchors,
                                     const std::vector<Eigen::Vector2d>& sizes, int width, int height,
                                     const LabelPlacementOptions& options) {
  return placeLabelsAvoiding(anchors, sizes, {}, width, height, options);
}

std::vector<PlacedLabel> placeLabelsAvoiding(const std::vector<Eigen::Vector2d>& anchors,
                                             const std::vector<Eigen::Vector2d>& sizes,
                                             const std::vector<LabelBox>& obstacles, int width, int height,
                                             const LabelPlacementOptions& options) {
  std::vector<PlacedLabel> out(anchors.size());
  std::vector<LabelBox> taken = obstacles;
  for (std::size_t i = 0; i < anchors.size() && i < sizes.size(); ++i) {
    const Eigen::Vector2d& a = anchors[i];
    out[i].anchor = a;
    if (!a.allFinite() || a.x() < 0 || a.y() < 0 || a.x() > width || a.y() > height) continue;
    for (const LabelBox& b : candidates(a, sizes[i], width, height, options)) {
      if (!inside(b, width, height, options.margin)) continue;
      if (std::any_of(taken.begin(), taken.end(), [&](const LabelBox& t) { return t.intersects(b); })) continue;
      bool covers = false;
      for (std::size_t j = 0; j < anchors.size() && !covers; ++j)
        covers = anchors[j].allFinite() && coversCircle(b, anchors[j], options.keep_out);
      if (covers) continue;
      out[i].shown = true;
      out[i].box = b;
      out[i].leader = distanceToBox(b, a) > options.leader_distance;
      taken.push_back(b);
      break;
    }
  }
  return out;
}

LegendLayout layoutLegend(const Scene& scene, int width, int height, const LabelPlacementOptions& o) {
  LegendLayout l;
  l.font_px = kLegendFontPx;
  if (scene.legend.empty()) return l;
  const double row = kLegendFontPx * kLegendRow, swatch = kLegendFontPx * kLegendSwatch;
  double text_w = 0;
  for (const LegendEntry& e : scene.legend) text_w = std::max(text_w, labelSize(e.label, kLegendFontPx, o).x());
  l.box.w = kLegendPad * 2 + swatch + kLegendPad + text_w;
  l.box.h = kLegendPad * 2 + row * static_cast<double>(scene.legend.size());
  l.box.x = kLegendInset;
  l.box.y = std::max(0.0, height - kLegendInset - l.box.h);
  l.box.w = std::min(l.box.w, std::max(0.0, width - 2 * kLegendInset));
  for (std::size_t i = 0; i < scene.legend.size(); ++i) {
    const double y = l.box.y + kLegendPad + row * static_cast<double>(i);
    l.swatches.push_back({l.box.x + kLegendPad, y + (row - swatch) * 0.5, swatch, swatch});
    l.texts.push_back({l.box.x + kLegendPad * 2 + swatch, y, text_w, row});
  }
  return l;
}

std::vector<StructureLabels> placeSceneLabels(const Scene& scene, const Camera& camera, int width, int height,
                                              const LabelPlacementOptions& options) {
  std::vector<StructureLabels> out;
  std::vector<Eigen::Vector2d> anchors, sizes;
  std::vector<std::pair<std::size_t, std::size_t>> owner;  // (entry in out, label)
  for (const Structure& s : scene.structures) {
    if (s.kind != StructureKind::Text || !s.place_labels) continue;
    StructureLabels entry;
    entry.structure = s.name;
    const int n = std::min<int>(s.elementCount(), static_cast<int>(s.texts.size()));
    entry.labels.resize(n);
    for (int e = 0; e < n; ++e) {
      const auto p = s.visible ? projectToPixel(camera, s.positions[e].cast<double>(), width, height) : std::nullopt;
      anchors.push_back(p ? p->pixel : Eigen::Vector2d::Constant(std::nan("")));
      sizes.push_back(labelSize(s.texts[e], s.size, options));
      owner.emplace_back(out.size(), e);
    }
    out.push_back(std::move(entry));
  }
  if (anchors.empty()) return out;
  std::vector<LabelBox> obstacles;
  const LegendLayout legend = layoutLegend(scene, width, height, options);
  if (!scene.legend.empty()) obstacles.push_back(legend.box);
  // Outlines drawn on top (the cut ring, the scissors' plane rim) stay visible.
  for (const Structure& s : scene.structures) {
    if (s.kind != StructureKind::Lines || !s.on_top || !s.visible) continue;
    for (const auto& line : s.polylines) {
      Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e300), hi = -lo;
      for (int i : line) {
        if (i < 0 || i >= static_cast<int>(s.positions.size())) continue;
        const auto p = projectToPixel(camera, s.positions[i].cast<double>(), width, height);
        if (!p) continue;
        lo = lo.cwiseMin(p->pixel);
        hi = hi.cwiseMax(p->pixel);
      }
      if ((lo.array() <= hi.array()).all()) {
        const double pad = s.size * 0.5;
        obstacles.push_back({lo.x() - pad, lo.y() - pad, hi.x() - lo.x() + 2 * pad, hi.y() - lo.y() + 2 * pad});
      }
    }
  }
  if (!scene.caption.empty()) {
    const Eigen::Vector2d c = labelSize(scene.caption, kCaptionFontPx, options);
    obstacles.push_back({kCaptionInset * width, kCaptionInset * width, c.x(), c.y()});
  }
  const std::vector<PlacedLabel> placed = placeLabelsAvoiding(anchors, sizes, obstacles, width, height, options);
  for (std::size_t i = 0; i < placed.size(); ++i) out[owner[i].first].labels[owner[i].second] = placed[i];
  return out;
}

}  // namespace cutpoint::scene
