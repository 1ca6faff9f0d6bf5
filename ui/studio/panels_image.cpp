// The Image panel: the capture's colour image (RGB-D pairs, organized
// clouds) with its layers, zoom and pan, the pixel read-out, selection
// linked with the 3D view, and the label tools on the image (their state is
// the LabelSession's). What is drawn comes from ui/scene's image overlay
// model; this file only draws it.
#include <GLFW/glfw3.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "cutpoint/studio/inspect.h"
#include "cutpoint/studio/panel_util.h"

namespace cutpoint::studio {
namespace fs = std::filesystem;
using scene::ImageLayer;
using scene::PickId;
using scene::PickKind;

namespace {
constexpr float kImageClickSlopPx = 4.f;  // a press that moves less than this is a click
constexpr float kLegendSwatch = 12.f, kScaleBarW = 150.f, kScaleBarH = 10.f;
constexpr int kScaleBarSteps = 30;
const ImU32 kSelectionRing = IM_COL32(255, 255, 255, 255);
const ImU32 kSelectionInner = IM_COL32(0, 230, 255, 255);
const ImU32 kWidthPreview = IM_COL32(60, 220, 255, 255);

std::string mm(double metres) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f mm", metres * 1e3);
  return buf;
}
ImVec2 vec(const Eigen::Vector2d& p) { return ImVec2(static_cast<float>(p.x()), static_cast<float>(p.y())); }

// Pixel layers are in the texture; lines and markers are drawn here so
// they stay crisp at any zoom.
void drawOverlayShapes(ImDrawList* draw, const ImageViewport& vp, const scene::ImageOverlay& overlay) {
  const float zoom_grow = static_cast<float>(std::clamp(vp.zoom, 1.0, 3.0));
  for (const scene::ImagePolyline& line : overlay.lines) {
    std::vector<ImVec2> pts;
    for (const auto& p : line.pixels) pts.push_back(vec(vp.toWindow(p.x(), p.y())));
    if (pts.size() >= 2)
      draw->AddPolyline(pts.data(), static_cast<int>(pts.size()), toU32(line.color), 0, line.width_px * zoom_grow);
    if (!line.text.empty() && !pts.empty())
      draw->AddText(ImVec2(pts.back().x + 6, pts.back().y - 16), toU32(line.color), line.text.c_str());
  }
  for (const scene::ImageMarker& m : overlay.markers) {
    const ImVec2 c = vec(vp.toWindow(m.pixel.x(), m.pixel.y()));
    const float r = m.radius_px * zoom_grow;
    const ImU32 col = toU32(m.color, m.dimmed ? 0.8f : 1.f);
    if (m.cross) {
      draw->AddLine(ImVec2(c.x - r, c.y - r), ImVec2(c.x + r, c.y + r), col, 2.f);
      draw->AddLine(ImVec2(c.x - r, c.y + r), ImVec2(c.x + r, c.y - r), col, 2.f);
    } else if (m.bold) {
      draw->AddCircle(c, r + 2.f, IM_COL32(255, 255, 255, 255), 20, 2.f);
      draw->AddCircle(c, r, col, 20, 3.f);
      draw->AddCircleFilled(c, std::max(1.5f, r / 3.f), col);
    } else if (m.layer == ImageLayer::DagNodes) {
      draw->AddCircleFilled(c, r, col);
    } else {
      draw->AddCircle(c, r, col, 16, 1.5f);
    }
    if (!m.text.empty()) draw->AddText(ImVec2(c.x + r + 3, c.y - r - 14), col, m.text.c_str());
  }
}

// Legend (organ classes) and depth scale bar, top left of the image area.
void drawImageKey(ImDrawList* draw, const Rect& area, const scene::ImageLayerSettings& layers,
                  const scene::CaptureImage& image, const scene::DepthRange& range) {
  float ly = area.y + 8.f;
  const float lx = area.x + 8.f;
  if (layers.enabled(ImageLayer::Organs) && !image.organ_labels.empty())
    for (int k = 1; k < scene::kOrganClasses; ++k) {
      draw->AddRectFilled(ImVec2(lx, ly), ImVec2(lx + kLegendSwatch, ly + kLegendSwatch), toU32(scene::organColor(k)));
      draw->AddText(ImVec2(lx + kLegendSwatch + 4, ly - 2), IM_COL32(255, 255, 255, 255), scene::organName(k));
      ly += kLegendSwatch + 4;
    }
  if (layers.enabled(ImageLayer::Depth)) {
    const float step = kScaleBarW / kScaleBarSteps;
    for (int i = 0; i < kScaleBarSteps; ++i) {
      const double z = range.near_m + (range.far_m - range.near_m) * (i + 0.5) / kScaleBarSteps;
      draw->AddRectFilled(ImVec2(lx + static_cast<float>(i) * step, ly),
                          ImVec2(lx + static_cast<float>(i + 1) * step + 0.5f, ly + kScaleBarH),
                          toU32(scene::depthColor(z, range)));
    }
    char lo[32], hi[32];
    std::snprintf(lo, sizeof lo, "%.2f m", range.near_m);
    std::snprintf(hi, sizeof hi, "%.2f m", range.far_m);
    draw->AddText(ImVec2(lx, ly + kScaleBarH + 2), IM_COL32(255, 255, 255, 255), lo);
    draw->AddText(ImVec2(lx + kScaleBarW - ImGui::CalcTextSize(hi).x, ly + kScaleBarH + 2),
                  IM_COL32(255, 255, 255, 255), hi);
  }
}
}  // namespace

