#pragma once
// Summary statistics of a list of non-negative errors, with numpy's
// conventions (as TUM evaluate_ate.py / evaluate_rpe.py print them):
// rmse = sqrt(mean(e^2)); std is the population std (ddof = 0); the median of
// an even count is the mean of the two middle values.
#include <nlohmann/json_fwd.hpp>

#include <cstddef>
#include <ostream>
#include <string>
#include <vector>

namespace popslam {

struct ErrorStats {
  double rmse = 0, mean = 0, median = 0, std = 0, min = 0, max = 0;
  std::size_t count = 0;
};

/// Throws popslam::Error when errors is empty.
ErrorStats compute_error_stats(std::vector<double> errors);

/// Sets j[prefix + "rmse"], ... j[prefix + "max"] (the six statistics).
void put_error_stats(nlohmann::json& j, const std::string& prefix, const ErrorStats& s);
/// Writes one line per statistic, "<prefix>rmse" padded to width, the value
/// with 6 decimals, then unit (e.g. " m"): the reports' text format.
void print_error_stats(std::ostream& os, const std::string& prefix, const ErrorStats& s, const char* unit,
                       int width);

}  // namespace popslam
