// The studio's labelling state without GUI types: the capture's annotation
// document (undo/redo, autosave and the recovery journal come from the
// core's AnnotationDocument), the current tool, the active labelled target,
// the picked point and the gestures in progress in the 3D view and on the
// image. The panels turn mouse and keys into the calls below and draw what
// the accessors return, so everything here runs without a window.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "cutpoint/labels/annotation.h"
#include "cutpoint/pipeline/trace.h"
#include "cutpoint/studio/label_tools.h"

namespace cutpoint::scene {
struct CaptureImage;
}

namespace cutpoint::studio {

// The left button over a panel this frame.
struct LabelPointer {
  double x = 0, y = 0;   // window pixels (3D view) or image pixels (image panel)
  bool hovered = false;  // over the panel
  bool pressed = false;  // went down this frame
  bool down = false;     // is held
};

// Where the 3D view drew a world point last frame, in window pixels.
using WindowPixelOf = std::function<std::optional<Eigen::Vector2f>(const Eigen::Vector3f&)>;

// A labelled point grabbed on the image: where it was pressed and, once the
// pointer has moved beyond the click slop, the labels with the point where a
// click at the pointer would place it (drawn instead of the document's).
struct ImageHandleDrag {
  PointRef ref;
  Eigen::Vector2d press = Eigen::Vector2d::Zero();  // image pixels
  Eigen::Vector2d at = Eigen::Vector2d::Zero();     // the pointer now
  bool moving = false;                              // beyond the slop: a drag, no longer a click
  bool placeable = true;                            // the pixel at `at` gives a 3D point
  std::optional<CaptureLabels> preview;             // set once moving
};

// What only the Labels tab keeps between frames.
struct LabelPanelState {
  bool tab_open = false;    // drawn this frame: the tools take the left button only then
  bool select_tab = false;  // a tool was chosen outside the tab (menu, script): bring it to front
  char note[256] = {};      // the active target's note being edited
};

class LabelSession {
 public:
  // Status-bar messages in the order they happen; `is_error` ones also count
  // as the application's last error.
  using Reporter = std::function<void(const std::string& text, bool is_error)>;
  void setReporter(Reporter reporter) { report_ = std::move(reporter); }

  // --- The document
  // Opens the labels beside `capture` (its .labels.json, else empty ones);
  // `cloud_points` is the capture's size. False with openError() set.
  bool open(const std::string& capture, std::int64_t cloud_points);
  void close();  // saves unsaved edits first; a failure is reported (the journal keeps them)
  const AnnotationDocument* document() const { return doc_ ? &*doc_ : nullptr; }
  const std::string& openError() const { return open_error_; }
  // The labels to draw: none when closed or hidden; while a point is dragged
  // on the image, the labels with the point moved.
  const CaptureLabels* shownLabels() const;
  // One edit (an undo step); false, reported, if it does not fit.
  bool apply(const Edit& edit);
  bool save();  // atomic; reports how it went
  bool undo() { return doc_ && doc_->undo(); }
  bool redo() { return doc_ && doc_->redo(); }

  // --- Tool, targets, display
  LabelTool tool() const { return tool_; }
  void setTool(LabelTool tool);  // drops a half-made width, brush stroke or rectangle
  int activeTarget() const { return active_; }
  void setActiveTarget(int target) { active_ = target; }
  int targetCount() const { return doc_ ? static_cast<int>(doc_->labels().targets.size()) : 0; }
  bool addTarget(const LabelledTarget& target);  // appended; becomes the active one
  bool deleteActiveTarget();
  bool placePoint(int target, const LabelPoint& p);  // fruit top, cutting point, centreline
  int ensureTarget();                                // the active target, or a new one (-1 if none can be made)
  void clampActiveTarget();                          // after edits that may have removed targets
  bool setPeduncleVisible(int target, bool visible) { return apply(edits::SetPeduncleVisible{target, visible}); }
  SampleClass brushClass() const { return brush_class_; }
  void setBrushClass(SampleClass c) { brush_class_ = c; }
  float brushRadiusPx() const { return brush_radius_px_; }
  void setBrushRadiusPx(float r) { brush_radius_px_ = r; }
  bool showLabels() const { return show_; }
  void setShowLabels(bool show) { show_ = show; }
  LabelPanelState& panel() { return panel_; }
  const LabelPanelState& panel() const { return panel_; }

