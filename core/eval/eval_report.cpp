// Reports of an evaluation: text, CSV and Markdown tables (the paper's
// Table 1 and the misses by cause); the scoring is evaluation.cpp, why a
// target was missed miss_reasons.cpp.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cutpoint/eval/evaluation.h"
#include "cutpoint/io/atomic_file.h"
#include "cutpoint/io/cloud_io.h"
#include "cutpoint/io/errors.h"
#include "cutpoint/io/json_file.h"
#include "cutpoint/labels/annotation.h"

namespace cutpoint {
namespace fs = std::filesystem;

namespace {
constexpr std::array<const char*, 4> kBinTitles{"Short", "Medium", "Long", "All"};
// Peduncle lengths of the bins as Table 1 prints them.
constexpr std::array<const char*, 4> kBinLengths{"11-23", "23-26", "27-42", "11-42"};

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}
std::string percentText(const BinTally& t) { return t.samples > 0 ? fixed(t.percent(), 1) : "-"; }
// What the in-view rows count (SceneScore::inView).
constexpr const char* kInViewTitle = "Fruit and peduncle in view";
std::string inViewLegend() {
  return "In view: the fruit has " + std::to_string(kMinFruitPointsInView) +
         " or more of the cloud's points inside it and " + fixed(kMinWindowSeen * 100, 0) +
         " % or more of the peduncle's window has points beside its centerline, within the tolerance.";
}

std::string legend(const MatchRules& r) {
  std::ostringstream s;
  s << "A target is detected when a reported point lies within peduncle radius + "
    << fixed(r.peduncle_margin_m * 1000, 1) << " mm of its centerline and projects between "
    << fixed(r.min_fraction * 100, 0) << " % and " << fixed(r.max_fraction * 100, 0)
    << " % of its length. Each reported point counts once: within stem radius + " << fixed(r.stem_margin_m * 1000, 1)
    << " mm of a stem axis it is a stem cut (even if it is also on a peduncle; it detects nothing);"
       " else a hit on the nearest matching peduncle (further hits on a detected target are"
       " duplicates); else a false positive. A missing prediction file counts as no points.";
  return s.str();
}

std::string pointSummary(const SceneScore& s, const PointScore& p) {
  std::ostringstream o;
  o << outcomeName(p.outcome);
  if (p.target >= 0) o << " t" << p.target << " (" << s.target_bins[p.target] << ")";
  if (p.outcome == PointOutcome::Hit || p.outcome == PointOutcome::Duplicate)
    o << " " << fixed(p.distance_m * 1000, 1) << " mm, " << fixed(p.fraction * 100, 0) << " %";
  else if (p.outcome == PointOutcome::StemCut) {
    o << " " << fixed(p.distance_m * 1000, 1) << " mm from the axis";
    if (p.peduncle_target >= 0) o << ", also on t" << p.peduncle_target << "'s peduncle";
  }
  return o.str();
}

bool notable(const SceneScore& s) {
  return s.prediction_missing || s.detected() < static_cast<int>(s.target_detected.size()) ||
         s.count(PointOutcome::StemCut) > 0 || s.count(PointOutcome::FalsePositive) > 0;
}

}  // namespace
std::string reportText(const EvalReport& r, bool all_scenes) {
  std::ostringstream o;
  char line[256];
  auto row = [&](const char* title, auto cell) {
    std::snprintf(line, sizeof line, "%-26s", title);
    o << line;
    for (int b = 0; b < 4; ++b) {
      std::snprintf(line, sizeof line, "%9s", cell(b).c_str());
      o << line;
    }
    o << "\n";
  };
  o << "Table 1: " << r.label << ", " << r.scenes.size() << " scenes\n";
  row("", [&](int b) { return std::string(kBinTitles[b]); });
  row("Length of peduncles [mm]", [&](int b) { return std::string(kBinLengths[b]); });
  row("Number of samples", [&](int b) { return std::to_string(r.bins[b].samples); });
  row("Detected", [&](int b) { return std::to_string(r.bins[b].detected); });
  row("Detected [%]", [&](int b) { return percentText(r.bins[b]); });
  row("Stem cuts", [&](int b) { return std::to_string(r.bins[b].stem_cuts); });
  o << "Stem cuts: " << r.stem_cuts << "   False positives: " << r.false_positives
    << "   Duplicate hits: " << r.duplicates << "   Reported points: " << r.reported_points
    << "   Missing prediction files: " << r.missing_predictions << "\n";
  o << "Stem cuts also inside a peduncle's window: " << r.stem_cuts_on_peduncle
    << "   Ground truth: cutting points that are stem cuts: " << r.gt_cuts_are_stem_cuts
    << ", undetectable targets: " << r.gt_undetectable << "\n";
  o << "Legend: " << legend(r.rules) << "\n";
  bool header = false;
  for (const SceneScore& s : r.scenes) {
    if (!all_scenes && !notable(s)) continue;
    if (!header) o << (all_scenes ? "Scenes:\n" : "Scenes with a miss, stem cut, false positive or missing file:\n");
    header = true;
    o << "  " << s.name << ": " << s.detected() << "/" << s.target_detected.size() << " detected";
    if (s.prediction_missing) o << ", no prediction file " << s.prediction_file;
    for (const PointScore& p : s.points) o << "; " << pointSummary(s, p);
    o << "\n";
    for (const std::string& note : s.notes) o << "      " << note << "\n";
  }
  return o.str();
}

