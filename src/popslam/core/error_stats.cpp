#include "popslam/core/error_stats.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "popslam/core/error.h"

namespace popslam {

ErrorStats compute_error_stats(std::vector<double> e) {
  if (e.empty()) throw Error("error statistics of an empty set");
  ErrorStats s;
  s.count = e.size();
  const double n = static_cast<double>(e.size());
  double sum = 0, sum2 = 0;
  for (double v : e) sum += v, sum2 += v * v;
  s.mean = sum / n;
  s.rmse = std::sqrt(sum2 / n);
  double var = 0;  // two-pass: sum2/n - mean^2 cancels badly when std << mean
  for (double v : e) var += (v - s.mean) * (v - s.mean);
  s.std = std::sqrt(var / n);
  std::sort(e.begin(), e.end());
  s.min = e.front();
  s.max = e.back();
  const std::size_t m = e.size() / 2;
  s.median = e.size() % 2 ? e[m] : 0.5 * (e[m - 1] + e[m]);
  return s;
}

void put_error_stats(nlohmann::json& j, const std::string& prefix, const ErrorStats& s) {
  j[prefix + "rmse"] = s.rmse;
  j[prefix + "mean"] = s.mean;
  j[prefix + "median"] = s.median;
  j[prefix + "std"] = s.std;
  j[prefix + "min"] = s.min;
  j[prefix + "max"] = s.max;
}

void print_error_stats(std::ostream& os, const std::string& prefix, const ErrorStats& s, const char* unit,
                       int width) {
  const std::pair<const char*, double> rows[] = {{"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median},
                                                 {"std", s.std},   {"min", s.min},   {"max", s.max}};
  char buf[160];
  for (const auto& [name, value] : rows) {
    std::snprintf(buf, sizeof(buf), "%-*s %.6f%s\n", width, (prefix + name).c_str(), value, unit);
    os << buf;
  }
}

}  // namespace popslam
