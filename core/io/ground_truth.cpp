#include "cutpoint/io/ground_truth.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "cutpoint/io/atomic_file.h"
#include "cutpoint/io/errors.h"
#include "cutpoint/io/json_file.h"

namespace cutpoint {
using nlohmann::json;

namespace {

Eigen::Vector3d vec3(const json& j, const std::string& file, const std::string& what) {
  if (!j.is_array() || j.size() != 3) throw InputError(file, what + " must be [x, y, z]");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    if (!j[i].is_number()) throw InputError(file, what + " must be [x, y, z]");
    v[i] = j[i].get<double>();
  }
  if (!v.allFinite()) throw InputError(file, what + " is not finite");
  return v;
}
json toJson(const Eigen::Vector3d& v) { return jsonArray(v); }

double number(const json& t, const char* key, const std::string& file, int id) {
  auto it = t.find(key);
  if (it == t.end() || !it->is_number())
    throw InputError(file, "target " + std::to_string(id) + ": missing number '" + key + "'");
  return it->get<double>();
}

}  // namespace

std::string binForLength(double length_m) {
  const double mm = length_m * 1000.0;
  // Table 1 overlaps at 23 mm and leaves 26-27 mm open; 23 counts as short,
  // the gap as medium, so every length from 11 to 42 mm has a bin.
  if (mm >= 11.0 && mm <= 23.0) return "short";
  if (mm > 23.0 && mm < 27.0) return "medium";
  if (mm >= 27.0 && mm <= 42.0) return "long";
  return "";
}

GroundTruth loadGroundTruth(const std::string& file) {
  nlohmann::json j = readJsonObject(file, "ground truth");
  GroundTruth gt;
  if (auto it = j.find("cloud"); it != j.end() && it->is_string()) gt.cloud = it->get<std::string>();
  if (auto it = j.find("up"); it != j.end()) gt.up = vec3(*it, file, "'up'");
  auto targets = j.find("targets");
  if (targets == j.end() || !targets->is_array()) throw InputError(file, "missing array 'targets'");
  int index = 0;
  for (const json& t : *targets) {
    if (!t.is_object()) throw InputError(file, "every target must be an object");
    GroundTruthTarget g;
    g.id = t.contains("id") && t["id"].is_number_integer() ? t["id"].get<int>() : index;
    if (t.contains("bin") && t["bin"].is_string()) g.bin = t["bin"].get<std::string>();
    g.peduncle_length_m = number(t, "peduncle_length_m", file, g.id);
    g.peduncle_radius_m = number(t, "peduncle_radius_m", file, g.id);
    auto cl = t.find("peduncle_centerline");
    if (cl == t.end() || !cl->is_array() || cl->size() < 2)
      throw InputError(file, "target " + std::to_string(g.id) + ": 'peduncle_centerline' needs at least 2 points");
    for (const json& p : *cl) g.peduncle_centerline.push_back(vec3(p, file, "a centerline point"));
    g.cutting_point = vec3(t.value("cutting_point", json()), file, "'cutting_point'");
    if (t.contains("fruit_center")) g.fruit_center = vec3(t["fruit_center"], file, "'fruit_center'");
    if (t.contains("fruit_radius_m")) g.fruit_radius_m = number(t, "fruit_radius_m", file, g.id);
    if (t.contains("fruit_top")) g.fruit_top = vec3(t["fruit_top"], file, "'fruit_top'");
    if (t.contains("stem_axis")) {
      const json& s = t["stem_axis"];
      if (!s.is_array() || s.size() != 2) throw InputError(file, "'stem_axis' must be two points");
      g.stem_axis = {vec3(s[0], file, "'stem_axis'"), vec3(s[1], file, "'stem_axis'")};
      g.stem_radius_m = number(t, "stem_radius_m", file, g.id);
    }
    if (g.bin.empty()) g.bin = binForLength(g.peduncle_length_m);
    gt.targets.push_back(std::move(g));
    ++index;
  }
  return gt;
}

void saveGroundTruth(const GroundTruth& gt, const std::string& file) {
  json targets = json::array();
  for (const auto& g : gt.targets) {
    json cl = json::array();
    for (const auto& p : g.peduncle_centerline) cl.push_back(toJson(p));
    targets.push_back({{"id", g.id},
                       {"bin", g.bin},
                       {"peduncle_length_m", g.peduncle_length_m},
                       {"peduncle_radius_m", g.peduncle_radius_m},
                       {"peduncle_centerline", cl},
                       {"cutting_point", toJson(g.cutting_point)},
                       {"fruit_center", toJson(g.fruit_center)},
                       {"fruit_radius_m", g.fruit_radius_m},
                       {"fruit_top", toJson(g.fruit_top)},
                       {"stem_axis", json::array({toJson(g.stem_axis.first), toJson(g.stem_axis.second)})},
                       {"stem_radius_m", g.stem_radius_m}});
  }
  json j{{"cloud", gt.cloud}, {"up", toJson(gt.up)}, {"targets", targets}};
  writeFileAtomic(file, dumpJson(j, 2));
}

}  // namespace cutpoint
