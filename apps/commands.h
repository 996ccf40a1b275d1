#pragma once
// Each cmd_<name>.cpp adds its subcommand(s) to the app. A command's callback
// may throw popslam::Error; main() turns it into one message and exit code 2.
#include <CLI/CLI.hpp>

namespace popslam::cli {

void add_eval_commands(CLI::App& app);
void add_synth_command(CLI::App& app);
void add_popup_command(CLI::App& app);
void add_run_command(CLI::App& app);
void add_segment_command(CLI::App& app);

}  // namespace popslam::cli
