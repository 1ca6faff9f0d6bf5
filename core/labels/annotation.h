// Human labels of one capture: labelled targets (fruit top,
// peduncle centreline, width measurements, true cutting point, note) and
// colour samples (point indices labelled tomato or background), stored as
// `<capture stem>.labels.json` beside the capture, plus the edit model the
// studio drives (undo/redo of every edit, autosave, recovery journal).
// No GUI types here: the studio, the tests and `eval` share this.
//
// File (schema "cutpoint.labels", version 1):
//   {"schema": "cutpoint.labels", "version": 1, "capture": "scene_003.pcd",
//    "up": [0, -1, 0],                       (optional)
//    "point_count": 307200,                  (optional: points in the capture)
//    "targets": [{"fruit_top": P, "centerline": [P, P, ...],
//                 "widths": [{"a": P, "b": P}], "cutting_point": P, "note": ""}],
//    "colour_samples": {"tomato": [i, ...], "background": [i, ...]}}
//   where P = {"xyz": [x, y, z]} or {"xyz": [x, y, z], "index": i} (the cloud
//   point it was snapped to), plus "estimated": true when the point was
//   placed on the image where its pixel had no depth (its depth came from
//   valid neighbours). A target whose peduncle cannot be seen carries
//   "peduncle_visible": false (it is not ground truth for a cut).
//   Metres, camera frame, as every file (docs/format.md "Frames and units").
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "cutpoint/io/cloud.h"
#include "cutpoint/io/ground_truth.h"

namespace cutpoint {

inline constexpr const char* kLabelsSchema = "cutpoint.labels";
inline constexpr int kLabelsVersion = 1;

// A picked point and the cloud point it was snapped to (-1: not snapped).
struct LabelPoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  std::int64_t index = -1;
  bool estimated = false;  // depth taken from neighbouring pixels, not measured at this one
  bool operator==(const LabelPoint& o) const {
    return position == o.position && index == o.index && estimated == o.estimated;
  }
  bool operator!=(const LabelPoint& o) const { return !(*this == o); }
};

// Two points picked across the peduncle.
struct WidthMeasurement {
  LabelPoint a, b;
  double width() const { return (a.position - b.position).norm(); }
  bool operator==(const WidthMeasurement& o) const { return a == o.a && b == o.b; }
};

struct LabelledTarget {
  std::optional<LabelPoint> fruit_top;
  std::vector<LabelPoint> centerline;  // picked from the fruit-top end to the stem end
  std::vector<WidthMeasurement> widths;
  std::optional<LabelPoint> cutting_point;
  std::string note;
  // false: the truss is labelled (fruit top) but its peduncle cannot be seen
  // in the capture, so it has no cutting point and is no ground truth.
  bool peduncle_visible = true;

  double length() const;                    // arc length of the centreline, 0 if < 2 points
  std::optional<double> meanWidth() const;  // of the width measurements
  bool operator==(const LabelledTarget& o) const;
};

enum class SampleClass : std::uint8_t { None = 0, Tomato = 1, Background = 2 };

struct CaptureLabels {
  std::string capture;                // capture file name, relative to the labels file
  std::optional<Eigen::Vector3d> up;  // the capture's up, if the labeller set one
  std::int64_t point_count = -1;      // points in the capture (-1 unknown); indices stay below
  std::vector<LabelledTarget> targets;
  std::map<std::uint32_t, SampleClass> color_samples;  // only Tomato / Background stored

  SampleClass sampleClass(std::uint32_t index) const;
  std::size_t countSamples(SampleClass c) const;
  bool operator==(const CaptureLabels& o) const;
  bool operator!=(const CaptureLabels& o) const { return !(*this == o); }
};

// --- Files -------------------------------------------------------------
// "dir/scene_003.pcd" -> "dir/scene_003.labels.json" (captureStem).
std::string labelsPathForCapture(const std::string& capture_file);
// "dir/x.labels.json" -> "dir/.x.labels.recovery.json" (hidden: datasets skip it).
std::string recoveryPathForLabels(const std::string& labels_file);
bool isLabelsFile(const std::string& file);       // name ends in .labels.json, not hidden
bool isGroundTruthFile(const std::string& file);  // name ends in .gt.json, not hidden
// The capture the labels belong to, resolved against the labels file's folder.
std::string labelsCapturePath(const CaptureLabels& labels, const std::string& labels_file);

