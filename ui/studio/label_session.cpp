#include "cutpoint/studio/label_session.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "cutpoint/scene/image_overlay.h"

namespace cutpoint::studio {

namespace {
constexpr float kHandleRadiusPx = 7.f;  // a press this near a labelled point grabs it

std::string mmText(double metres) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f mm", metres * 1000.0);
  return buf;
}
}  // namespace

bool LabelSession::open(const std::string& capture, std::int64_t cloud_points) {
  try {
    doc_ = AnnotationDocument::openForCapture(capture, cloud_points);
    open_error_.clear();
    active_ = doc_->labels().targets.empty() ? -1 : 0;
    if (doc_->recovered()) report("labels recovered from " + doc_->recoveryFile() + " (unsaved)", false);
    return true;
  } catch (const std::exception& e) {
    doc_.reset();
    open_error_ = e.what();
    return false;
  }
}

void LabelSession::close() {
  if (doc_ && doc_->dirty()) {
    try {
      doc_->save();
    } catch (const std::exception& e) {
      report(std::string("labels not saved: ") + e.what(), true);
    }
  }
  doc_.reset();
  selected_.reset();
  handle_drag_.reset();
  width_first_.reset();
}

bool LabelSession::apply(const Edit& edit) {
  if (!doc_) return false;
  try {
    doc_->apply(edit);
  } catch (const std::exception& e) {
    report(std::string("label edit refused: ") + e.what(), true);
    return false;
  }
  if (!doc_->persistError().empty()) report(doc_->persistError(), true);
  clampActiveTarget();
  return true;
}

bool LabelSession::save() {
  if (!doc_) return false;
  try {
    doc_->save();
  } catch (const std::exception& e) {
    report(e.what(), true);
    return false;
  }
  report("saved " + doc_->labelsFile(), false);
  return true;
}

void LabelSession::setTool(LabelTool tool) {
  if (tool != LabelTool::None && tool != tool_) panel_.select_tab = true;
  tool_ = tool;
  width_first_.reset();
  brushing_ = rect_selecting_ = false;
  brushed_.clear();
}

bool LabelSession::addTarget(const LabelledTarget& target) {
  if (!apply(edits::AddTarget{target, -1})) return false;
  active_ = targetCount() - 1;
  return true;
}

bool LabelSession::deleteActiveTarget() {
  if (active_ < 0 || !apply(edits::DeleteTarget{active_})) return false;
  active_ = std::min(active_, targetCount() - 1);
  return true;
}

int LabelSession::ensureTarget() {
  if (!doc_) return -1;
  if (active_ >= 0 && active_ < targetCount()) return active_;
  if (!addTarget(LabelledTarget{})) return -1;
  return active_;
}

void LabelSession::clampActiveTarget() {
  const int n = targetCount();
  if (active_ >= n) active_ = n - 1;
}

void LabelSession::deleteSelectedPoint() {
  if (selected_ && doc_ && findPoint(doc_->labels(), *selected_)) apply(deletePointEdit(*selected_));
  selected_.reset();
}

std::optional<Eigen::Vector2f> LabelSession::rectangleStart() const {
  if (!rect_selecting_) return std::nullopt;
  return Eigen::Vector2f(rect_x0_, rect_y0_);
}

void LabelSession::finishStroke() {
  std::sort(brushed_.begin(), brushed_.end());
  brushed_.erase(std::unique(brushed_.begin(), brushed_.end()), brushed_.end());
  if (!brushed_.empty()) apply(setSamplesEdit(brushed_, brush_class_));
  brushed_.clear();
}

