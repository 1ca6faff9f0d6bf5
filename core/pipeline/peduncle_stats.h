// The statistics eq. (1) needs: mean and spread of peduncle width and of the
// distance from the fruit top to the cutting point, in metres (file format:
// docs/format.md "Statistics and colour model").
#pragma once
#include <string>

namespace cutpoint {

struct PeduncleStats {
  double mu_w = 0.0045, sigma_w = 0.0010;
  double mu_d = 0.0130, sigma_d = 0.0040;
  int samples = 0;
  std::string source;
};

PeduncleStats loadStats(const std::string& file);                     // throws InputError
void saveStats(const PeduncleStats& stats, const std::string& file);  // atomic

// Eq. (1) of the paper.
inline double mahalanobis(const PeduncleStats& s, double w, double d) {
  const double dw = (w - s.mu_w) / s.sigma_w, dd = (d - s.mu_d) / s.sigma_d;
  return dw * dw + dd * dd;
}

}  // namespace cutpoint
