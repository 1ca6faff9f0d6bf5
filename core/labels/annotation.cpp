// Labels: the data model, its file and its derivation to ground truth
// (docs/format.md "Ground truth").
// The edit model lives in annotation_document.cpp.
#include "cutpoint/labels/annotation.h"

#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>

#include "cutpoint/io/atomic_file.h"
#include "cutpoint/io/cloud_io.h"
#include "cutpoint/io/errors.h"
#include "cutpoint/io/json_file.h"

namespace cutpoint {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

Eigen::Vector3d parseVec3(const json& j, const std::string& origin, const std::string& what) {
  if (!j.is_array() || j.size() != 3) throw InputError(origin, what + " must be [x, y, z]");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    if (!j[i].is_number()) throw InputError(origin, what + " must be [x, y, z] numbers");
    v[i] = j[i].get<double>();
  }
  if (!v.allFinite()) throw InputError(origin, what + " is not finite");
  return v;
}

json vec3Json(const Eigen::Vector3d& v) { return jsonArray(v); }

LabelPoint parsePoint(const json& j, const std::string& origin, const std::string& what) {
  if (!j.is_object() || !j.contains("xyz")) throw InputError(origin, what + " must be an object {\"xyz\": [x, y, z]}");
  LabelPoint p;
  p.position = parseVec3(j["xyz"], origin, what + " xyz");
  if (auto it = j.find("index"); it != j.end() && !it->is_null()) {
    if (!it->is_number_integer() || it->get<std::int64_t>() < 0)
      throw InputError(origin, what + " index must be a non-negative integer");
    p.index = it->get<std::int64_t>();
  }
  if (auto it = j.find("estimated"); it != j.end() && !it->is_null()) {
    if (!it->is_boolean()) throw InputError(origin, what + " estimated must be true or false");
    p.estimated = it->get<bool>();
  }
  return p;
}

json pointJson(const LabelPoint& p) {
  json j{{"xyz", vec3Json(p.position)}};
  if (p.index >= 0) j["index"] = p.index;
  if (p.estimated) j["estimated"] = true;
  return j;
}

std::optional<LabelPoint> optionalPoint(const json& t, const char* key, const std::string& origin,
                                        const std::string& what) {
  auto it = t.find(key);
  if (it == t.end() || it->is_null()) return std::nullopt;
  return parsePoint(*it, origin, what);
}

void readSampleList(const json& cs, const char* key, SampleClass c, CaptureLabels& labels, const std::string& origin) {
  auto it = cs.find(key);
  if (it == cs.end()) return;
  if (!it->is_array()) throw InputError(origin, std::string("colour_samples.") + key + " must be an array");
  for (const json& v : *it) {
    if (!v.is_number_integer() || v.get<std::int64_t>() < 0 ||
        v.get<std::int64_t>() > std::numeric_limits<std::uint32_t>::max())
      throw InputError(origin, std::string("colour_samples.") + key + " holds a value that is not a point index");
    const auto index = static_cast<std::uint32_t>(v.get<std::int64_t>());
    auto [pos, inserted] = labels.color_samples.emplace(index, c);
    if (!inserted && pos->second != c)
      throw InputError(origin, "point " + std::to_string(index) + " is both a tomato and a background sample");
  }
}

}  // namespace

// --- model ------------------------------------------------------------------

double LabelledTarget::length() const {
  double sum = 0;
  for (std::size_t i = 1; i < centerline.size(); ++i)
    sum += (centerline[i].position - centerline[i - 1].position).norm();
  return sum;
}

std::optional<double> LabelledTarget::meanWidth() const {
  if (widths.empty()) return std::nullopt;
  double sum = 0;
  for (const auto& w : widths) sum += w.width();
  return sum / static_cast<double>(widths.size());
}

bool LabelledTarget::operator==(const LabelledTarget& o) const {
  return fruit_top == o.fruit_top && centerline == o.centerline && widths == o.widths &&
         cutting_point == o.cutting_point && note == o.note && peduncle_visible == o.peduncle_visible;
}

SampleClass CaptureLabels::sampleClass(std::uint32_t index) const {
  auto it = color_samples.find(index);
  return it == color_samples.end() ? SampleClass::None : it->second;
}

std::size_t CaptureLabels::countSamples(SampleClass c) const {
  std::size_t n = 0;
  for (const auto& [index, cls] : color_samples) n += cls == c ? 1 : 0;
  return n;
}

bool CaptureLabels::operator==(const CaptureLabels& o) const {
  return capture == o.capture && up == o.up && point_count == o.point_count && targets == o.targets &&
         color_samples == o.color_samples;
}