std::optional<PointRef> LabelSession::handleNear(float x, float y, const WindowPixelOf& window_pixel_of) const {
  if (!doc_) return std::nullopt;
  std::optional<PointRef> best;
  float best_d = kHandleRadiusPx;
  auto consider = [&](const LabelPoint& p, const PointRef& ref) {
    const auto px = window_pixel_of(p.position.cast<float>());
    if (!px) return;
    const float d = std::hypot(px->x() - x, px->y() - y);
    if (d <= best_d) {
      best_d = d;
      best = ref;
    }
  };
  const auto& targets = doc_->labels().targets;
  for (int t = 0; t < static_cast<int>(targets.size()); ++t) {
    const LabelledTarget& l = targets[t];
    if (l.fruit_top) consider(*l.fruit_top, {t, PointRole::FruitTop, 0, 0});
    for (int i = 0; i < static_cast<int>(l.centerline.size()); ++i)
      consider(l.centerline[i], {t, PointRole::Centerline, i, 0});
    for (int i = 0; i < static_cast<int>(l.widths.size()); ++i) {
      consider(l.widths[i].a, {t, PointRole::WidthEnd, i, 0});
      consider(l.widths[i].b, {t, PointRole::WidthEnd, i, 1});
    }
    if (l.cutting_point) consider(*l.cutting_point, {t, PointRole::CuttingPoint, 0, 0});
  }
  return best;
}

bool LabelSession::viewPointer(const LabelPointer& pointer, const Trace& trace, const ViewGeometry& view,
                               const Eigen::Vector2f& view_origin, const WindowPixelOf& window_pixel_of) {
  if (!doc_ || !panel_.tab_open) return false;
  const float mx = static_cast<float>(pointer.x), my = static_cast<float>(pointer.y);
  const float vx = mx - view_origin.x(), vy = my - view_origin.y();
  auto snap = [&]() -> std::optional<LabelPoint> {
    if (!trace.cloud) return std::nullopt;
    return snapToCloud(*trace.cloud, view, vx, vy);
  };

  // Dragging a handle (any tool): snap it to the cloud under the cursor.
  if (handle_drag_) {
    if (pointer.down) {
      if (auto p = snap()) handle_preview_ = p;
      return true;
    }
    const LabelPoint* current = findPoint(doc_->labels(), *handle_drag_);
    if (handle_preview_ && current && *handle_preview_ != *current)
      apply(edits::SetPoint{*handle_drag_, *handle_preview_});
    selected_ = handle_drag_;
    active_ = handle_drag_->target;
    handle_drag_.reset();
    handle_preview_.reset();
    return true;
  }
  if (brushing_) {
    const auto add = pointsInCircle(*trace.cloud, view, vx, vy, brush_radius_px_);
    brushed_.insert(brushed_.end(), add.begin(), add.end());
    if (!pointer.down) {
      finishStroke();
      brushing_ = false;
    }
    return true;
  }
  if (rect_selecting_) {
    if (!pointer.down) {
      const auto inside =
          pointsInRectangle(*trace.cloud, view, rect_x0_ - view_origin.x(), rect_y0_ - view_origin.y(), vx, vy);
      if (!inside.empty()) apply(setSamplesEdit(inside, brush_class_));
      rect_selecting_ = false;
    }
    return true;
  }
  if (!pointer.hovered || !pointer.pressed) return tool_ != LabelTool::None && pointer.hovered && pointer.down;

  // A press: grab a handle, else use the tool.
  if (tool_ != LabelTool::Brush && tool_ != LabelTool::Rectangle)
    if (auto handle = handleNear(mx, my, window_pixel_of)) {
      handle_drag_ = handle;
      return true;
    }
  if (tool_ == LabelTool::None) {
    selected_.reset();
    return false;  // the click selects in the trace as usual
  }
  if (tool_ == LabelTool::Brush) {
    brushing_ = true;
    brushed_.clear();
    return true;
  }
  if (tool_ == LabelTool::Rectangle) {
    rect_selecting_ = true;
    rect_x0_ = mx;
    rect_y0_ = my;
    return true;
  }
  const std::optional<LabelPoint> p = snap();
  if (!p) {
    report("no cloud point under the cursor", false);
    return true;
  }
  const int t = ensureTarget();
  if (t < 0) return true;
  if (placePoint(t, *p) || tool_ != LabelTool::Width) return true;
  if (!width_first_) {
    width_first_ = p;
  } else {
    WidthMeasurement w;
    w.a = *width_first_;
    w.b = *p;
    width_first_.reset();
    if (apply(edits::AddWidth{t, -1, w})) report("width " + mmText(w.width()), false);
  }
  return true;
}

