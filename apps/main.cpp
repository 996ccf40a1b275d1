// popslam: monocular plane SLAM for low-texture indoor scenes.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <iostream>

#include "commands.h"
#include "popslam/core/error.h"

int main(int argc, char** argv) {
  // Logs (progress, warnings) go to stderr: stdout carries the results that
  // scripts parse (eval figures, JSON, configs).
  spdlog::set_default_logger(spdlog::stderr_color_mt("popslam"));
  CLI::App app{"popslam: monocular pop-up plane SLAM for low-texture indoor scenes"};
  app.require_subcommand(1);
  bool verbose = false;
  app.add_flag("-v,--verbose", verbose, "debug logging");
  app.parse_complete_callback([&] { spdlog::set_level(verbose ? spdlog::level::debug : spdlog::level::info); });
  // Bad arguments read like every other error: "error: --name: ...".
  app.failure_message(
      [](const CLI::App* a, const CLI::Error& e) { return "error: " + CLI::FailureMessage::simple(a, e); });

  popslam::cli::add_eval_commands(app);
  popslam::cli::add_synth_command(app);
  popslam::cli::add_synth_segment_command(app);
  popslam::cli::add_popup_command(app);
  popslam::cli::add_run_command(app);
  popslam::cli::add_report_command(app);
  popslam::cli::add_segment_command(app);
  popslam::cli::add_vocabulary_command(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  } catch (const popslam::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
