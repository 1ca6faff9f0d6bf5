#include "cutpoint/scene/stage.h"

#include <filesystem>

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

std::string captureTitle(const std::string& path) {
  const std::filesystem::path p(path);
  const std::string folder = p.parent_path().filename().string();
  const std::string file = p.filename().string();
  return folder.empty() || folder == "." || folder == ".." ? file : folder + "/" + file;
}

}  // namespace cutpoint::scene