// --- files ------------------------------------------------------------------

std::string labelsPathForCapture(const std::string& capture_file) {
  return (fs::path(capture_file).parent_path() / (captureStem(capture_file) + ".labels.json")).string();
}

std::string recoveryPathForLabels(const std::string& labels_file) {
  const fs::path p(labels_file);
  std::string name = p.filename().string();
  if (endsWith(name, ".labels.json")) name = name.substr(0, name.size() - std::string(".labels.json").size());
  return (p.parent_path() / ("." + name + ".labels.recovery.json")).string();
}

bool isLabelsFile(const std::string& file) {
  const std::string name = fs::path(file).filename().string();
  return !name.empty() && name[0] != '.' && endsWith(name, ".labels.json");
}

bool isGroundTruthFile(const std::string& file) {
  const std::string name = fs::path(file).filename().string();
  return !name.empty() && name[0] != '.' && endsWith(name, ".gt.json");
}

std::string labelsCapturePath(const CaptureLabels& labels, const std::string& labels_file) {
  const fs::path capture(labels.capture);
  if (capture.is_absolute()) return labels.capture;
  return (fs::path(labels_file).parent_path() / capture).string();
}

void validateLabels(const CaptureLabels& labels, const std::string& origin) {
  auto checkPoint = [&](const LabelPoint& p, const std::string& what) {
    if (!p.position.allFinite()) throw InputError(origin, what + " is not finite");
    if (p.index < -1) throw InputError(origin, what + " has a negative point index");
    if (labels.point_count >= 0 && p.index >= labels.point_count)
      throw InputError(origin, what + " index " + std::to_string(p.index) + " is beyond the capture's " +
                                   std::to_string(labels.point_count) + " points");
  };
  if (labels.up && (!labels.up->allFinite() || labels.up->norm() == 0.0))
    throw InputError(origin, "'up' must be a finite non-zero vector");
  for (std::size_t t = 0; t < labels.targets.size(); ++t) {
    const auto& target = labels.targets[t];
    const std::string name = "target " + std::to_string(t);
    if (target.fruit_top) checkPoint(*target.fruit_top, name + " fruit_top");
    if (target.cutting_point) checkPoint(*target.cutting_point, name + " cutting_point");
    for (const auto& p : target.centerline) checkPoint(p, name + " centerline point");
    for (const auto& w : target.widths) {
      checkPoint(w.a, name + " width end");
      checkPoint(w.b, name + " width end");
    }
  }
  for (const auto& [index, cls] : labels.color_samples) {
    if (cls == SampleClass::None) throw InputError(origin, "internal: a colour sample without a class");
    if (labels.point_count >= 0 && static_cast<std::int64_t>(index) >= labels.point_count)
      throw InputError(origin, "colour sample index " + std::to_string(index) + " is beyond the capture's " +
                                   std::to_string(labels.point_count) + " points");
  }
}

void checkLabelsAgainstCloud(const CaptureLabels& labels, const Cloud& cloud, const std::string& origin) {
  const auto n = static_cast<std::int64_t>(cloud.size());
  if (labels.point_count >= 0 && labels.point_count != n)
    throw InputError(origin, "labels were made on a capture of " + std::to_string(labels.point_count) +
                                 " points, but " + cloud.source + " has " + std::to_string(n));
  CaptureLabels copy = labels;
  copy.point_count = n;
  validateLabels(copy, origin);
}