std::string reportCsv(const EvalReport& r) {
  std::ostringstream o;
  o << "metric,short,medium,long,all\n";
  auto perBin = [&](const char* name, auto value) {
    o << name;
    for (int b = 0; b < 4; ++b) o << "," << value(r.bins[b]);
    o << "\n";
  };
  perBin("samples", [](const BinTally& t) { return std::to_string(t.samples); });
  perBin("detected", [](const BinTally& t) { return std::to_string(t.detected); });
  perBin("detected_pct", [](const BinTally& t) { return t.samples > 0 ? fixed(t.percent(), 2) : std::string(); });
  perBin("stem_cuts", [](const BinTally& t) { return std::to_string(t.stem_cuts); });
  auto total = [&](const char* name, long v) { o << name << ",,,," << v << "\n"; };
  total("false_positives", r.false_positives);
  total("duplicates", r.duplicates);
  total("reported_points", r.reported_points);
  total("missing_predictions", r.missing_predictions);
  total("stem_cuts_on_peduncle", r.stem_cuts_on_peduncle);
  total("gt_cuts_are_stem_cuts", r.gt_cuts_are_stem_cuts);
  total("gt_undetectable", r.gt_undetectable);
  total("scenes", static_cast<long>(r.scenes.size()));
  return o.str();
}

std::string reportMarkdown(const EvalReport& r) {
  std::ostringstream o;
  o << "# Table 1: " << r.label << "\n\n";
  o << "| | Short | Medium | Long | All |\n|---|---:|---:|---:|---:|\n";
  auto row = [&](const char* title, auto cell) {
    o << "| " << title;
    for (int b = 0; b < 4; ++b) o << " | " << cell(b);
    o << " |\n";
  };
  row("Length of peduncles [mm]", [&](int b) { return std::string(kBinLengths[b]); });
  row("Number of samples", [&](int b) { return std::to_string(r.bins[b].samples); });
  row("Detected", [&](int b) { return std::to_string(r.bins[b].detected); });
  row("Detected [%]", [&](int b) { return percentText(r.bins[b]); });
  row("Stem cuts", [&](int b) { return std::to_string(r.bins[b].stem_cuts); });
  o << "\n- Scenes: " << r.scenes.size() << "\n- Stem cuts: " << r.stem_cuts
    << "\n- False positives: " << r.false_positives << "\n- Duplicate hits: " << r.duplicates
    << "\n- Reported points: " << r.reported_points << "\n- Missing prediction files: " << r.missing_predictions
    << "\n- Stem cuts also inside a peduncle's window: " << r.stem_cuts_on_peduncle
    << "\n- Ground-truth cutting points that are stem cuts: " << r.gt_cuts_are_stem_cuts
    << "\n- Undetectable targets (no window point clear of the stems): " << r.gt_undetectable << "\n\n"
    << legend(r.rules) << "\n\n";
  o << "| Scene | Targets | Detected | Stem cuts | False positives | Points |\n"
       "|---|---:|---:|---:|---:|---|\n";
  for (const SceneScore& s : r.scenes) {
    o << "| " << s.name << " | " << s.target_detected.size() << " | " << s.detected() << " | "
      << s.count(PointOutcome::StemCut) << " | " << s.count(PointOutcome::FalsePositive) << " | ";
    if (s.prediction_missing) o << "no prediction file";
    for (std::size_t i = 0; i < s.points.size(); ++i) o << (i ? "; " : "") << pointSummary(s, s.points[i]);
    for (const std::string& note : s.notes) o << "<br>" << note;
    o << " |\n";
  }
  return o.str();
}

