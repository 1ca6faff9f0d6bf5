// Small ImGui helpers shared by the panels.
#pragma once
#include <imgui.h>

#include <string>

#include "cutpoint/scene/scene.h"
#include "cutpoint/studio/studio_app.h"

namespace cutpoint::studio {

// Places the next window at `r`: always after a re-layout (window resized,
// "Reset layout"), else only when imgui.ini has no place for it yet.
inline void placeNextWindow(const Rect& r, bool relayout) {
  const ImGuiCond cond = relayout ? ImGuiCond_Always : ImGuiCond_FirstUseEver;
  ImGui::SetNextWindowPos(ImVec2(r.x, r.y), cond);
  ImGui::SetNextWindowSize(ImVec2(r.w, r.h), cond);
}

inline ImU32 toU32(const scene::Color& c, float alpha = 1.f) {
  return ImGui::ColorConvertFloat4ToU32(ImVec4(c.r, c.g, c.b, alpha));
}
inline ImVec4 toVec4(const scene::Color& c, float alpha = 1.f) { return ImVec4(c.r, c.g, c.b, alpha); }

// The left button this frame at (x, y), in the pixels the label tools take
// (window pixels over the 3D view, image pixels over the image panel).
inline LabelPointer leftButtonAt(double x, double y, bool hovered) {
  LabelPointer p;
  p.x = x;
  p.y = y;
  p.hovered = hovered;
  p.pressed = ImGui::IsMouseClicked(0);
  p.down = ImGui::IsMouseDown(0);
  return p;
}

inline void helpMarker(const char* text) {
  ImGui::SameLine();
  ImGui::TextDisabled("(?)");
  if (ImGui::IsItemHovered()) {
    ImGui::BeginTooltip();
    ImGui::PushTextWrapPos(ImGui::GetFontSize() * 30.f);
    ImGui::TextUnformatted(text);
    ImGui::PopTextWrapPos();
    ImGui::EndTooltip();
  }
}

}  // namespace cutpoint::studio