void StudioApp::setImageSideBySide(bool side) {
  if (side == prefs_.image_side_by_side) return;
  prefs_.image_side_by_side = side;
  layout_.relayout = true;  // the View and Image windows change places
}

void StudioApp::showImageTab(bool image) {
  prefs_.image_tab = image;
  if (!image) view_.setHighlight(std::nullopt, std::nullopt);  // redrawn as the 3D view comes back
}

std::optional<Eigen::Vector2f> StudioApp::windowPixelOfImage(const Eigen::Vector2d& pixel) const {
  if (!image_.view.available()) return std::nullopt;
  const Eigen::Vector2d w = image_.view.viewport().toWindow(pixel.x(), pixel.y());
  return w.cast<float>();
}

std::optional<Eigen::Vector2d> StudioApp::imageSelectionPixel() const {
  const scene::CaptureImage* image = image_.view.image();
  if (!image || !trace_ || !selection_.valid()) return std::nullopt;
  if (selection_.kind == PickKind::Point && selection_.index >= 0 &&
      static_cast<std::size_t>(selection_.index) < image->cloud->size())
    return image->pixelOf(static_cast<std::size_t>(selection_.index)).cast<double>();
  const auto world = pickPosition(*trace_, selection_);
  if (!world) return std::nullopt;
  return image->project(world->cast<double>());
}

void StudioApp::drawViewModeBar() {
  ImGui::SetNextWindowPos(ImVec2(layout_.mode.x, layout_.mode.y));
  ImGui::SetNextWindowSize(ImVec2(layout_.mode.w, layout_.mode.h));
  ImGui::Begin("##view_mode", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings |
                   ImGuiWindowFlags_NoBringToFrontOnFocus);
  if (!prefs_.image_side_by_side) {
    if (ImGui::RadioButton("3D view", !prefs_.image_tab)) showImageTab(false);
    ImGui::SameLine();
    if (ImGui::RadioButton("image", prefs_.image_tab)) showImageTab(true);
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("The capture's colour image with the pipeline's layers (key I)");
    ImGui::SameLine(0, 20);
  }
  bool side = prefs_.image_side_by_side;
  if (ImGui::Checkbox("side by side", &side)) setImageSideBySide(side);
  if (!image_.view.error().empty() && trace_) {
    ImGui::SameLine(0, 20);
    ImGui::TextDisabled("%s", image_.view.error().c_str());
  }
  ImGui::End();
}

