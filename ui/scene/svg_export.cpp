#include "cutpoint/scene/svg_export.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>

#include "cutpoint/scene/label_placement.h"
#include "cutpoint/scene/scene_builder.h"
#include "cutpoint/scene/shapes.h"

namespace cutpoint::scene {

namespace {
constexpr double kMarkerRing = 2.0;  // pixels of contrasting ring, as the raster marker
constexpr double kHalo = 3.0;        // pixels of background-coloured outline around free text
constexpr double kBackingOpacity = 0.85, kFrameOpacity = 0.6;
constexpr double kLegendFontPx = 13, kLegendLineWidth = 3;

struct Item {
  double depth;  // painted far to near
  std::string svg;
};

std::string hex(const Color& c, double shade = 1.0) {
  const auto b = [&](float v) { return std::clamp(static_cast<int>(std::lround(v * shade * 255)), 0, 255); };
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", b(c.r), b(c.g), b(c.b));
  return buf;
}

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else if (c == '"')
      out += "&quot;";
    else
      out += c;
  }
  return out;
}

std::string opacityAttr(float opacity) {
  if (opacity >= 1.f) return "";
  char buf[48];
  std::snprintf(buf, sizeof buf, " fill-opacity=\"%.3f\" stroke-opacity=\"%.3f\"", opacity, opacity);
  return buf;
}

class Painter {
 public:
  Painter(const Scene& scene, const Camera& camera, int w, int h, const SvgOptions& o)
      : scene_(scene), cam_(camera), w_(w), h_(h), o_(o) {
    cameraFrame(camera, nullptr, nullptr, &forward_);
  }

  std::optional<Projection> project(const Eigen::Vector3f& p) const {
    return projectToPixel(cam_, p.cast<double>(), w_, h_);
  }
  // Elements wholly outside the picture are left out of the file.
  bool inside(const Eigen::Vector2d& px, double margin) const {
    return px.x() >= -margin && px.y() >= -margin && px.x() <= w_ + margin && px.y() <= h_ + margin;
  }
  bool boxOutside(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) const {
    return hi.x() < 0 || hi.y() < 0 || lo.x() > w_ || lo.y() > h_;
  }
  Eigen::Vector3d toEye(const Eigen::Vector3f& at) const {
    if (cam_.parallel) return -forward_;
    return cam_.position - at.cast<double>();
  }
  // Headlight: light along the view ray, as VTK's default light kit-less renderer.
  double shade(const Eigen::Vector3f& normal, const Eigen::Vector3f& at) const {
    if (!scene_.lighting) return 1.0;
    const Eigen::Vector3d to_eye = toEye(at);
    if (to_eye.norm() < 1e-12) return 1.0;
    const double lambert = std::abs(normal.cast<double>().normalized().dot(to_eye.normalized()));
    return o_.ambient + (1.0 - o_.ambient) * lambert;
  }
  bool facesCamera(const Eigen::Vector3f& normal, const Eigen::Vector3f& at) const {
    return normal.cast<double>().dot(toEye(at)) > 0;
  }