  // --- The picked labelled point
  const std::optional<PointRef>& selectedPoint() const { return selected_; }
  void clearSelectedPoint() { selected_.reset(); }
  void deleteSelectedPoint();  // if it still exists; the selection goes either way

  // --- Gestures in the 3D view. True when the left button belongs to a
  // label tool this frame (the view then neither orbits nor selects).
  bool viewPointer(const LabelPointer& pointer, const Trace& trace, const ViewGeometry& view,
                   const Eigen::Vector2f& view_origin, const WindowPixelOf& window_pixel_of);
  const std::optional<PointRef>& draggedHandle() const { return handle_drag_; }
  const std::optional<LabelPoint>& handlePreview() const { return handle_preview_; }
  const std::optional<LabelPoint>& widthStart() const { return width_first_; }  // first click of a width
  void cancelWidth() { width_first_.reset(); }
  // The corner a rectangle is being dragged from (window pixels).
  std::optional<Eigen::Vector2f> rectangleStart() const;

  // --- Gestures on the image panel; `pointer` in image pixels, `zoom` window
  // pixels per image pixel (the brush radius is in window pixels).
  bool imagePointer(const LabelPointer& pointer, const scene::CaptureImage& image, double zoom);
  const std::optional<Eigen::Vector2d>& imageWidthStart() const { return image_width_first_; }
  const std::optional<Eigen::Vector2d>& imageRectangleStart() const { return image_rect_first_; }
  void cancelImageWidth() { image_width_first_.reset(); }

  // --- Moving a labelled point on the image: a press near it grabs it, a
  // release where it was pressed is a click (the tool places or the point is
  // selected), a drag moves it. The calls below are the gesture's parts.
  // The labelled point drawn nearest image pixel `at`, within `radius_px`
  // image pixels; of those about as near, the one the current tool places,
  // then the active target's.
  std::optional<PointRef> imagePointNear(const scene::CaptureImage& image, const Eigen::Vector2d& at,
                                         double radius_px) const;
  bool beginImageDrag(const PointRef& ref, const Eigen::Vector2d& at);  // false if there is no such point
  // The grabbed point where a click at `at` would place it (a width end
  // takes the pair's depth again, a centreline point continues the line from
  // the previous one); false, the preview unchanged, where no depth is near.
  bool imageDragTo(const scene::CaptureImage& image, const Eigen::Vector2d& at);
  // The move as one edit (one undo step); false when nothing moved.
  bool endImageDrag();
  void cancelImageDrag() { image_drag_.reset(); }
  const std::optional<ImageHandleDrag>& imageDrag() const { return image_drag_; }
  // What the drag measures now: "width 3.2 mm", "L0 24.1 mm", with
  // "(depth estimated)" or "no depth here"; "" when not dragging.
  std::string imageDragReadout() const;

 private:
  void report(const std::string& text, bool is_error) const {
    if (report_) report_(text, is_error);
  }
  std::optional<PointRef> handleNear(float x, float y, const WindowPixelOf& window_pixel_of) const;
  void finishStroke();  // applies the brushed points as colour samples
  bool continueImageStroke(const LabelPointer& pointer, const scene::CaptureImage& image, double zoom);
  bool continueImageDrag(const LabelPointer& pointer, const scene::CaptureImage& image, double zoom);
  void imageClick(const scene::CaptureImage& image, const Eigen::Vector2d& at);  // the tool at a pixel
  void imageWidthClick(const scene::CaptureImage& image, const Eigen::Vector2d& at);

  Reporter report_;
  std::optional<AnnotationDocument> doc_;
  std::string open_error_;
  LabelTool tool_ = LabelTool::None;
  int active_ = -1;
  SampleClass brush_class_ = SampleClass::Tomato;
  float brush_radius_px_ = 12.f;
  bool show_ = true;
  LabelPanelState panel_;
  std::optional<PointRef> selected_, handle_drag_;
  std::optional<LabelPoint> handle_preview_, width_first_;
  std::vector<std::uint32_t> brushed_;  // the stroke so far (cloud point indices)
  bool brushing_ = false, rect_selecting_ = false, image_brushing_ = false;
  float rect_x0_ = 0, rect_y0_ = 0;
  std::optional<Eigen::Vector2d> image_width_first_, image_rect_first_;
  std::optional<ImageHandleDrag> image_drag_;
};

}  // namespace cutpoint::studio
