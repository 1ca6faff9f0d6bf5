// The edit model of annotation.h: every edit returns its inverse, so undo and
// redo are the same operation; the document adds history, the dirty flag,
// autosave and the recovery journal.
#include <algorithm>
#include <filesystem>
#include <stdexcept>
#include <type_traits>

#include "cutpoint/io/atomic_file.h"
#include "cutpoint/io/errors.h"
#include "cutpoint/labels/annotation.h"

namespace cutpoint {
namespace fs = std::filesystem;

namespace {

[[noreturn]] void misfit(const std::string& why) { throw std::invalid_argument(why); }

LabelledTarget& targetAt(CaptureLabels& labels, int t) {
  if (t < 0 || t >= static_cast<int>(labels.targets.size())) misfit("there is no target " + std::to_string(t));
  return labels.targets[t];
}

// -1 means "at the end"; anything else must lie in [0, size] (insert) or [0, size) (access).
int insertPosition(int at, std::size_t size) {
  if (at == -1) return static_cast<int>(size);
  if (at < 0 || at > static_cast<int>(size)) misfit("position " + std::to_string(at) + " is out of range");
  return at;
}
int existingPosition(int at, std::size_t size, const char* what) {
  if (at < 0 || at >= static_cast<int>(size)) misfit(std::string("there is no ") + what + " " + std::to_string(at));
  return at;
}

void checkPoint(const CaptureLabels& labels, const LabelPoint& p) {
  if (!p.position.allFinite()) misfit("a point is not finite");
  if (p.index < -1) misfit("a point has a negative index");
  if (labels.point_count >= 0 && p.index >= labels.point_count) misfit("a point index is beyond the capture");
}
void checkTarget(const CaptureLabels& labels, const LabelledTarget& t) {
  if (t.fruit_top) checkPoint(labels, *t.fruit_top);
  if (t.cutting_point) checkPoint(labels, *t.cutting_point);
  for (const auto& p : t.centerline) checkPoint(labels, p);
  for (const auto& w : t.widths) {
    checkPoint(labels, w.a);
    checkPoint(labels, w.b);
  }
}

struct Applier {
  CaptureLabels& labels;