void writeReportCsv(const EvalReport& r, const std::string& file) { writeFileAtomic(file, reportCsv(r)); }
void writeReportMarkdown(const EvalReport& r, const std::string& file) { writeFileAtomic(file, reportMarkdown(r)); }

namespace {

std::string cell(const BinTally& t) {
  if (t.samples == 0) return "-";
  return std::to_string(t.detected) + " (" + fixed(t.percent(), 1) + "%)";
}

std::string plural(int n, const char* one, const char* many) { return std::to_string(n) + " " + (n == 1 ? one : many); }

std::string countsLine(const EvalReport& r) {
  std::string line = plural(r.stem_cuts, "stem cut", "stem cuts") + ", " +
                     plural(r.false_positives, "false positive", "false positives") + ", " +
                     plural(r.duplicates, "duplicate hit", "duplicate hits") + " of " +
                     plural(r.reported_points, "reported point", "reported points");
  if (r.missing_predictions > 0)
    line += "; " + plural(r.missing_predictions, "scene", "scenes") + " without a prediction file";
  return line;
}

int targetCount(const EvalReport& r) { return r.bins[3].samples; }

}  // namespace

std::string table1Text(const std::vector<EvalReport>& methods, const std::string& title, std::size_t max_examples) {
  std::ostringstream o;
  if (methods.empty()) return "";
  char line[256];
  auto row = [&](const std::string& head, auto value) {
    std::snprintf(line, sizeof line, "%-28s", head.c_str());
    o << line;
    for (int b = 0; b < 4; ++b) {
      std::snprintf(line, sizeof line, "%14s", value(b).c_str());
      o << line;
    }
    o << "\n";
  };
  const EvalReport& first = methods.front();
  o << "Table 1: " << title << "\n";
  row("", [&](int b) { return std::string(kBinTitles[b]); });
  row("Length of peduncles [mm]", [&](int b) { return std::string(kBinLengths[b]); });
  row("Number of samples", [&](int b) { return std::to_string(first.bins[b].samples); });
  for (const EvalReport& m : methods) row("Detected: " + m.label, [&](int b) { return cell(m.bins[b]); });
  for (const EvalReport& m : methods)
    row("Stem cuts: " + m.label, [&](int b) { return std::to_string(m.bins[b].stem_cuts); });
  o << "\n";
  auto depthRow = [&](const std::string& head, auto value) {
    std::snprintf(line, sizeof line, "%-28s", head.c_str());
    o << line;
    for (std::size_t b = 0; b < EvalReport::kDepthBands.size(); ++b) {
      std::snprintf(line, sizeof line, "%14s", value(b).c_str());
      o << line;
    }
    o << "\n";
  };
  depthRow("Fruit depth", [&](std::size_t b) { return std::string(EvalReport::kDepthBands[b]); });
  depthRow("Targets at that depth", [&](std::size_t b) { return std::to_string(first.depths[b].samples); });
  for (const EvalReport& m : methods)
    depthRow("Detected: " + m.label, [&](std::size_t b) { return cell(m.depths[b]); });
  if (first.window_seen_known) {
    depthRow(kInViewTitle, [&](std::size_t b) { return std::to_string(first.in_view_depths[b].samples); });
    for (const EvalReport& m : methods)
      depthRow("Detected of those: " + m.label, [&](std::size_t b) { return cell(m.in_view_depths[b]); });
    o << inViewLegend() << "\n";
  }
  o << "\n";
  for (const EvalReport& m : methods) o << m.label << ": " << countsLine(m) << "\n";
  if (first.gt_cuts_are_stem_cuts > 0 || first.gt_undetectable > 0)
    o << "Ground truth: " << plural(first.gt_cuts_are_stem_cuts, "cutting point is a", "cutting points are")
      << " stem cut, " << plural(first.gt_undetectable, "target is", "targets are") << " undetectable by the rules\n";
  for (const EvalReport& m : methods) {
    const std::vector<MissGroup> groups = missSummary(m, max_examples);
    int misses = 0;
    for (const MissGroup& g : groups) misses += g.count;
    o << "\nMisses of " << m.label << ": " << misses << " of " << targetCount(m) << " targets\n";
    for (const MissGroup& g : groups) {
      std::snprintf(line, sizeof line, "  %4d  ", g.count);
      o << line << g.reason << "  (e.g. ";
      for (std::size_t k = 0; k < g.examples.size(); ++k) o << (k ? ", " : "") << g.examples[k];
      if (m.window_seen_known) o << "; " << g.hidden << " with the peduncle hidden";
      o << ")\n";
    }
  }
  o << "\nLegend: " << legend(first.rules) << "\n";
  return o.str();
}

