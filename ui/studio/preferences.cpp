#include "cutpoint/studio/preferences.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "cutpoint/io/atomic_file.h"
#include "cutpoint/io/errors.h"

namespace cutpoint::studio {
namespace fs = std::filesystem;
using nlohmann::json;

std::string configFolder() {
  fs::path base;
  if (const char* xdg = std::getenv("XDG_CONFIG_HOME"); xdg && *xdg) {
    base = xdg;
  } else if (const char* home = std::getenv("HOME"); home && *home) {
    base = fs::path(home) / ".config";
  } else {
    base = fs::temp_directory_path();
  }
  const fs::path folder = base / "cutpoint";
  std::error_code ec;
  fs::create_directories(folder, ec);  // a read-only home only loses persistence
  return folder.string();
}

std::string preferencesFile() { return (fs::path(configFolder()) / "studio.json").string(); }
std::string imguiIniFile() { return (fs::path(configFolder()) / "imgui.ini").string(); }

namespace {
template <class T>
void readIf(const json& j, const char* key, T& out) {
  if (j.contains(key)) out = j.at(key).get<T>();
}
}  // namespace

Preferences loadPreferences(const std::string& file, std::string* warning) {
  Preferences prefs;
  std::error_code ec;
  if (!fs::exists(file, ec)) return prefs;
  try {
    const json j = json::parse(readFileText(file));
    if (!j.is_object()) throw std::runtime_error("not a JSON object");
    readIf(j, "recent_files", prefs.recent_files);
    readIf(j, "browse_folder", prefs.browse_folder);
    readIf(j, "point_size", prefs.point_size);
    readIf(j, "background", prefs.background);
    readIf(j, "window_width", prefs.window_width);
    readIf(j, "window_height", prefs.window_height);
    readIf(j, "stage", prefs.stage);
    readIf(j, "show_raw_under_layers", prefs.show_raw_under_layers);
    readIf(j, "max_recent", prefs.max_recent);
    readIf(j, "image_side_by_side", prefs.image_side_by_side);
    readIf(j, "image_tab", prefs.image_tab);
  } catch (const std::exception& e) {
    if (warning) *warning = file + ": ignored (" + e.what() + "), using defaults";
    return Preferences{};
  }
  prefs.point_size = std::clamp(prefs.point_size, 1.0f, 20.0f);
  prefs.window_width = std::clamp(prefs.window_width, 320, 8192);
  prefs.window_height = std::clamp(prefs.window_height, 240, 8192);
  prefs.max_recent = std::clamp(prefs.max_recent, 1, 100);
  return prefs;
}

void savePreferences(const Preferences& prefs, const std::string& file) {
  const json j = {{"recent_files", prefs.recent_files},
                  {"browse_folder", prefs.browse_folder},
                  {"point_size", prefs.point_size},
                  {"background", prefs.background},
                  {"window_width", prefs.window_width},
                  {"window_height", prefs.window_height},
                  {"stage", prefs.stage},
                  {"show_raw_under_layers", prefs.show_raw_under_layers},
                  {"max_recent", prefs.max_recent},
                  {"image_side_by_side", prefs.image_side_by_side},
                  {"image_tab", prefs.image_tab}};
  writeFileAtomic(file, j.dump(2) + "\n");
}

void rememberRecent(Preferences& prefs, const std::string& file) {
  std::error_code ec;
  const fs::path abs = fs::absolute(file, ec);
  const std::string key = ec ? file : abs.lexically_normal().string();
  auto& list = prefs.recent_files;
  list.erase(std::remove(list.begin(), list.end(), key), list.end());
  list.insert(list.begin(), key);
  if (static_cast<int>(list.size()) > prefs.max_recent) list.resize(prefs.max_recent);
}

}  // namespace cutpoint::studio