  Edit operator()(const edits::AddTarget& e) {
    checkTarget(labels, e.target);
    const int at = insertPosition(e.at, labels.targets.size());
    labels.targets.insert(labels.targets.begin() + at, e.target);
    return edits::DeleteTarget{at};
  }
  Edit operator()(const edits::DeleteTarget& e) {
    LabelledTarget old = targetAt(labels, e.target);
    labels.targets.erase(labels.targets.begin() + e.target);
    return edits::AddTarget{std::move(old), e.target};
  }
  Edit operator()(const edits::ReplaceTarget& e) {
    LabelledTarget& t = targetAt(labels, e.target);
    checkTarget(labels, e.value);
    LabelledTarget old = t;
    t = e.value;
    return edits::ReplaceTarget{e.target, std::move(old)};
  }
  Edit operator()(const edits::SetPoint& e) {
    LabelledTarget& t = targetAt(labels, e.ref.target);
    if (e.point) checkPoint(labels, *e.point);
    auto requirePoint = [&] {
      if (!e.point) misfit("a centerline point or width end cannot be cleared; delete it instead");
    };
    switch (e.ref.role) {
      case PointRole::FruitTop:
      case PointRole::CuttingPoint: {
        auto& slot = e.ref.role == PointRole::FruitTop ? t.fruit_top : t.cutting_point;
        auto old = slot;
        slot = e.point;
        return edits::SetPoint{e.ref, old};
      }
      case PointRole::Centerline: {
        requirePoint();
        LabelPoint& p = t.centerline[existingPosition(e.ref.item, t.centerline.size(), "centerline point")];
        const LabelPoint old = p;
        p = *e.point;
        return edits::SetPoint{e.ref, old};
      }
      case PointRole::WidthEnd: {
        requirePoint();
        if (e.ref.end != 0 && e.ref.end != 1) misfit("a width end is 0 or 1");
        WidthMeasurement& w = t.widths[existingPosition(e.ref.item, t.widths.size(), "width")];
        LabelPoint& p = e.ref.end == 0 ? w.a : w.b;
        const LabelPoint old = p;
        p = *e.point;
        return edits::SetPoint{e.ref, old};
      }
    }
    misfit("unknown point role");
  }
  Edit operator()(const edits::InsertCenterlinePoint& e) {
    LabelledTarget& t = targetAt(labels, e.target);
    checkPoint(labels, e.point);
    const int at = insertPosition(e.at, t.centerline.size());
    t.centerline.insert(t.centerline.begin() + at, e.point);
    return edits::DeleteCenterlinePoint{e.target, at};
  }
  Edit operator()(const edits::DeleteCenterlinePoint& e) {
    LabelledTarget& t = targetAt(labels, e.target);
    const int at = existingPosition(e.at, t.centerline.size(), "centerline point");
    const LabelPoint old = t.centerline[at];
    t.centerline.erase(t.centerline.begin() + at);
    return edits::InsertCenterlinePoint{e.target, at, old};
  }
  Edit operator()(const edits::AddWidth& e) {
    LabelledTarget& t = targetAt(labels, e.target);
    checkPoint(labels, e.width.a);
    checkPoint(labels, e.width.b);
    const int at = insertPosition(e.at, t.widths.size());
    t.widths.insert(t.widths.begin() + at, e.width);
    return edits::DeleteWidth{e.target, at};
  }
  Edit operator()(const edits::DeleteWidth& e) {
    LabelledTarget& t = targetAt(labels, e.target);
    const int at = existingPosition(e.at, t.widths.size(), "width");
    const WidthMeasurement old = t.widths[at];
    t.widths.erase(t.widths.begin() + at);
    return edits::AddWidth{e.target, at, old};
  }
  Edit operator()(const edits::SetNote& e) {
    LabelledTarget& t = targetAt(labels, e.target);
    std::string old = t.note;
    t.note = e.note;
    return edits::SetNote{e.target, std::move(old)};
  }
  Edit operator()(const edits::SetPeduncleVisible& e) {
    LabelledTarget& t = targetAt(labels, e.target);
    const bool old = t.peduncle_visible;
    t.peduncle_visible = e.visible;
    return edits::SetPeduncleVisible{e.target, old};
  }
  Edit operator()(const edits::SetSamples& e) {
    for (const auto& [index, cls] : e.changes) {
      if (labels.point_count >= 0 && static_cast<std::int64_t>(index) >= labels.point_count)
        misfit("colour sample index " + std::to_string(index) + " is beyond the capture");
      if (cls != SampleClass::None && cls != SampleClass::Tomato && cls != SampleClass::Background)
        misfit("unknown sample class");
    }
    // Undo restores in reverse order, so an index listed twice comes back right.
    edits::SetSamples inverse;
    inverse.changes.reserve(e.changes.size());
    for (const auto& [index, cls] : e.changes) {
      inverse.changes.emplace_back(index, labels.sampleClass(index));
      if (cls == SampleClass::None)
        labels.color_samples.erase(index);
      else
        labels.color_samples[index] = cls;
    }
    std::reverse(inverse.changes.begin(), inverse.changes.end());
    return inverse;
  }
  Edit operator()(const edits::SetUp& e) {
    if (e.up && (!e.up->allFinite() || e.up->norm() == 0.0)) misfit("'up' must be a finite non-zero vector");
    auto old = labels.up;
    labels.up = e.up;
    return edits::SetUp{old};
  }
};

}  // namespace

const char* pointRoleName(PointRole r) {
  switch (r) {
    case PointRole::FruitTop:
      return "fruit top";
    case PointRole::Centerline:
      return "centerline point";
    case PointRole::WidthEnd:
      return "width end";
    case PointRole::CuttingPoint:
      return "cutting point";
  }
  return "point";
}

const LabelPoint* findPoint(const CaptureLabels& labels, const PointRef& ref) {
  if (ref.target < 0 || ref.target >= static_cast<int>(labels.targets.size())) return nullptr;
  const LabelledTarget& t = labels.targets[ref.target];
  switch (ref.role) {
    case PointRole::FruitTop:
      return t.fruit_top ? &*t.fruit_top : nullptr;
    case PointRole::CuttingPoint:
      return t.cutting_point ? &*t.cutting_point : nullptr;
    case PointRole::Centerline:
      return ref.item >= 0 && ref.item < static_cast<int>(t.centerline.size()) ? &t.centerline[ref.item] : nullptr;
    case PointRole::WidthEnd:
      if (ref.item < 0 || ref.item >= static_cast<int>(t.widths.size()) || (ref.end != 0 && ref.end != 1))
        return nullptr;
      return ref.end == 0 ? &t.widths[ref.item].a : &t.widths[ref.item].b;
  }
  return nullptr;
}

Edit applyEdit(CaptureLabels& labels, const Edit& edit) { return std::visit(Applier{labels}, edit); }

std::string describeEdit(const Edit& edit) {
  return std::visit(
      [](const auto& e) -> std::string {
        using T = std::decay_t<decltype(e)>;
        if constexpr (std::is_same_v<T, edits::AddTarget>) return "add target";
        if constexpr (std::is_same_v<T, edits::DeleteTarget>) return "delete target";
        if constexpr (std::is_same_v<T, edits::ReplaceTarget>) return "relabel target";
        if constexpr (std::is_same_v<T, edits::SetPoint>)
          return std::string(e.point ? "place " : "clear ") + pointRoleName(e.ref.role);
        if constexpr (std::is_same_v<T, edits::InsertCenterlinePoint>) return "add centerline point";
        if constexpr (std::is_same_v<T, edits::DeleteCenterlinePoint>) return "delete centerline point";
        if constexpr (std::is_same_v<T, edits::AddWidth>) return "add width";
        if constexpr (std::is_same_v<T, edits::DeleteWidth>) return "delete width";
        if constexpr (std::is_same_v<T, edits::SetNote>) return "edit note";
        if constexpr (std::is_same_v<T, edits::SetPeduncleVisible>)
          return e.visible ? "peduncle visible" : "peduncle not visible";
        if constexpr (std::is_same_v<T, edits::SetSamples>)
          return "colour samples (" + std::to_string(e.changes.size()) + " points)";
        if constexpr (std::is_same_v<T, edits::SetUp>) return "set up direction";
        return "edit";
      },
      edit);
}

Edit deletePointEdit(const PointRef& ref) {
  switch (ref.role) {
    case PointRole::FruitTop:
    case PointRole::CuttingPoint:
      return edits::SetPoint{ref, std::nullopt};
    case PointRole::Centerline:
      return edits::DeleteCenterlinePoint{ref.target, ref.item};
    case PointRole::WidthEnd:
      return edits::DeleteWidth{ref.target, ref.item};
  }
  misfit("unknown point role");
}

edits::SetSamples setSamplesEdit(const std::vector<std::uint32_t>& indices, SampleClass c) {
  edits::SetSamples e;
  e.changes.reserve(indices.size());
  for (std::uint32_t i : indices) e.changes.emplace_back(i, c);
  return e;
}

// --- document -----------------------------------------------------------------

AnnotationDocument AnnotationDocument::open(const std::string& labels_file, const std::string& capture_name,
                                            std::int64_t point_count, const DocumentOptions& options) {
  AnnotationDocument doc;
  doc.file_ = labels_file;
  doc.capture_name_ = capture_name;
  doc.point_count_ = point_count;
  doc.options_ = options;
  doc.loadFromDisk();

  const std::string journal = doc.recoveryFile();
  std::error_code ec;
  if (fs::exists(journal, ec)) {
    try {
      CaptureLabels recovered = loadLabels(journal);
      if (point_count >= 0) {
        if (recovered.point_count < 0) recovered.point_count = point_count;
        validateLabels(recovered, journal);
        if (recovered.point_count != point_count) throw InputError(journal, "was made for a capture of another size");
      }
      if (recovered != doc.labels_) {
        doc.labels_ = std::move(recovered);
        doc.revision_ = doc.next_revision_++;  // unsaved: differs from the file
        doc.recovered_ = true;
        doc.recovery_note_ = "recovered unsaved edits from " + journal;
      } else {
        fs::remove(journal, ec);  // a crash between save and journal removal
      }
    } catch (const InputError& e) {
      doc.recovery_note_ = std::string("ignored a broken recovery journal: ") + e.what();
    }
  }
  return doc;
}

AnnotationDocument AnnotationDocument::openForCapture(const std::string& capture_file, std::int64_t point_count,
                                                      const DocumentOptions& options) {
  return open(labelsPathForCapture(capture_file), fs::path(capture_file).filename().string(), point_count, options);
}

void AnnotationDocument::loadFromDisk() {
  std::error_code ec;
  if (fs::exists(file_, ec)) {
    labels_ = loadLabels(file_);
  } else {
    labels_ = CaptureLabels{};
    labels_.capture = capture_name_;
  }
  if (point_count_ >= 0) {
    if (labels_.point_count >= 0 && labels_.point_count != point_count_)
      throw InputError(file_, "labels were made on a capture of " + std::to_string(labels_.point_count) +
                                  " points, the capture has " + std::to_string(point_count_));
    labels_.point_count = point_count_;
    validateLabels(labels_, file_);
  }
  undo_.clear();
  redo_.clear();
  revision_ = saved_revision_ = next_revision_++;
  edits_since_save_ = 0;
}

void AnnotationDocument::apply(const Edit& edit) {
  Edit inverse = applyEdit(labels_, edit);  // throws before changing anything
  undo_.push_back({std::move(inverse), revision_, describeEdit(edit)});
  if (options_.max_undo > 0 && static_cast<int>(undo_.size()) > options_.max_undo) undo_.erase(undo_.begin());
  redo_.clear();
  revision_ = next_revision_++;
  afterChange();
}

bool AnnotationDocument::undo() {
  if (undo_.empty()) return false;
  Step step = std::move(undo_.back());
  undo_.pop_back();
  Edit forward = applyEdit(labels_, step.edit);
  redo_.push_back({std::move(forward), revision_, step.what});
  revision_ = step.revision;
  afterChange();
  return true;
}

bool AnnotationDocument::redo() {
  if (redo_.empty()) return false;
  Step step = std::move(redo_.back());
  redo_.pop_back();
  Edit backward = applyEdit(labels_, step.edit);
  undo_.push_back({std::move(backward), revision_, step.what});
  revision_ = step.revision;
  afterChange();
  return true;
}

void AnnotationDocument::afterChange() {
  std::error_code ec;
  if (!dirty()) {  // back at the saved state: nothing to recover
    fs::remove(recoveryFile(), ec);
    edits_since_save_ = 0;
    persist_error_.clear();
    return;
  }
  ++edits_since_save_;
  try {
    if (options_.autosave_every_edits > 0 && edits_since_save_ >= options_.autosave_every_edits) {
      save();
    } else if (options_.journal_every_edit) {
      writeFileAtomic(recoveryFile(), labelsToJsonText(labels_));
      persist_error_.clear();
    }
  } catch (const InputError& e) {
    persist_error_ = e.what();
  }
}

void AnnotationDocument::save() {
  saveLabels(labels_, file_);
  saved_revision_ = revision_;
  edits_since_save_ = 0;
  recovered_ = false;
  persist_error_.clear();
  std::error_code ec;
  fs::remove(recoveryFile(), ec);
}

void AnnotationDocument::discardRecovery() {
  std::error_code ec;
  fs::remove(recoveryFile(), ec);
  recovered_ = false;
  recovery_note_.clear();
  loadFromDisk();
}

}  // namespace cutpoint