void StudioApp::drawImageLabelPreview(ImDrawList* draw, const scene::CaptureImage& image) {
  const ImGuiIO& io = ImGui::GetIO();
  const ImageViewport& vp = image_.view.viewport();
  if (const auto& first = labels_.imageWidthStart()) {
    const Eigen::Vector2d a = vp.toWindow(first->x(), first->y());
    draw->AddCircle(vec(a), 4.f, kWidthPreview, 12, 2.f);
    if (layout_.image.contains(io.MousePos.x, io.MousePos.y)) {
      draw->AddLine(vec(a), io.MousePos, kWidthPreview, 1.f);
      // Live width at the line's foreground depth, as the second click will place it.
      const Eigen::Vector2d b = vp.toImage(io.MousePos.x, io.MousePos.y);
      if (const auto ends = scene::widthOnImage(image, *first, b))
        draw->AddText(ImVec2(io.MousePos.x + 10, io.MousePos.y - 16), kWidthPreview,
                      mm((ends->first.position - ends->second.position).norm()).c_str());
    }
  }
  const int t = labels_.activeTarget();
  const AnnotationDocument* doc = labels_.document();
  const bool labelling = labels_.panel().tab_open;
  if (doc && labelling && labels_.tool() == LabelTool::Centerline && t >= 0 &&
      t < static_cast<int>(doc->labels().targets.size()) && !doc->labels().targets[t].centerline.empty() &&
      layout_.image.contains(io.MousePos.x, io.MousePos.y)) {
    if (const auto from = image.project(doc->labels().targets[t].centerline.back().position)) {
      const Eigen::Vector2d a = vp.toWindow(from->x(), from->y());
      draw->AddLine(vec(a), io.MousePos, IM_COL32(255, 235, 60, 160), 1.f);
    }
  }
  // A labelled point being dragged: what it measures there, live (the overlay
  // already draws it moved).
  if (const auto& drag = labels_.imageDrag(); drag && drag->moving) {
    const std::string text = labels_.imageDragReadout();
    if (!text.empty()) draw->AddText(ImVec2(io.MousePos.x + 12, io.MousePos.y + 6), kWidthPreview, text.c_str());
  }
  if (labelling && labels_.tool() == LabelTool::Brush && layout_.image.contains(io.MousePos.x, io.MousePos.y))
    draw->AddCircle(io.MousePos, labels_.brushRadiusPx(), IM_COL32(255, 255, 255, 200), 32, 1.5f);
  if (const auto& corner = labels_.imageRectangleStart()) {
    const Eigen::Vector2d a = vp.toWindow(corner->x(), corner->y());
    draw->AddRect(
        ImVec2(std::min(static_cast<float>(a.x()), io.MousePos.x), std::min(static_cast<float>(a.y()), io.MousePos.y)),
        ImVec2(std::max(static_cast<float>(a.x()), io.MousePos.x), std::max(static_cast<float>(a.y()), io.MousePos.y)),
        IM_COL32(255, 255, 255, 220), 0.f, 0, 1.5f);
  }
}

// Tool row: fit, 1:1, zoom, layers.
void StudioApp::drawImageToolRow() {
  scene::ImageLayerSettings& layers = image_.view.layers();
  if (ImGui::Button("fit")) image_.view.fit();
  ImGui::SameLine(0, 3);
  if (ImGui::Button("1:1") && image_.view.available()) image_.view.setZoom(1.0, image_.view.viewport().center);
  ImGui::SameLine();
  ImGui::Text("%.0f%%", image_.view.viewport().zoom * 100.0);
  ImGui::SameLine();
  if (ImGui::Button("layers")) ImGui::OpenPopup("##image_layers");
  if (ImGui::BeginPopup("##image_layers")) {
    for (int i = 0; i < scene::kImageLayerCount; ++i) {
      const ImageLayer l = static_cast<ImageLayer>(i);
      ImGui::PushID(i);
      bool changed = ImGui::Checkbox(scene::imageLayerName(l), &layers.enabled(l));
      ImGui::SameLine(130);
      ImGui::SetNextItemWidth(120);
      changed |= ImGui::SliderFloat("##opacity", &layers.alpha(l), 0.f, 1.f, "%.2f");
      if (l == ImageLayer::Color) {
        ImGui::SameLine();
        changed |= ImGui::Checkbox("stretch", &layers.stretch_color);
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("Stretch each channel's levels: thin stalks stand out");
      }
      if (changed) image_.view.layersChanged();
      ImGui::PopID();
    }
    ImGui::EndPopup();
  }
  ImGui::SameLine();
  ImGui::TextDisabled("wheel: zoom  right/middle drag: pan%s%s",
                      labels_.tool() == LabelTool::None ? ", left drag too" : "",
                      labels_.panel().tab_open ? "  drag a label point to move it" : "");
}