// Parse + validate (schema, version, finite points, indices, no point both
// tomato and background); throws InputError naming `origin`.
CaptureLabels labelsFromJsonText(const std::string& text, const std::string& origin);
std::string labelsToJsonText(const CaptureLabels& labels);
CaptureLabels loadLabels(const std::string& file);
void saveLabels(const CaptureLabels& labels, const std::string& file);  // atomic
void validateLabels(const CaptureLabels& labels, const std::string& origin);
// Every point index below cloud.size() (and point_count, if set, equal to it).
void checkLabelsAgainstCloud(const CaptureLabels& labels, const Cloud& cloud, const std::string& origin);

// --- Ground truth (docs/format.md "Ground truth") from labels ---------------
struct DerivationParams {
  double centerline_spacing_m = 0.0005;  // resampled centreline: a point at least every 0.5 mm
};
// What a target still lacks to become ground truth ("" when complete): a
// centreline of >= 2 points, a width measurement, a cutting point. A target
// whose peduncle is not visible is never ground truth (see isGroundTruthTarget).
std::string missingForGroundTruth(const LabelledTarget& target);
// length = centreline arc length, radius = mean width / 2, bin =
// binForLength(length), centreline resampled densely, the fruit top (the first
// centreline point if none was placed), the cutting point. No stem is
// labelled: stem_radius_m = 0 and a zero-length stem axis, which eval reads as
// "no stem given". Throws InputError(origin, "target N: ...") for an incomplete one.
GroundTruthTarget groundTruthTargetFromLabel(const LabelledTarget& target, int id, const std::string& origin,
                                             const DerivationParams& params = {});
// Targets marked "peduncle not visible" are left out of the ground truth.
bool isGroundTruthTarget(const LabelledTarget& target);
GroundTruth groundTruthFromLabels(const CaptureLabels& labels, const std::string& origin,
                                  const DerivationParams& params = {});
// A `*.labels.json` (derived) or a `*.gt.json` (docs/format.md "Ground truth"),
// by name; InputError otherwise.
GroundTruth loadGroundTruthOrLabels(const std::string& file, const DerivationParams& params = {});

double polylineLength(const std::vector<Eigen::Vector3d>& polyline);
// Keeps every vertex and inserts evenly spaced points so no gap exceeds `spacing`.
std::vector<Eigen::Vector3d> resamplePolyline(const std::vector<Eigen::Vector3d>& polyline, double spacing);

// --- Edits ---------------------------------------------------------------
// A handle on one labelled point: the target, what the point is, and for a
// centreline point its position (`item`), for a width end the measurement
// (`item`) and which end (`end` 0 = a, 1 = b).
enum class PointRole : std::uint8_t { FruitTop, Centerline, WidthEnd, CuttingPoint };
struct PointRef {
  int target = -1;
  PointRole role = PointRole::FruitTop;
  int item = 0;
  int end = 0;
};
const LabelPoint* findPoint(const CaptureLabels& labels, const PointRef& ref);  // nullptr if absent
const char* pointRoleName(PointRole role);  // "fruit top", "centerline point", ... (undo history, status lines)

namespace edits {
struct AddTarget {
  LabelledTarget target;
  int at = -1;
};  // -1: append
struct DeleteTarget {
  int target = -1;
};
struct ReplaceTarget {
  int target = -1;
  LabelledTarget value;
};  // relabel / accept a detection
struct SetPoint {
  PointRef ref;
  std::optional<LabelPoint> point;
};  // place or move; nullopt clears a fruit top / cutting point
struct InsertCenterlinePoint {
  int target = -1;
  int at = -1;
  LabelPoint point;
};  // -1: append at the stem end
struct DeleteCenterlinePoint {
  int target = -1;
  int at = -1;
};
struct AddWidth {
  int target = -1;
  int at = -1;
  WidthMeasurement width;
};  // -1: append
struct DeleteWidth {
  int target = -1;
  int at = -1;
};
struct SetNote {
  int target = -1;
  std::string note;
};
struct SetPeduncleVisible {
  int target = -1;
  bool visible = true;
};
struct SetSamples {
  std::vector<std::pair<std::uint32_t, SampleClass>> changes;
};  // None removes
struct SetUp {
  std::optional<Eigen::Vector3d> up;
};
}  // namespace edits