// The point tools, the same from the 3D view and the image: false for the
// other tools, which each view handles itself.
bool LabelSession::placePoint(int target, const LabelPoint& p) {
  switch (tool_) {
    case LabelTool::FruitTop:
      apply(edits::SetPoint{{target, PointRole::FruitTop, 0, 0}, p});
      return true;
    case LabelTool::CuttingPoint:
      apply(edits::SetPoint{{target, PointRole::CuttingPoint, 0, 0}, p});
      return true;
    case LabelTool::Centerline:
      apply(edits::InsertCenterlinePoint{target, -1, p});
      return true;
    default:
      return false;
  }
}

bool LabelSession::imagePointer(const LabelPointer& pointer, const scene::CaptureImage& image, double zoom) {
  if (!doc_ || !panel_.tab_open || tool_ == LabelTool::None) return false;
  const Eigen::Vector2d at(pointer.x, pointer.y);
  if (image_brushing_) {
    const double radius = brush_radius_px_ / zoom;
    const auto add = scene::pixelsInCircle(image, at.x(), at.y(), radius);
    brushed_.insert(brushed_.end(), add.begin(), add.end());
    if (!pointer.down) {
      finishStroke();
      image_brushing_ = false;
    }
    return true;
  }
  if (image_rect_first_) {
    if (!pointer.down) {
      const auto inside =
          scene::pixelsInRectangle(image, image_rect_first_->x(), image_rect_first_->y(), at.x(), at.y());
      if (!inside.empty()) apply(setSamplesEdit(inside, brush_class_));
      image_rect_first_.reset();
    }
    return true;
  }
  if (!pointer.hovered || !pointer.pressed) return pointer.hovered && pointer.down;
  if (tool_ == LabelTool::Brush) {
    image_brushing_ = true;
    brushed_.clear();
    return true;
  }
  if (tool_ == LabelTool::Rectangle) {
    image_rect_first_ = at;
    return true;
  }
  if (tool_ == LabelTool::Width && !image_width_first_) {
    image_width_first_ = at;
    report("width: click the other side of the peduncle", false);
    return true;
  }
  std::optional<LabelPoint> p;
  const auto& targets = doc_->labels().targets;
  if (tool_ == LabelTool::Centerline && active_ >= 0 && active_ < static_cast<int>(targets.size()) &&
      !targets[active_].centerline.empty()) {
    if (const auto from = image.project(targets[active_].centerline.back().position))
      p = scene::pointOnLine(image, *from, at);
  }
  if (tool_ == LabelTool::Width) {
    const auto ends = scene::widthOnImage(image, *image_width_first_, at);
    image_width_first_.reset();
    if (!ends) {
      report("no depth along the drawn width: nothing placed", false);
      return true;
    }
    const int t = ensureTarget();
    if (t < 0) return true;
    WidthMeasurement w{ends->first, ends->second};
    if (apply(edits::AddWidth{t, -1, w}))
      report("width " + mmText(w.width()) + ((w.a.estimated || w.b.estimated) ? " (depth estimated)" : ""), false);
    return true;
  }
  if (!p) p = scene::pointAtPixel(image, at.x(), at.y());
  if (!p) {
    report("no depth at or near this pixel: nothing placed", false);
    return true;
  }
  const int t = ensureTarget();
  if (t < 0) return true;
  if (placePoint(t, *p) && tool_ == LabelTool::Centerline && doc_->labels().targets[t].centerline.size() >= 2)
    report("centreline " + mmText(doc_->labels().targets[t].length()), false);
  if (p->estimated && tool_ != LabelTool::Centerline)
    report("placed with estimated depth (no depth at that pixel)", false);
  return true;
}

}  // namespace cutpoint::studio