CaptureLabels labelsFromJsonText(const std::string& text, const std::string& origin) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw InputError(origin, std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object()) throw InputError(origin, "a labels file must be a JSON object");
  const auto schema = j.find("schema");
  if (schema == j.end() || !schema->is_string() || schema->get<std::string>() != kLabelsSchema)
    throw InputError(origin, std::string("not a labels file (missing \"schema\": \"") + kLabelsSchema + "\")");
  auto version = j.find("version");
  if (version == j.end() || !version->is_number_integer()) throw InputError(origin, "missing integer 'version'");
  if (version->is_number_unsigned() ? version->get<std::uint64_t>() > kLabelsVersion
                                    : version->get<std::int64_t>() > kLabelsVersion)
    throw InputError(origin, "labels version " + version->dump() + " is newer than this cutpoint reads (" +
                                 std::to_string(kLabelsVersion) + ")");
  if (version->get<std::int64_t>() < 1) throw InputError(origin, "invalid labels version");

  CaptureLabels labels;
  if (auto it = j.find("capture"); it != j.end()) {
    if (!it->is_string()) throw InputError(origin, "'capture' must be a file name");
    labels.capture = it->get<std::string>();
  }
  if (auto it = j.find("up"); it != j.end() && !it->is_null()) labels.up = parseVec3(*it, origin, "'up'");
  if (auto it = j.find("point_count"); it != j.end() && !it->is_null()) {
    if (!it->is_number_integer() || it->get<std::int64_t>() < 1)
      throw InputError(origin, "'point_count' must be a positive integer");
    labels.point_count = it->get<std::int64_t>();
  }
  auto targets = j.find("targets");
  if (targets != j.end()) {
    if (!targets->is_array()) throw InputError(origin, "'targets' must be an array");
    for (std::size_t t = 0; t < targets->size(); ++t) {
      const json& tj = (*targets)[t];
      const std::string name = "target " + std::to_string(t);
      if (!tj.is_object()) throw InputError(origin, name + " must be an object");
      LabelledTarget target;
      target.fruit_top = optionalPoint(tj, "fruit_top", origin, name + " fruit_top");
      target.cutting_point = optionalPoint(tj, "cutting_point", origin, name + " cutting_point");
      if (auto it = tj.find("centerline"); it != tj.end()) {
        if (!it->is_array()) throw InputError(origin, name + " centerline must be an array");
        for (const json& p : *it) target.centerline.push_back(parsePoint(p, origin, name + " centerline point"));
      }
      if (auto it = tj.find("widths"); it != tj.end()) {
        if (!it->is_array()) throw InputError(origin, name + " widths must be an array");
        for (const json& w : *it) {
          if (!w.is_object() || !w.contains("a") || !w.contains("b"))
            throw InputError(origin, name + " width must be {\"a\": point, \"b\": point}");
          target.widths.push_back(
              {parsePoint(w["a"], origin, name + " width end"), parsePoint(w["b"], origin, name + " width end")});
        }
      }
      if (auto it = tj.find("note"); it != tj.end() && !it->is_null()) {
        if (!it->is_string()) throw InputError(origin, name + " note must be a string");
        target.note = it->get<std::string>();
      }
      if (auto it = tj.find("peduncle_visible"); it != tj.end() && !it->is_null()) {
        if (!it->is_boolean()) throw InputError(origin, name + " peduncle_visible must be true or false");
        target.peduncle_visible = it->get<bool>();
      }
      labels.targets.push_back(std::move(target));
    }
  }
  if (auto it = j.find("colour_samples"); it != j.end() && !it->is_null()) {
    if (!it->is_object())
      throw InputError(origin, "'colour_samples' must be {\"tomato\": [...], \"background\": [...]}");
    readSampleList(*it, "tomato", SampleClass::Tomato, labels, origin);
    readSampleList(*it, "background", SampleClass::Background, labels, origin);
  }
  validateLabels(labels, origin);
  return labels;
}

std::string labelsToJsonText(const CaptureLabels& labels) {
  json targets = json::array();
  for (const auto& t : labels.targets) {
    json tj = json::object();
    if (t.fruit_top) tj["fruit_top"] = pointJson(*t.fruit_top);
    json cl = json::array();
    for (const auto& p : t.centerline) cl.push_back(pointJson(p));
    tj["centerline"] = cl;
    json widths = json::array();
    for (const auto& w : t.widths) widths.push_back({{"a", pointJson(w.a)}, {"b", pointJson(w.b)}});
    tj["widths"] = widths;
    if (t.cutting_point) tj["cutting_point"] = pointJson(*t.cutting_point);
    tj["note"] = t.note;
    if (!t.peduncle_visible) tj["peduncle_visible"] = false;
    targets.push_back(std::move(tj));
  }
  json tomato = json::array(), background = json::array();
  for (const auto& [index, cls] : labels.color_samples)
    (cls == SampleClass::Tomato ? tomato : background).push_back(index);
  json j{{"schema", kLabelsSchema}, {"version", kLabelsVersion}, {"capture", labels.capture}};
  if (labels.up) j["up"] = vec3Json(*labels.up);
  if (labels.point_count >= 0) j["point_count"] = labels.point_count;
  j["targets"] = targets;
  j["colour_samples"] = {{"tomato", tomato}, {"background", background}};
  return dumpJson(j, 1);
}

CaptureLabels loadLabels(const std::string& file) { return labelsFromJsonText(readFileText(file), file); }

void saveLabels(const CaptureLabels& labels, const std::string& file) {
  validateLabels(labels, file);
  writeFileAtomic(file, labelsToJsonText(labels));
}

// --- ground truth -------------------------------------------------------------