std::string table1Markdown(const std::vector<EvalReport>& methods, const std::string& title, std::size_t max_examples) {
  std::ostringstream o;
  if (methods.empty()) return "";
  const EvalReport& first = methods.front();
  o << "# Table 1: " << title << "\n\n";
  o << "| | Short | Medium | Long | All |\n|---|---:|---:|---:|---:|\n";
  auto row = [&](const std::string& head, auto value) {
    o << "| " << head;
    for (int b = 0; b < 4; ++b) o << " | " << value(b);
    o << " |\n";
  };
  row("Length of peduncles [mm]", [&](int b) { return std::string(kBinLengths[b]); });
  row("Number of samples", [&](int b) { return std::to_string(first.bins[b].samples); });
  for (const EvalReport& m : methods) row("Detected: " + m.label, [&](int b) { return cell(m.bins[b]); });
  for (const EvalReport& m : methods)
    row("Stem cuts: " + m.label, [&](int b) { return std::to_string(m.bins[b].stem_cuts); });
  o << "\n| Fruit depth";
  for (const char* band : EvalReport::kDepthBands) o << " | " << band;
  o << " |\n|---|---:|---:|---:|\n";
  // A row of the targets per band, then one per method of those it detected.
  auto bandRows = [&](const std::string& targets, const std::string& detected,
                      std::array<BinTally, 3> EvalReport::*tallies) {
    o << "| " << targets;
    for (const BinTally& t : first.*tallies) o << " | " << t.samples;
    o << " |\n";
    for (const EvalReport& m : methods) {
      o << "| " << detected << m.label;
      for (const BinTally& t : m.*tallies) o << " | " << cell(t);
      o << " |\n";
    }
  };
  bandRows("Targets at that depth", "Detected: ", &EvalReport::depths);
  if (first.window_seen_known) {
    bandRows(kInViewTitle, "Detected of those: ", &EvalReport::in_view_depths);
    o << "\n" << inViewLegend() << "\n";
  }
  o << "\n";
  for (const EvalReport& m : methods) o << "- " << m.label << ": " << countsLine(m) << "\n";
  for (const EvalReport& m : methods) {
    o << "\n## Misses of " << m.label << "\n\n| Targets | Peduncle hidden | Reason | Examples |\n|---:|---:|---|---|\n";
    for (const MissGroup& g : missSummary(m, max_examples)) {
      o << "| " << g.count << " | " << (m.window_seen_known ? std::to_string(g.hidden) : std::string("-")) << " | "
        << g.reason << " | ";
      for (std::size_t k = 0; k < g.examples.size(); ++k) o << (k ? ", " : "") << g.examples[k];
      o << " |\n";
    }
  }
  o << "\n" << legend(first.rules) << "\n";
  return o.str();
}

std::string sceneListCsv(const std::vector<EvalReport>& methods) {
  auto field = [](const std::string& v) {
    if (v.find_first_of(",\"\n") == std::string::npos) return v;
    std::string q = "\"";
    for (char c : v) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
  };
  std::ostringstream o;
  o << "method,scene,kind,target,bin,outcome,reason,distance_mm,x,y,z,window_seen\n";
  for (const EvalReport& m : methods) {
    for (const SceneScore& s : m.scenes) {
      for (int i = 0; i < static_cast<int>(s.target_detected.size()); ++i)
        o << field(m.label) << "," << field(s.name) << ",target," << i << "," << field(s.target_bins[i]) << ","
          << (s.target_detected[i] ? "detected" : "missed") << "," << field(missReason(s, i, m.rules)) << ",,,,,"
          << (i < static_cast<int>(s.target_window_seen.size()) && s.target_window_seen[i] >= 0
                  ? fixed(s.target_window_seen[i], 3)
                  : std::string())
          << "\n";
      for (const PointScore& p : s.points) {
        o << field(m.label) << "," << field(s.name) << ",point,";
        if (p.target >= 0)
          o << p.target << "," << field(s.target_bins[p.target]);
        else
          o << ",";
        o << "," << outcomeName(p.outcome) << ",,";
        if (p.outcome != PointOutcome::FalsePositive) o << fixed(p.distance_m * 1000, 2);
        o << "," << fixed(p.point.x(), 5) << "," << fixed(p.point.y(), 5) << "," << fixed(p.point.z(), 5) << ",\n";
      }
    }
  }
  return o.str();
}

}  // namespace cutpoint