// Mouse: wheel zooms about the cursor; a label tool takes the left button;
// otherwise a left click selects and a drag pans (right and middle always pan).
void StudioApp::handleImageMouse(const scene::CaptureImage& image, const scene::ImageOverlay& overlay, bool hovered) {
  const ImGuiIO& io = ImGui::GetIO();
  const ImageViewport& vp = image_.view.viewport();
  if (hovered && io.MouseWheel != 0.f)
    image_.view.zoomAbout(std::pow(image_.view.settings().zoom_per_notch, io.MouseWheel), io.MousePos.x, io.MousePos.y);
  bool left_taken = false;
  if (image_.drag.button < 0 && trace_) {
    const Eigen::Vector2d at = vp.toImage(io.MousePos.x, io.MousePos.y);
    left_taken = labels_.imagePointer(leftButtonAt(at.x(), at.y(), hovered), image, vp.zoom);
  }
  if (hovered && image_.drag.button < 0)
    for (int b = 0; b < 3; ++b)
      if (ImGui::IsMouseClicked(b) && !(b == 0 && left_taken)) {
        image_.drag.button = b;
        image_.drag.moved = false;
        image_.drag.press_x = io.MousePos.x;
        image_.drag.press_y = io.MousePos.y;
      }
  if (image_.drag.button >= 0) {
    if (ImGui::IsMouseDown(image_.drag.button)) {
      if (std::hypot(io.MousePos.x - image_.drag.press_x, io.MousePos.y - image_.drag.press_y) > kImageClickSlopPx)
        image_.drag.moved = true;
      if (image_.drag.moved) image_.view.pan(io.MouseDelta.x, io.MouseDelta.y);
    } else {
      if (!image_.drag.moved && image_.drag.button == 0 && trace_) {
        const Eigen::Vector2d at = vp.toImage(image_.drag.press_x, image_.drag.press_y);
        select(scene::pickOnImage(image, overlay, at.x(), at.y(), image_.view.settings().pick_tolerance_px / vp.zoom));
        labels_.clearSelectedPoint();
      }
      image_.drag.button = -1;
    }
  }
  if (hovered && ImGui::IsMouseDoubleClicked(0) && selection_.valid() && prefs_.image_side_by_side)
    cameraPreset("selection");
}

// Hover: the marker's story, else the pixel's colour, depth, label and point;
// the 3D view highlights the same element.
void StudioApp::showImageHover(const scene::CaptureImage& image, const scene::ImageOverlay& overlay) {
  const ImGuiIO& io = ImGui::GetIO();
  const ImageViewport& vp = image_.view.viewport();
  const Eigen::Vector2d at = vp.toImage(io.MousePos.x, io.MousePos.y);
  const int m = scene::markerAt(overlay, at.x(), at.y(), image_.view.settings().pick_tolerance_px / vp.zoom);
  if (m >= 0) {
    if (overlay.markers[m].pick.valid()) hovered_ = overlay.markers[m].pick;
    if (!overlay.markers[m].tooltip.empty()) ImGui::SetTooltip("%s", overlay.markers[m].tooltip.c_str());
  } else if (const auto info = scene::pixelInfo(image, at.x(), at.y())) {
    std::string text = "pixel " + std::to_string(info->x) + ", " + std::to_string(info->y) + "\nRGB " +
                       std::to_string(info->color[0]) + " " + std::to_string(info->color[1]) + " " +
                       std::to_string(info->color[2]);
    char buf[160];
    if (info->depth_m) {
      std::snprintf(buf, sizeof buf, "\ndepth %.3f m\npoint %.4f %.4f %.4f", *info->depth_m, info->point->x(),
                    info->point->y(), info->point->z());
      text += buf;
      PickId id;
      id.kind = PickKind::Point;
      id.index = static_cast<int>(image.index(info->x, info->y));
      hovered_ = id;
    } else {
      text += "\nno depth";
    }
    if (info->organ >= 0) text += std::string("\nlabel ") + scene::organName(info->organ);
    ImGui::SetTooltip("%s", text.c_str());
  }
}