double polylineLength(const std::vector<Eigen::Vector3d>& polyline) {
  double sum = 0;
  for (std::size_t i = 1; i < polyline.size(); ++i) sum += (polyline[i] - polyline[i - 1]).norm();
  return sum;
}

constexpr int kMaxResampleSteps = 1'000'000;  // per segment
constexpr double kMaxCenterlineLength = 2.0;  // metres: the detector's whole max_range

std::vector<Eigen::Vector3d> resamplePolyline(const std::vector<Eigen::Vector3d>& polyline, double spacing) {
  if (polyline.size() < 2 || !(spacing > 0)) return polyline;
  std::vector<Eigen::Vector3d> out{polyline.front()};
  for (std::size_t i = 1; i < polyline.size(); ++i) {
    const Eigen::Vector3d a = polyline[i - 1], b = polyline[i];
    // Bounded before the cast: the step count of a huge segment (1e308 m)
    // does not fit an int; callers reject such labels first, but this
    // function stays defined on any input.
    const double n = std::ceil((b - a).norm() / spacing);
    const int steps = n >= kMaxResampleSteps ? kMaxResampleSteps : std::max(1, static_cast<int>(n));
    for (int s = 1; s <= steps; ++s) out.push_back(a + (b - a) * (static_cast<double>(s) / steps));
  }
  return out;
}

bool isGroundTruthTarget(const LabelledTarget& target) { return target.peduncle_visible; }

std::string missingForGroundTruth(const LabelledTarget& target) {
  std::string missing;
  if (!target.peduncle_visible) return "";  // nothing to cut: complete as labelled
  auto add = [&](const char* what) { missing += (missing.empty() ? "" : ", ") + std::string(what); };
  if (target.centerline.size() < 2) add("a centerline of at least 2 points");
  if (target.widths.empty()) add("a width measurement");
  if (!target.cutting_point) add("a cutting point");
  if (missing.empty() && !(target.length() > 0)) add("a centerline of non-zero length");
  if (missing.empty() && !(*target.meanWidth() > 0)) add("a width above zero");
  return missing;
}

GroundTruthTarget groundTruthTargetFromLabel(const LabelledTarget& target, int id, const std::string& origin,
                                             const DerivationParams& params) {
  if (!target.peduncle_visible)
    throw InputError(origin, "target " + std::to_string(id) + " is marked 'peduncle not visible': no ground truth");
  if (const std::string missing = missingForGroundTruth(target); !missing.empty())
    throw InputError(origin, "target " + std::to_string(id) + " is not complete: it needs " + missing);
  GroundTruthTarget g;
  g.id = id;
  std::vector<Eigen::Vector3d> picked;
  for (const auto& p : target.centerline) picked.push_back(p.position);
  g.peduncle_length_m = polylineLength(picked);
  // Nothing on a truss is metres long: such a centreline is a unit slip.
  if (!(g.peduncle_length_m <= kMaxCenterlineLength))
    throw InputError(origin, "target " + std::to_string(id) + " centerline is " + std::to_string(g.peduncle_length_m) +
                                 " m long (labels are in metres; at most " + std::to_string(kMaxCenterlineLength) +
                                 ")");
  g.peduncle_radius_m = *target.meanWidth() / 2.0;
  g.bin = binForLength(g.peduncle_length_m);
  g.peduncle_centerline = resamplePolyline(picked, params.centerline_spacing_m);
  g.cutting_point = target.cutting_point->position;
  g.fruit_top = target.fruit_top ? target.fruit_top->position : picked.front();
  return g;
}

GroundTruth groundTruthFromLabels(const CaptureLabels& labels, const std::string& origin,
                                  const DerivationParams& params) {
  GroundTruth gt;
  gt.cloud = labels.capture;
  if (labels.up) gt.up = labels.up->normalized();
  for (std::size_t t = 0; t < labels.targets.size(); ++t)
    if (isGroundTruthTarget(labels.targets[t]))
      gt.targets.push_back(groundTruthTargetFromLabel(labels.targets[t], static_cast<int>(t), origin, params));
  return gt;
}

GroundTruth loadGroundTruthOrLabels(const std::string& file, const DerivationParams& params) {
  const std::string name = fs::path(file).filename().string();
  if (endsWith(name, ".labels.json")) return groundTruthFromLabels(loadLabels(file), file, params);
  if (endsWith(name, ".gt.json")) return loadGroundTruth(file);
  throw InputError(file, "neither a labels file (*.labels.json) nor ground truth (*.gt.json)");
}

}  // namespace cutpoint
