#pragma once
// Each cmd_<name>.cpp adds its subcommand(s) to the app. A command's callback
// may throw popslam::Error; main() turns it into one message and exit code 2.
#include <CLI/CLI.hpp>

#include <cmath>
#include <limits>
#include <sstream>
#include <string>

namespace popslam::cli {

// Bounds of a command-line number: the same as those of the YAML key it
// overrides, checked while parsing (exit 2, "error: --name: must be >= 1
// (got 0)"). Unlike CLI::Range these refuse NaN and infinities.
namespace detail {
inline CLI::Validator number_check(double lo, bool lo_open, double hi) {
  const auto text = [](double x) {
    std::ostringstream os;
    os << x;
    return os.str();
  };
  const double inf = std::numeric_limits<double>::infinity();
  const std::string rule = hi == inf ? (lo_open ? "> " : ">= ") + text(lo)
                                     : (lo_open ? "in (" : "in [") + text(lo) + ", " + text(hi) + "]";
  return CLI::Validator(
      [=](std::string& s) -> std::string {
        double x = 0;
        if (!CLI::detail::lexical_cast(s, x)) return {};  // not a number: the option's conversion error says so
        if (std::isfinite(x) && (lo_open ? x > lo : x >= lo) && x <= hi) return {};
        return "must be " + rule + " (got " + s + ")";
      },
      rule);
}
}  // namespace detail

inline CLI::Validator at_least(double lo) {
  return detail::number_check(lo, false, std::numeric_limits<double>::infinity());
}
inline CLI::Validator above(double lo) { return detail::number_check(lo, true, std::numeric_limits<double>::infinity()); }
inline CLI::Validator between(double lo, double hi) { return detail::number_check(lo, false, hi); }

void add_eval_commands(CLI::App& app);
void add_synth_command(CLI::App& app);
void add_synth_segment_command(CLI::App& app);
void add_popup_command(CLI::App& app);
void add_run_command(CLI::App& app);
void add_report_command(CLI::App& app);
void add_segment_command(CLI::App& app);
void add_vocabulary_command(CLI::App& app);

}  // namespace popslam::cli
