#include "cutpoint/studio/label_session.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "cutpoint/scene/image_overlay.h"

namespace cutpoint::studio {

namespace {
constexpr float kHandleRadiusPx = 7.f;    // a press this near a labelled point grabs it (window pixels)
constexpr float kImageClickSlopPx = 4.f;  // a press on the image that moves less is a click (window pixels)
constexpr double kImageTiePx = 0.5;       // points this much farther than the nearest are as near (image pixels)

std::string mmText(double metres) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f mm", metres * 1000.0);
  return buf;
}

// Calls f(point, handle) for every labelled point.
template <class F>
void forEachPoint(const CaptureLabels& labels, F&& f) {
  for (int t = 0; t < static_cast<int>(labels.targets.size()); ++t) {
    const LabelledTarget& l = labels.targets[t];
    if (l.fruit_top) f(*l.fruit_top, PointRef{t, PointRole::FruitTop, 0, 0});
    for (int i = 0; i < static_cast<int>(l.centerline.size()); ++i)
      f(l.centerline[i], PointRef{t, PointRole::Centerline, i, 0});
    for (int i = 0; i < static_cast<int>(l.widths.size()); ++i) {
      f(l.widths[i].a, PointRef{t, PointRole::WidthEnd, i, 0});
      f(l.widths[i].b, PointRef{t, PointRole::WidthEnd, i, 1});
    }
    if (l.cutting_point) f(*l.cutting_point, PointRef{t, PointRole::CuttingPoint, 0, 0});
  }
}

bool toolPlaces(LabelTool tool, PointRole role) {
  switch (role) {
    case PointRole::FruitTop:
      return tool == LabelTool::FruitTop;
    case PointRole::Centerline:
      return tool == LabelTool::Centerline;
    case PointRole::WidthEnd:
      return tool == LabelTool::Width;
    case PointRole::CuttingPoint:
      return tool == LabelTool::CuttingPoint;
  }
  return false;
}

// `target` with its point `ref` where a click at image pixel `at` places
// it, so a dragged point ends up exactly as if it had been clicked there.
std::optional<LabelledTarget> movedOnImage(const scene::CaptureImage& image, LabelledTarget target, const PointRef& ref,
                                           const Eigen::Vector2d& at) {
  std::optional<LabelPoint> p;
  switch (ref.role) {
    case PointRole::FruitTop:
    case PointRole::CuttingPoint:
      if (!(p = scene::pointAtPixel(image, at.x(), at.y()))) return std::nullopt;
      (ref.role == PointRole::FruitTop ? target.fruit_top : target.cutting_point) = *p;
      return target;
    case PointRole::Centerline:
      if (ref.item > 0)
        if (const auto from = image.project(target.centerline[ref.item - 1].position))
          p = scene::pointOnLine(image, *from, at);
      if (!p && !(p = scene::pointAtPixel(image, at.x(), at.y()))) return std::nullopt;
      target.centerline[ref.item] = *p;
      return target;
    case PointRole::WidthEnd: {
      // Both ends again at the depth along the pair, as the second click of a width.
      WidthMeasurement& w = target.widths[ref.item];
      const auto other = image.project((ref.end == 0 ? w.b : w.a).position);
      if (!other) return std::nullopt;
      const auto ends = ref.end == 0 ? scene::widthOnImage(image, at, *other) : scene::widthOnImage(image, *other, at);
      if (!ends) return std::nullopt;
      w = {ends->first, ends->second};
      return target;
    }
  }
  return std::nullopt;
}

// The edit that moves point `ref` from `before` to `after`: the point alone,
// or the whole target where a width's other end moved with it.
Edit moveEdit(const CaptureLabels& before, const CaptureLabels& after, const PointRef& ref) {
  if (ref.role == PointRole::WidthEnd) {
    const PointRef other{ref.target, ref.role, ref.item, 1 - ref.end};
    if (*findPoint(before, other) != *findPoint(after, other))
      return edits::ReplaceTarget{ref.target, after.targets[ref.target]};
  }
  return edits::SetPoint{ref, *findPoint(after, ref)};
}

// What point `ref` measures: its width or its centreline's length, and
// whether its depth is estimated.
std::string measuredText(const CaptureLabels& labels, const PointRef& ref) {
  const LabelledTarget& t = labels.targets[ref.target];
  std::string text;
  bool estimated = findPoint(labels, ref)->estimated;
  if (ref.role == PointRole::WidthEnd) {
    const WidthMeasurement& w = t.widths[ref.item];
    text = "width " + mmText(w.width());
    estimated = w.a.estimated || w.b.estimated;
  } else if (ref.role == PointRole::Centerline && t.centerline.size() >= 2) {
    text = "L" + std::to_string(ref.target) + " " + mmText(t.length());
  }
  if (estimated) text += text.empty() ? "(depth estimated)" : " (depth estimated)";
  return text;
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
  image_width_first_.reset();
  image_drag_.reset();
}

const CaptureLabels* LabelSession::shownLabels() const {
  if (!doc_ || !show_) return nullptr;
  if (image_drag_ && image_drag_->preview) return &*image_drag_->preview;
  return &doc_->labels();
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
  image_width_first_.reset();
  image_rect_first_.reset();
  brushing_ = rect_selecting_ = image_brushing_ = false;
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
  forEachPoint(doc_->labels(), [&](const LabelPoint& p, const PointRef& ref) {
    const auto px = window_pixel_of(p.position.cast<float>());
    if (!px) return;
    const float d = std::hypot(px->x() - x, px->y() - y);
    if (d <= best_d) {
      best_d = d;
      best = ref;
    }
  });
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
  if (!doc_ || !panel_.tab_open) return false;
  if (image_drag_) return continueImageDrag(pointer, image, zoom);
  if (image_brushing_ || image_rect_first_) return continueImageStroke(pointer, image, zoom);
  if (!pointer.hovered || !pointer.pressed) return tool_ != LabelTool::None && pointer.hovered && pointer.down;
  const Eigen::Vector2d at(pointer.x, pointer.y);
  // A press on a labelled point may become a drag of it (any tool but the samples').
  if (tool_ != LabelTool::Brush && tool_ != LabelTool::Rectangle)
    if (const auto ref = imagePointNear(image, at, kHandleRadiusPx / zoom)) return beginImageDrag(*ref, at);
  if (tool_ == LabelTool::None) return false;  // the panel selects and pans
  if (tool_ == LabelTool::Brush) {
    image_brushing_ = true;
    brushed_.clear();
  } else if (tool_ == LabelTool::Rectangle) {
    image_rect_first_ = at;
  } else {
    imageClick(image, at);
  }
  return true;
}

bool LabelSession::continueImageStroke(const LabelPointer& pointer, const scene::CaptureImage& image, double zoom) {
  const Eigen::Vector2d at(pointer.x, pointer.y);
  if (image_brushing_) {
    const auto add = scene::pixelsInCircle(image, at.x(), at.y(), brush_radius_px_ / zoom);
    brushed_.insert(brushed_.end(), add.begin(), add.end());
    if (!pointer.down) {
      finishStroke();
      image_brushing_ = false;
    }
  } else if (image_rect_first_ && !pointer.down) {
    const auto inside = scene::pixelsInRectangle(image, image_rect_first_->x(), image_rect_first_->y(), at.x(), at.y());
    if (!inside.empty()) apply(setSamplesEdit(inside, brush_class_));
    image_rect_first_.reset();
  }
  return true;
}

bool LabelSession::continueImageDrag(const LabelPointer& pointer, const scene::CaptureImage& image, double zoom) {
  ImageHandleDrag& d = *image_drag_;
  const Eigen::Vector2d at(pointer.x, pointer.y);
  if (!d.moving && (at - d.press).norm() * zoom >= kImageClickSlopPx) d.moving = true;
  if (d.moving) {
    imageDragTo(image, at);
    if (!pointer.down) endImageDrag();
    return true;
  }
  if (pointer.down) return true;
  // Released where it was pressed: a click, which the point tools place as
  // anywhere else; without a tool it selects the point.
  const PointRef ref = d.ref;
  const Eigen::Vector2d press = d.press;
  image_drag_.reset();
  if (tool_ == LabelTool::None) {
    selected_ = ref;
    active_ = ref.target;
  } else {
    imageClick(image, press);
  }
  return true;
}

// The point tools and the width at one image pixel (a click).
void LabelSession::imageClick(const scene::CaptureImage& image, const Eigen::Vector2d& at) {
  if (tool_ == LabelTool::Width) {
    imageWidthClick(image, at);
    return;
  }
  std::optional<LabelPoint> p;
  const auto& targets = doc_->labels().targets;
  if (tool_ == LabelTool::Centerline && active_ >= 0 && active_ < static_cast<int>(targets.size()) &&
      !targets[active_].centerline.empty()) {
    if (const auto from = image.project(targets[active_].centerline.back().position))
      p = scene::pointOnLine(image, *from, at);
  }
  if (!p) p = scene::pointAtPixel(image, at.x(), at.y());
  if (!p) {
    report("no depth at or near this pixel: nothing placed", false);
    return;
  }
  const int t = ensureTarget();
  if (t < 0) return;
  if (placePoint(t, *p) && tool_ == LabelTool::Centerline && doc_->labels().targets[t].centerline.size() >= 2)
    report("centreline " + mmText(doc_->labels().targets[t].length()), false);
  if (p->estimated && tool_ != LabelTool::Centerline)
    report("placed with estimated depth (no depth at that pixel)", false);
}

void LabelSession::imageWidthClick(const scene::CaptureImage& image, const Eigen::Vector2d& at) {
  if (!image_width_first_) {
    image_width_first_ = at;
    report("width: click the other side of the peduncle", false);
    return;
  }
  const auto ends = scene::widthOnImage(image, *image_width_first_, at);
  image_width_first_.reset();
  if (!ends) {
    report("no depth along the drawn width: nothing placed", false);
    return;
  }
  const int t = ensureTarget();
  if (t < 0) return;
  WidthMeasurement w{ends->first, ends->second};
  if (apply(edits::AddWidth{t, -1, w}))
    report("width " + mmText(w.width()) + ((w.a.estimated || w.b.estimated) ? " (depth estimated)" : ""), false);
}

std::optional<PointRef> LabelSession::imagePointNear(const scene::CaptureImage& image, const Eigen::Vector2d& at,
                                                     double radius_px) const {
  if (!doc_) return std::nullopt;
  std::optional<PointRef> best;
  double best_d = 0;
  int best_rank = -1;
  forEachPoint(doc_->labels(), [&](const LabelPoint& p, const PointRef& ref) {
    const auto px = image.project(p.position);
    if (!px) return;
    const double d = (*px - at).norm();
    if (d > radius_px) return;
    const int rank = (toolPlaces(tool_, ref.role) ? 2 : 0) + (ref.target == active_ ? 1 : 0);
    const bool as_near = best && std::abs(d - best_d) <= kImageTiePx;
    if (!best || (as_near ? rank > best_rank || (rank == best_rank && d < best_d) : d < best_d)) {
      best = ref;
      best_d = d;
      best_rank = rank;
    }
  });
  return best;
}

bool LabelSession::beginImageDrag(const PointRef& ref, const Eigen::Vector2d& at) {
  if (!doc_ || !findPoint(doc_->labels(), ref)) return false;
  image_drag_ = ImageHandleDrag{ref, at, at, false, true, std::nullopt};
  return true;
}

bool LabelSession::imageDragTo(const scene::CaptureImage& image, const Eigen::Vector2d& at) {
  if (!image_drag_ || !doc_) return false;
  ImageHandleDrag& d = *image_drag_;
  if (!findPoint(doc_->labels(), d.ref)) {  // an undo took it away meanwhile
    image_drag_.reset();
    return false;
  }
  d.moving = true;
  d.at = at;
  if (!d.preview) d.preview = doc_->labels();
  auto moved = movedOnImage(image, doc_->labels().targets[d.ref.target], d.ref, at);
  d.placeable = moved.has_value();
  if (moved) d.preview->targets[d.ref.target] = std::move(*moved);
  return d.placeable;
}

bool LabelSession::endImageDrag() {
  if (!image_drag_) return false;
  const ImageHandleDrag d = std::move(*image_drag_);
  image_drag_.reset();
  if (!doc_ || !d.preview || !findPoint(doc_->labels(), d.ref)) return false;
  selected_ = d.ref;
  active_ = d.ref.target;
  if (!d.placeable) {
    report("no depth at or near this pixel: the point stays where it was", false);
    return false;
  }
  if (d.preview->targets[d.ref.target] == doc_->labels().targets[d.ref.target]) return false;
  if (!apply(moveEdit(doc_->labels(), *d.preview, d.ref))) return false;
  const std::string measured = measuredText(doc_->labels(), d.ref);
  report(std::string("moved ") + pointRoleName(d.ref.role) + (measured.empty() ? "" : ": " + measured), false);
  return true;
}

std::string LabelSession::imageDragReadout() const {
  if (!image_drag_ || !image_drag_->preview) return "";
  if (!image_drag_->placeable) return "no depth here";
  return measuredText(*image_drag_->preview, image_drag_->ref);
}

}  // namespace cutpoint::studio
