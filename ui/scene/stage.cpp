#include "cutpoint/scene/stage.h"

namespace cutpoint::scene {

namespace {
struct StageInfo {
  const char* name;
  const char* title;
};
constexpr StageInfo kInfo[kStageCount] = {
    {"raw", "Raw cloud"},
    {"svm", "SVM colour labels"},
    {"sparse", "Sparse voxels"},
    {"clusters", "Tomato clusters"},
    {"expanded", "Expanded dense voxels"},
    {"slices", "Slices"},
    {"dag", "DAG nodes and edges"},
    {"paths", "Longest paths"},
    {"cut", "Cutting points"},
};
}  // namespace

const char* stageName(Stage stage) { return kInfo[stageIndex(stage)].name; }
const char* stageTitle(Stage stage) { return kInfo[stageIndex(stage)].title; }

std::optional<Stage> stageFromName(const std::string& name) {
  for (Stage s : kAllStages)
    if (name == kInfo[stageIndex(s)].name) return s;
  return std::nullopt;
}

std::string stageNameList() {
  std::string out;
  for (Stage s : kAllStages) {
    if (!out.empty()) out += ", ";
    out += stageName(s);
  }
  return out;
}

}  // namespace cutpoint::scene