void StudioApp::drawImagePanel() {
  placeNextWindow(layout_.image_area, layout_.relayout);
  ImGui::Begin("Image", nullptr,
               ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoScrollWithMouse | ImGuiWindowFlags_NoCollapse);
  drawImageToolRow();

  const ImVec2 origin = ImGui::GetCursorScreenPos();
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  layout_.image = {origin.x, origin.y, std::max(avail.x, 16.f), std::max(avail.y, 16.f)};
  image_.view.layout(layout_.image.x, layout_.image.y, layout_.image.w, layout_.image.h);
  ImGui::Dummy(ImVec2(layout_.image.w, layout_.image.h));
  ImDrawList* draw = ImGui::GetWindowDrawList();
  const scene::CaptureImage* image = image_.view.image();
  if (!image) {
    const char* text =
        !trace_ ? "Open a capture with an image (an RGB-D pair or an organized cloud)" : image_.view.error().c_str();
    const ImVec2 size = ImGui::CalcTextSize(text);
    draw->AddText(ImVec2(origin.x + (layout_.image.w - size.x) * 0.5f, origin.y + layout_.image.h * 0.5f),
                  IM_COL32(230, 230, 230, 255), text);
    ImGui::End();
    return;
  }
  const ImageViewport& vp = image_.view.viewport();
  draw->PushClipRect(ImVec2(layout_.image.x, layout_.image.y),
                     ImVec2(layout_.image.x + layout_.image.w, layout_.image.y + layout_.image.h), true);
  draw->AddRectFilled(ImVec2(layout_.image.x, layout_.image.y),
                      ImVec2(layout_.image.x + layout_.image.w, layout_.image.y + layout_.image.h),
                      IM_COL32(20, 20, 22, 255));
  const unsigned texture = image_.view.texture();
  draw->AddImage(reinterpret_cast<void*>(static_cast<intptr_t>(texture)), vec(vp.toWindow(-0.5, -0.5)),
                 vec(vp.toWindow(image->width - 0.5, image->height - 0.5)));

  const scene::ImageLayerSettings& layers = image_.view.layers();
  const scene::ImageOverlay overlay =
      scene::buildImageOverlay(*image, trace_.get(), labels_.shownLabels(), nullptr, layers);
  const ImGuiIO& io = ImGui::GetIO();
  const bool hovered = ImGui::IsWindowHovered() && layout_.image.contains(io.MousePos.x, io.MousePos.y);
  handleImageMouse(*image, overlay, hovered);

  drawOverlayShapes(draw, vp, overlay);
  // The selection, wherever it was made (here, in 3D, in the Targets list).
  if (const auto sel = imageSelectionPixel()) {
    const ImVec2 c = vec(vp.toWindow(sel->x(), sel->y()));
    const float r = std::max(6.f, static_cast<float>(vp.zoom) * 0.75f);
    draw->AddCircle(c, r + 2.f, kSelectionRing, 24, 2.f);
    draw->AddCircle(c, r, kSelectionInner, 24, 2.f);
  }
  drawImageLabelPreview(draw, *image);
  drawImageKey(draw, layout_.image, layers, *image, image_.view.depthRange());
  draw->PopClipRect();

  if (hovered && image_.drag.button < 0 && !labels_.imageDrag()) showImageHover(*image, overlay);
  if (labels_.imageWidthStart() && ImGui::IsKeyPressed(GLFW_KEY_ESCAPE, false)) labels_.cancelImageWidth();
  ImGui::End();
}

}  // namespace cutpoint::studio
