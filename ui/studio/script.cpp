#include "cutpoint/studio/script.h"

#include <cstdlib>
#include <map>
#include <sstream>

#include "cutpoint/io/atomic_file.h"
#include "cutpoint/io/errors.h"

namespace cutpoint::studio {
namespace {

struct Arity {
  std::size_t min, max;
};
const std::map<std::string, Arity>& verbs() {
  static const std::map<std::string, Arity> table = {
      {"open", {1, 1}},
      {"wait-detection", {0, 0}},
      {"stage", {1, 1}},
      {"key", {1, 3}},
      {"click", {2, 3}},
      {"drag", {4, 6}},
      {"wheel", {3, 3}},
      {"click-node", {3, 3}},
      {"click-cut", {1, 1}},
      {"select-node", {3, 3}},
      {"select-target", {1, 1}},
      {"set", {2, 2}},
      {"camera", {1, 2}},
      {"orbit", {2, 2}},
      {"wait", {1, 1}},
      {"screenshot", {1, 1}},
      {"view-screenshot", {1, 1}},
      {"reset-timer", {0, 0}},
      {"print-timer", {1, 1}},
      {"expect", {1, 7}},
      {"quit", {0, 0}},
      {"tool", {1, 1}},
      {"label-from-detection", {1, 1}},
      {"save-labels", {0, 0}},
      {"print-scene", {0, 0}},
      {"refit-open", {0, 0}},
      {"refit-stats", {0, 0}},
      {"refit-svm", {0, 0}},
      {"refit-write-stats", {1, 1}},
      {"refit-write-svm", {1, 1}},
      {"refit-compare", {0, 0}},
      {"image-layout", {1, 1}},
      {"image-tab", {1, 1}},
      {"image-click", {2, 3}},
      {"image-drag", {4, 5}},
      {"image-zoom", {3, 3}},
      {"image-fit", {0, 0}},
      {"image-layer", {2, 3}},
      {"image-stretch", {1, 1}},
      {"new-label-target", {0, 0}},
      {"label-target", {1, 1}},
      {"peduncle-visible", {1, 1}},
  };
  return table;
}

std::string where(const Script& script, const ScriptAction& action) {
  return script.file + ":" + std::to_string(action.line);
}

}  // namespace

std::vector<std::string> scriptVerbs() {
  std::vector<std::string> names;
  for (const auto& entry : verbs()) names.push_back(entry.first);
  return names;
}

std::string ScriptAction::text() const {
  std::string s = verb;
  for (const auto& a : args) s += " " + a;
  return s;
}

Script parseScript(const std::string& text, const std::string& file) {
  Script script;
  script.file = file;
  std::istringstream lines(text);
  std::string line;
  int number = 0;
  while (std::getline(lines, line)) {
    ++number;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream words(line);
    ScriptAction action;
    action.line = number;
    if (!(words >> action.verb)) continue;
    std::string word;
    while (words >> word) action.args.push_back(word);
    const auto it = verbs().find(action.verb);
    if (it == verbs().end())
      throw InputError(file + ":" + std::to_string(number), "unknown action '" + action.verb + "'");
    if (action.args.size() < it->second.min || action.args.size() > it->second.max)
      throw InputError(file + ":" + std::to_string(number),
                       "'" + action.verb + "' takes " + std::to_string(it->second.min) +
                           (it->second.max != it->second.min ? " to " + std::to_string(it->second.max) : "") +
                           " arguments, got " + std::to_string(action.args.size()));
    script.actions.push_back(std::move(action));
  }
  return script;
}

Script loadScript(const std::string& file) { return parseScript(readFileText(file), file); }

int scriptInt(const Script& script, const ScriptAction& action, std::size_t i) {
  const std::string& s = action.args.at(i);
  char* end = nullptr;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (end == s.c_str() || *end != '\0') throw InputError(where(script, action), "'" + s + "' is not an integer");
  return static_cast<int>(v);
}

float scriptFloat(const Script& script, const ScriptAction& action, std::size_t i) {
  const std::string& s = action.args.at(i);
  char* end = nullptr;
  const float v = std::strtof(s.c_str(), &end);
  if (end == s.c_str() || *end != '\0') throw InputError(where(script, action), "'" + s + "' is not a number");
  return v;
}

}  // namespace cutpoint::studio