using Edit =
    std::variant<edits::AddTarget, edits::DeleteTarget, edits::ReplaceTarget, edits::SetPoint,
                 edits::InsertCenterlinePoint, edits::DeleteCenterlinePoint, edits::AddWidth, edits::DeleteWidth,
                 edits::SetNote, edits::SetSamples, edits::SetUp, edits::SetPeduncleVisible>;

// Applies `edit` and returns the edit that undoes it. Throws
// std::invalid_argument, leaving `labels` unchanged, if the edit does not fit.
Edit applyEdit(CaptureLabels& labels, const Edit& edit);
std::string describeEdit(const Edit& edit);  // "add width", for Undo/Redo menus
// The edit that removes the point `ref` names (a width end removes its pair).
Edit deletePointEdit(const PointRef& ref);
edits::SetSamples setSamplesEdit(const std::vector<std::uint32_t>& indices, SampleClass c);

// --- Document: labels + undo/redo + autosave + recovery journal -------------
struct DocumentOptions {
  bool journal_every_edit = true;  // rewrite the recovery journal (atomically) after each edit
  int autosave_every_edits = 10;   // write the labels file after this many unsaved edits; 0 = only save()
  int max_undo = 1000;             // oldest undo steps are dropped beyond this
};

class AnnotationDocument {
 public:
  // Opens `labels_file`, or starts empty labels for `capture_name` if it does
  // not exist. `point_count` (>= 0) is the capture's size: it is recorded in
  // the labels and every index is checked against it (InputError). A
  // recovery journal beside the file wins and marks the document recovered
  // and dirty. A broken labels file throws InputError; a broken journal is
  // ignored (left on disk) and reported in recoveryNote().
  static AnnotationDocument open(const std::string& labels_file, const std::string& capture_name = "",
                                 std::int64_t point_count = -1, const DocumentOptions& options = {});
  // labelsPathForCapture(capture_file), capture name = its file name.
  static AnnotationDocument openForCapture(const std::string& capture_file, std::int64_t point_count = -1,
                                           const DocumentOptions& options = {});

  const CaptureLabels& labels() const { return labels_; }
  const std::string& labelsFile() const { return file_; }
  std::string recoveryFile() const { return recoveryPathForLabels(file_); }

  void apply(const Edit& edit);  // std::invalid_argument if it does not fit (nothing changes)
  bool undo();                   // false if nothing to undo
  bool redo();
  bool canUndo() const { return !undo_.empty(); }
  bool canRedo() const { return !redo_.empty(); }
  std::string undoDescription() const { return undo_.empty() ? "" : undo_.back().what; }
  std::string redoDescription() const { return redo_.empty() ? "" : redo_.back().what; }

  bool dirty() const { return revision_ != saved_revision_; }
  void save();             // labels file (atomic), then drops the journal; throws InputError
  void discardRecovery();  // back to the labels file on disk, journal deleted, history cleared
  bool recovered() const { return recovered_; }
  const std::string& recoveryNote() const { return recovery_note_; }
  // Last autosave / journal failure ("" if none); edits stay in memory.
  const std::string& persistError() const { return persist_error_; }

 private:
  struct Step {
    Edit edit;               // applying it moves to the other state
    std::uint64_t revision;  // the revision that state has
    std::string what;        // describeEdit of the user's edit
  };
  AnnotationDocument() = default;
  void loadFromDisk();
  void afterChange();

  std::string file_, capture_name_;
  std::int64_t point_count_ = -1;
  CaptureLabels labels_;
  DocumentOptions options_;
  std::vector<Step> undo_, redo_;
  std::uint64_t revision_ = 0, saved_revision_ = 0, next_revision_ = 1;
  int edits_since_save_ = 0;
  bool recovered_ = false;
  std::string recovery_note_, persist_error_;
};

}  // namespace cutpoint
