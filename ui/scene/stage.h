// The step bar's stages, shared by the studio, the scene builder and
// `cutpoint render`. Names are lower case and are what the command lines take.
#pragma once
#include <array>
#include <optional>
#include <string>

namespace cutpoint::scene {

enum class Stage : int { Raw = 0, Svm, Sparse, Clusters, Expanded, Slices, Dag, Paths, Cut };
constexpr int kStageCount = 9;

// Step-bar order.
constexpr std::array<Stage, kStageCount> kAllStages = {Stage::Raw,      Stage::Svm,      Stage::Sparse,
                                                       Stage::Clusters, Stage::Expanded, Stage::Slices,
                                                       Stage::Dag,      Stage::Paths,    Stage::Cut};

const char* stageName(Stage stage);                           // "raw", "svm", ...
std::optional<Stage> stageFromName(const std::string& name);  // exact lower-case name
const char* stageTitle(Stage stage);                          // "SVM colour labels", for captions
// "raw, svm, sparse, ..." for help texts and error messages.
std::string stageNameList();
inline int stageIndex(Stage stage) { return static_cast<int>(stage); }
// A capture's name for titles: its folder and file ("20230628_p5/capture.rgbd.json"),
// since field datasets keep one folder per capture with the same file names.
std::string captureTitle(const std::string& path);

}  // namespace cutpoint::scene