  void polygon(const std::vector<Eigen::Vector3f>& corners, const Color& c, double shade, float opacity) {
    std::ostringstream ss;
    ss << "<polygon points=\"";
    double depth = 0;
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e300), hi = -lo;
    for (const auto& p : corners) {
      const auto pr = project(p);
      if (!pr) return;
      ss << pr->pixel.x() << "," << pr->pixel.y() << " ";
      depth = std::max(depth, pr->depth);
      lo = lo.cwiseMin(pr->pixel);
      hi = hi.cwiseMax(pr->pixel);
    }
    if (boxOutside(lo, hi)) return;
    ss << "\" fill=\"" << hex(c, shade) << "\"" << opacityAttr(opacity) << "/>";
    items_.push_back({depth, ss.str()});
  }

  void structure(const Structure& s) {
    if (!s.visible || s.opacity <= 0.f) return;
    const int n = s.elementCount();
    std::ostringstream ss;
    switch (s.kind) {
      case StructureKind::Points:
        for (int e = 0; e < n; ++e) {
          const auto pr = project(s.positions[e]);
          if (!pr || !inside(pr->pixel, s.size)) continue;
          ss.str("");
          ss << "<rect x=\"" << pr->pixel.x() - s.size / 2 << "\" y=\"" << pr->pixel.y() - s.size / 2 << "\" width=\""
             << s.size << "\" height=\"" << s.size << "\" fill=\"" << hex(s.colorOf(e)) << "\""
             << opacityAttr(s.opacity) << "/>";
          items_.push_back({pr->depth, ss.str()});
        }
        break;
      case StructureKind::Cubes:
        for (int e = 0; e < n; ++e) {
          const float size = s.sizeOf(e);
          for (const auto& face : shapes::cubeFaces()) {
            const Eigen::Vector3f center = s.positions[e] + face.normal * (size * 0.5f);
            if (s.opacity >= 1.f && !facesCamera(face.normal, center)) continue;
            std::vector<Eigen::Vector3f> corners;
            for (int k : face.corners) corners.push_back(s.positions[e] + shapes::cubeCorner(k) * size);
            polygon(corners, s.colorOf(e), shade(face.normal, center), s.opacity);
          }
        }
        break;
      case StructureKind::Discs:
        for (int e = 0; e < n && e < static_cast<int>(s.normals.size()); ++e)
          polygon(shapes::discVertices(s.positions[e], s.normals[e], s.sizeOf(e), s.disc_sides), s.colorOf(e),
                  shade(s.normals[e], s.positions[e]), s.opacity);
        break;
      case StructureKind::Spheres:
        for (int e = 0; e < n; ++e) {
          const auto pr = project(s.positions[e]);
          if (!pr) continue;
          // Projected radius: the screen size of the diameter at that depth.
          Eigen::Vector3d right;
          cameraFrame(cam_, &right, nullptr, nullptr);
          const auto edge = projectToPixel(cam_, s.positions[e].cast<double>() + right * (s.sizeOf(e) * 0.5), w_, h_);
          const double r = edge ? (edge->pixel - pr->pixel).norm() : 1.0;
          if (!inside(pr->pixel, r)) continue;
          ss.str("");
          ss << "<circle cx=\"" << pr->pixel.x() << "\" cy=\"" << pr->pixel.y() << "\" r=\"" << r << "\" fill=\""
             << hex(s.colorOf(e)) << "\"" << opacityAttr(s.opacity) << "/>";
          items_.push_back({pr->depth, ss.str()});
        }
        break;
      case StructureKind::Lines:
        for (int e = 0; e < n; ++e) {
          const auto& line = s.polylines[e];
          for (std::size_t k = 0; k + 1 < line.size(); ++k) {
            const auto a = project(s.positions[line[k]]), b = project(s.positions[line[k + 1]]);
            if (!a || !b || boxOutside(a->pixel.cwiseMin(b->pixel), a->pixel.cwiseMax(b->pixel))) continue;
            ss.str("");
            ss << "<line x1=\"" << a->pixel.x() << "\" y1=\"" << a->pixel.y() << "\" x2=\"" << b->pixel.x()
               << "\" y2=\"" << b->pixel.y() << "\" stroke=\"" << hex(s.colorOf(e)) << "\" stroke-width=\"" << s.size
               << "\" stroke-linecap=\"round\"" << opacityAttr(s.opacity) << "/>";
            if (s.on_top)
              overlay_.push_back(ss.str());
            else
              items_.push_back({(a->depth + b->depth) * 0.5, ss.str()});
          }
        }
        break;
      case StructureKind::Markers:
        for (int e = 0; e < n; ++e) {
          const auto pr = project(s.positions[e]);
          if (!pr) continue;
          ss.str("");
          const Color ring{1.f - scene_.background.r, 1.f - scene_.background.g, 1.f - scene_.background.b};
          ss << "<circle cx=\"" << pr->pixel.x() << "\" cy=\"" << pr->pixel.y() << "\" r=\"" << s.size / 2
             << "\" fill=\"" << hex(s.colorOf(e)) << "\" stroke=\"" << hex(ring) << "\" stroke-width=\"" << kMarkerRing
             << "\"" << opacityAttr(s.opacity) << "/>";
          overlay_.push_back(ss.str());
        }
        break;
      case StructureKind::Text:
        if (s.place_labels) break;  // placed together in finish()
        for (int e = 0; e < n && e < static_cast<int>(s.texts.size()); ++e) {
          const auto pr = project(s.positions[e]);
          if (!pr) continue;
          ss.str("");
          ss << "<text x=\"" << pr->pixel.x() << "\" y=\"" << pr->pixel.y() << "\" font-size=\"" << s.size
             << "\" xml:space=\"preserve\" fill=\"" << hex(s.colorOf(e)) << "\"" << halo() << ">" << escape(s.texts[e])
             << "</text>";
          overlay_.push_back(ss.str());
        }
        break;
    }
  }

  // Text outlined in the background colour, so it reads over the cloud.
  std::string halo() const {
    return " stroke=\"" + hex(scene_.background) + "\" stroke-width=\"" + std::to_string(kHalo) +
           "\" stroke-linejoin=\"round\" paint-order=\"stroke\"";
  }

  std::string rect(const LabelBox& b, const Color& fill, double fill_opacity, const Color* frame) const {
    std::ostringstream ss;
    ss << "<rect x=\"" << b.x << "\" y=\"" << b.y << "\" width=\"" << b.w << "\" height=\"" << b.h << "\" fill=\""
       << hex(fill) << "\" fill-opacity=\"" << fill_opacity << "\"";
    if (frame) ss << " stroke=\"" << hex(*frame) << "\" stroke-opacity=\"" << kFrameOpacity << "\" stroke-width=\"1\"";
    ss << "/>";
    return ss.str();
  }

  void placedLabels(std::ostringstream& out) const {
    const Color ink = palette::contrast(scene_.background);
    for (const StructureLabels& group : placeSceneLabels(scene_, cam_, w_, h_)) {
      const Structure* s = scene_.find(group.structure);
      if (!s) continue;
      for (std::size_t i = 0; i < group.labels.size(); ++i) {
        const PlacedLabel& l = group.labels[i];
        if (!l.shown) continue;
        if (l.leader) {
          const Eigen::Vector2d q(std::clamp(l.anchor.x(), l.box.x, l.box.x + l.box.w),
                                  std::clamp(l.anchor.y(), l.box.y, l.box.y + l.box.h));
          out << "<line x1=\"" << l.anchor.x() << "\" y1=\"" << l.anchor.y() << "\" x2=\"" << q.x() << "\" y2=\""
              << q.y() << "\" stroke=\"" << hex(ink) << "\" stroke-width=\"1.5\"/>\n";
        }
        out << rect(l.box, scene_.background, kBackingOpacity, &ink) << "\n";
        const Eigen::Vector2d c = l.box.center();
        out << "<text x=\"" << c.x() << "\" y=\"" << c.y() << "\" font-size=\"" << s->size
            << "\" text-anchor=\"middle\" dominant-baseline=\"central\" xml:space=\"preserve\" fill=\""
            << hex(s->colorOf(static_cast<int>(i))) << "\">" << escape(s->texts[i]) << "</text>\n";
      }
    }
  }

  void legend(std::ostringstream& out) const {
    if (scene_.legend.empty()) return;
    const Color ink = palette::contrast(scene_.background);
    const LegendLayout l = layoutLegend(scene_, w_, h_);
    out << rect(l.box, scene_.background, kBackingOpacity, &ink) << "\n";
    for (std::size_t i = 0; i < scene_.legend.size() && i < l.swatches.size(); ++i) {
      const LegendEntry& e = scene_.legend[i];
      const LabelBox& r = l.swatches[i];
      const Eigen::Vector2d c = r.center();
      switch (e.swatch) {
        case LegendSwatch::Box:
          out << rect(r, e.color, 1.0, &ink) << "\n";
          break;
        case LegendSwatch::Dot:
          out << "<circle cx=\"" << c.x() << "\" cy=\"" << c.y() << "\" r=\"" << r.w * 0.5 << "\" fill=\""
              << hex(e.color) << "\"/>\n";
          break;
        case LegendSwatch::Ring:
          out << "<circle cx=\"" << c.x() << "\" cy=\"" << c.y() << "\" r=\"" << r.w * 0.4
              << "\" fill=\"none\" stroke=\"" << hex(e.color) << "\" stroke-width=\"" << kLegendLineWidth << "\"/>\n";
          break;
        case LegendSwatch::Line:
          out << "<line x1=\"" << r.x << "\" y1=\"" << c.y() << "\" x2=\"" << r.x + r.w << "\" y2=\"" << c.y()
              << "\" stroke=\"" << hex(e.color) << "\" stroke-width=\"" << kLegendLineWidth << "\"/>\n";
          break;
      }
      out << "<text x=\"" << l.texts[i].x << "\" y=\"" << l.texts[i].center().y() << "\" font-size=\"" << kLegendFontPx
          << "\" dominant-baseline=\"central\" fill=\"" << hex(ink) << "\">" << escape(e.label) << "</text>\n";
    }
  }

  std::string finish() {
    std::stable_sort(items_.begin(), items_.end(), [](const Item& a, const Item& b) { return a.depth > b.depth; });
    std::ostringstream out;
    out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
        << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << w_ << "\" height=\"" << h_ << "\" viewBox=\"0 0 "
        << w_ << " " << h_ << "\" font-family=\"" << escape(o_.font_family) << "\">\n"
        << "<rect width=\"100%\" height=\"100%\" fill=\"" << hex(scene_.background) << "\"/>\n";
    for (const Item& i : items_) out << i.svg << "\n";
    for (const std::string& s : overlay_) out << s << "\n";
    placedLabels(out);
    legend(out);
    if (!scene_.caption.empty())
      out << "<text x=\"" << 0.008 * w_ << "\" y=\"" << 0.008 * w_ + o_.caption_font_px << "\" font-size=\""
          << o_.caption_font_px << "\" fill=\"" << hex(palette::contrast(scene_.background)) << "\"" << halo() << ">"
          << escape(scene_.caption) << "</text>\n";
    out << "</svg>\n";
    return out.str();
  }

 private:
  const Scene& scene_;
  const Camera& cam_;
  int w_, h_;
  SvgOptions o_;
  Eigen::Vector3d forward_;
  std::vector<Item> items_;
  std::vector<std::string> overlay_;
};
}  // namespace

std::string sceneToSvg(const Scene& scene, const Camera& camera, int width, int height, const SvgOptions& options) {
  Painter painter(scene, camera, width, height, options);
  for (const Structure& s : scene.structures) painter.structure(s);
  return painter.finish();
}

}  // namespace cutpoint::scene
