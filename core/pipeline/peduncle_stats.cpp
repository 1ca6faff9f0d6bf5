#include "cutpoint/pipeline/peduncle_stats.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "cutpoint/io/atomic_file.h"
#include "cutpoint/io/errors.h"
#include "cutpoint/io/json_file.h"

namespace cutpoint {
using nlohmann::json;

PeduncleStats loadStats(const std::string& file) {
  nlohmann::json j = readJsonObject(file, "a statistics file");
  PeduncleStats s;
  auto number = [&](const char* key, double& out) {
    auto it = j.find(key);
    if (it == j.end() || !it->is_number()) throw InputError(file, std::string("missing number '") + key + "'");
    out = it->get<double>();
    if (!std::isfinite(out)) throw InputError(file, std::string("'") + key + "' is not finite");
  };
  number("mu_w", s.mu_w);
  number("sigma_w", s.sigma_w);
  number("mu_d", s.mu_d);
  number("sigma_d", s.sigma_d);
  if (s.sigma_w <= 0 || s.sigma_d <= 0) throw InputError(file, "sigma_w and sigma_d must be positive");
  if (s.mu_w <= 0 || s.mu_d <= 0) throw InputError(file, "mu_w and mu_d must be positive");
  if (s.mu_w > 1 || s.mu_d > 1) throw InputError(file, "mu_w and mu_d are in metres and must be below 1 m");
  if (auto it = j.find("samples"); it != j.end() && it->is_number_integer()) s.samples = it->get<int>();
  if (auto it = j.find("source"); it != j.end() && it->is_string()) s.source = it->get<std::string>();
  return s;
}

void saveStats(const PeduncleStats& s, const std::string& file) {
  json j{{"mu_w", s.mu_w},       {"sigma_w", s.sigma_w}, {"mu_d", s.mu_d},
         {"sigma_d", s.sigma_d}, {"samples", s.samples}, {"source", s.source}};
  writeFileAtomic(file, dumpJson(j, 2));
}

}  // namespace cutpoint
