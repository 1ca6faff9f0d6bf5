// The Refit window: statistics fit with histograms, the
// colour SVM with k-fold accuracy, confusion matrix and an R-G scatter at a
// blue slice with the decision boundary shaded (paper Fig. 5), and the
// before/after Table 1 of re-running detection with the refit files.
#include <imgui.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "cutpoint/studio/panel_util.h"
#include "cutpoint/studio/studio_app.h"

namespace cutpoint::studio {
namespace fs = std::filesystem;

namespace {

void copyPath(char* dst, std::size_t size, const std::string& src) { std::snprintf(dst, size, "%s", src.c_str()); }

void drawHistogram(const char* name, const Histogram& h) {
  std::vector<float> values(h.counts.begin(), h.counts.end());
  const float top = values.empty() ? 1.f : *std::max_element(values.begin(), values.end());
  ImGui::PushStyleColor(ImGuiCol_PlotHistogram, ImVec4(kRefitHistogramColor[0] / 255.f, kRefitHistogramColor[1] / 255.f,
                                                       kRefitHistogramColor[2] / 255.f, 1.f));
  ImGui::PlotHistogram(name, values.data(), static_cast<int>(values.size()), 0, nullptr, 0.f, top, ImVec2(0, 70));
  ImGui::PopStyleColor();
  ImGui::Text("  %.1f .. %.1f mm, bin %.2f mm; counts:", h.lo * 1e3, h.hi * 1e3, h.binWidth() * 1e3);
  std::string counts;
  for (int c : h.counts) counts += " " + std::to_string(c);
  ImGui::SameLine();
  ImGui::TextUnformatted(counts.c_str());
}

void drawReportTable(const char* id, const RefitComparison& c) {
  ImGui::TextDisabled("before: %s, %s", c.before_stats.c_str(), c.before_svm.c_str());
  ImGui::TextDisabled("after:  %s, %s", c.after_stats.c_str(), c.after_svm.c_str());
  if (!ImGui::BeginTable(id, 7, ImGuiTableFlags_Borders | ImGuiTableFlags_SizingFixedFit)) return;
  for (const char* h :
       {"bin", "before samples", "before % (n)", "before stem", "after samples", "after % (n)", "after stem"})
    ImGui::TableSetupColumn(h);
  ImGui::TableHeadersRow();
  for (std::size_t i = 0; i < EvalReport::kBins.size(); ++i) {
    ImGui::TableNextRow();
    ImGui::TableNextColumn();
    ImGui::TextUnformatted(EvalReport::kBins[i]);
    for (const EvalReport* r : {&c.before, &c.after}) {
      const BinTally& b = r->bins[i];
      ImGui::TableNextColumn();
      ImGui::Text("%d", b.samples);
      ImGui::TableNextColumn();
      ImGui::Text("%.1f (%d)", b.percent(), b.detected);
      ImGui::TableNextColumn();
      ImGui::Text("%d", b.stem_cuts);
    }
  }
  ImGui::EndTable();
  ImGui::Text("false positives %d -> %d, reported points %d -> %d", c.before.false_positives, c.after.false_positives,
              c.before.reported_points, c.after.reported_points);
}

void updateBoundary(RefitViewState& v, const RefitSession& s) {
  if (!s.svm() || (v.boundary_generation == s.svmGeneration() && v.boundary_blue == v.blue_slice)) return;
  const int n = std::max(2, v.boundary_cells);
  v.boundary.assign(static_cast<std::size_t>(n) * n, 0);
  for (int gy = 0; gy < n; ++gy)
    for (int rx = 0; rx < n; ++rx) {
      // The colour at the centre of the cell drawn for (rx, gy).
      const auto center = [n](int i) { return static_cast<std::uint8_t>((2 * i + 1) * 255 / (2 * n)); };
      const Rgb rgb{center(rx), center(gy), static_cast<std::uint8_t>(v.blue_slice)};
      v.boundary[static_cast<std::size_t>(gy) * n + rx] = s.svm()->model.predictExact(rgb) ? 1 : 0;
    }
  v.boundary_generation = s.svmGeneration();
  v.boundary_blue = v.blue_slice;
}

void drawScatter(RefitViewState& v, const RefitSession& s) {
  updateBoundary(v, s);
  const float side = 256.f;
  const ImVec2 o = ImGui::GetCursorScreenPos();
  ImDrawList* draw = ImGui::GetWindowDrawList();
  const int n = std::max(2, v.boundary_cells);
  const float cell = side / static_cast<float>(n);
  // R to the right, G upwards, as in a plot.
  for (int gy = 0; gy < n; ++gy)
    for (int rx = 0; rx < n; ++rx) {
      const bool tomato = v.boundary[static_cast<std::size_t>(gy) * n + rx] != 0;
      const ImVec2 a(o.x + static_cast<float>(rx) * cell, o.y + side - static_cast<float>(gy + 1) * cell);
      const std::uint8_t* c = tomato ? kRefitTomatoShade : kRefitBackgroundShade;
      draw->AddRectFilled(a, ImVec2(a.x + cell, a.y + cell), IM_COL32(c[0], c[1], c[2], 255));
    }
  for (const ColorSample& c : s.svm()->samples) {
    if (std::abs(static_cast<int>(c.rgb[2]) - v.blue_slice) > v.blue_slab) continue;
    const ImVec2 p(o.x + c.rgb[0] / 255.f * side, o.y + side - c.rgb[1] / 255.f * side);
    draw->AddRectFilled(ImVec2(p.x - 1, p.y - 1), ImVec2(p.x + 2, p.y + 2),
                        c.tomato ? IM_COL32(255, 70, 60, 255) : IM_COL32(90, 230, 110, 255));
  }
  draw->AddRect(o, ImVec2(o.x + side, o.y + side), IM_COL32(200, 200, 200, 255));
  ImGui::Dummy(ImVec2(side, side));
  ImGui::TextDisabled("R ->, G ^ at B = %d; shaded: SVM says tomato (purple) / background (blue)", v.blue_slice);
}

}  // namespace

void StudioApp::drawRefitWindow() {
  refit_.poll();
  // Appends to the main menu bar drawMenuBar() began this frame.
  if (ImGui::BeginMainMenuBar()) {
    if (ImGui::BeginMenu("Refit")) {
      ImGui::MenuItem("Refit window", nullptr, &refit_view_.open, !dataset_.folder.empty());
      ImGui::EndMenu();
    }
    ImGui::EndMainMenuBar();
  }
  if (!refit_view_.open) return;
  if (refit_.dataset() != dataset_.folder) {
    refit_.setDataset(dataset_.folder);
    copyPath(refit_view_.stats_path, sizeof refit_view_.stats_path,
             dataset_.folder.empty() ? "" : (fs::path(dataset_.folder) / "refit_stats.json").string());
    copyPath(refit_view_.svm_path, sizeof refit_view_.svm_path,
             dataset_.folder.empty() ? "" : (fs::path(dataset_.folder) / "refit_svm.yml").string());
  }
  ImGui::SetNextWindowPos(ImVec2(layout_.view_area.x + 10, layout_.view_area.y + 10), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(640, 760), ImGuiCond_FirstUseEver);
  if (!ImGui::Begin("Refit", &refit_view_.open)) {
    ImGui::End();
    return;
  }
  if (dataset_.folder.empty()) {
    ImGui::TextWrapped("Open a dataset folder to refit its statistics and colour model.");
    ImGui::End();
    return;
  }
  ImGui::TextWrapped("Dataset: %s", dataset_.folder.c_str());
  if (!refit_.error().empty()) ImGui::TextColored(ImVec4(1, 0.4f, 0.3f, 1), "%s", refit_.error().c_str());

  if (ImGui::CollapsingHeader("Statistics", ImGuiTreeNodeFlags_DefaultOpen)) {
    ImGui::SetNextItemWidth(100);
    ImGui::InputInt("bins", &refit_.settings().histogram_bins);
    refit_.settings().histogram_bins = std::clamp(refit_.settings().histogram_bins, 1, 1000);
    ImGui::SameLine();
    if (ImGui::Button("Fit statistics")) refit_.fitStats();
    if (const auto& fit = refit_.stats()) {
      const PeduncleStats& st = fit->stats;
      ImGui::Text("mu_w %.3f mm  sigma_w %.3f mm   mu_d %.3f mm  sigma_d %.3f mm   samples %d", st.mu_w * 1e3,
                  st.sigma_w * 1e3, st.mu_d * 1e3, st.sigma_d * 1e3, st.samples);
      ImGui::Text("Table 1 bins: short %d  medium %d  long %d  unbinned %d; %zu files, %zu skipped", fit->short_count,
                  fit->medium_count, fit->long_count, fit->unbinned_count, fit->files.size(), fit->skipped.size());
      drawHistogram("w (width)", fit->width_hist);
      drawHistogram("d (fruit top to cut)", fit->distance_hist);
      ImGui::InputText("##statspath", refit_view_.stats_path, sizeof refit_view_.stats_path);
      ImGui::SameLine();
      if (ImGui::Button("Write stats file...")) refit_.writeStats(refit_view_.stats_path);
      if (!refit_.statsFile().empty()) ImGui::TextDisabled("written: %s", refit_.statsFile().c_str());
    }
  }

  if (ImGui::CollapsingHeader("Colour model", ImGuiTreeNodeFlags_DefaultOpen)) {
    ImGui::SetNextItemWidth(100);
    ImGui::InputInt("folds", &refit_.settings().folds);
    refit_.settings().folds = std::clamp(refit_.settings().folds, 2, 100);
    ImGui::SameLine();
    ImGui::BeginDisabled(refit_.svmBusy());
    if (ImGui::Button(refit_.svmBusy() ? "Training..." : "Train SVM")) refit_.startSvm();
    ImGui::EndDisabled();
    if (const auto& svm = refit_.svm()) {
      const ConfusionMatrix& m = svm->cv.confusion;
      ImGui::Text("%zu samples gathered, %zu used; %d-fold accuracy %.2f %%", svm->gathered.samples.size(),
                  svm->samples.size(), svm->cv.folds, 100.0 * m.accuracy());
      ImGui::Text("             predicted tomato   predicted background");
      ImGui::Text("tomato       %16zu   %20zu", m.tomato_as_tomato, m.tomato_as_background);
      ImGui::Text("background   %16zu   %20zu", m.background_as_tomato, m.background_as_background);
      ImGui::SetNextItemWidth(256);
      ImGui::SliderInt("B slice", &refit_view_.blue_slice, 0, 255);
      drawScatter(refit_view_, refit_);
      ImGui::InputText("##svmpath", refit_view_.svm_path, sizeof refit_view_.svm_path);
      ImGui::SameLine();
      if (ImGui::Button("Write model...")) refit_.writeSvm(refit_view_.svm_path);
      if (!refit_.svmFile().empty()) ImGui::TextDisabled("written: %s", refit_.svmFile().c_str());
    }
  }

  if (ImGui::CollapsingHeader("Before / after", ImGuiTreeNodeFlags_DefaultOpen)) {
    ImGui::BeginDisabled(refit_.compareBusy() || (refit_.statsFile().empty() && refit_.svmFile().empty()));
    if (ImGui::Button("Re-run with refit files")) refit_.startCompare(config_);
    ImGui::EndDisabled();
    if (refit_.compareBusy()) {
      const int total = std::max(1, refit_.compareTotal());
      if (ImGui::Button("Cancel")) refit_.cancelCompare();
      ImGui::SameLine();
      ImGui::ProgressBar(
          static_cast<float>(refit_.compareDone()) / static_cast<float>(total), ImVec2(-1, 0),
          (std::to_string(refit_.compareDone()) + " / " + std::to_string(refit_.compareTotal())).c_str());
    }
    if (const auto& c = refit_.comparison()) drawReportTable("refit_table1", *c);
  }
  ImGui::End();
}

}  // namespace cutpoint::studio
