// What the studio remembers between runs: recent files, view settings and
// layer choices. Stored as JSON in the user's config folder
// ($XDG_CONFIG_HOME/cutpoint or ~/.config/cutpoint), beside imgui.ini (the
// panel layout ImGui saves itself). A broken or foreign file never stops the
// studio: it falls back to the defaults and says so once.
#pragma once
#include <array>
#include <string>
#include <vector>

namespace cutpoint::studio {

struct Preferences {
  std::vector<std::string> recent_files;  // most recent first
  std::string browse_folder;              // where the file browser was last
  float point_size = 2.0f;                // pixels
  std::array<float, 3> background{0.12f, 0.12f, 0.14f};
  int window_width = 1600, window_height = 900;
  std::string stage = "raw";
  bool show_raw_under_layers = true;  // raw cloud drawn under each stage's layer
  bool image_side_by_side = false;    // image panel beside the 3D view, else tabbed with it
  bool image_tab = false;             // tabbed: the image is the tab in front
  int max_recent = 12;
};

// Folder holding studio.json and imgui.ini; created on demand.
std::string configFolder();
std::string preferencesFile();
std::string imguiIniFile();

// Missing file: defaults. Unreadable file: defaults, and `warning` says why.
Preferences loadPreferences(const std::string& file, std::string* warning);
void savePreferences(const Preferences& prefs, const std::string& file);  // atomic

// Moves `file` to the front of the list, keeping at most max_recent entries.
void rememberRecent(Preferences& prefs, const std::string& file);

}  // namespace cutpoint::studio
