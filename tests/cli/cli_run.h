#pragma once
// Runs the real popslam binary (POPSLAM_CLI) for the CLI tests: stdout and
// stderr captured through files in a per-process, per-test scratch folder.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace popslam::testing {

namespace fs = std::filesystem;

inline fs::path cli_temp_root() { return fs::temp_directory_path() / ("popslam_cli_" + std::to_string(::getpid())); }

/// Scratch folder of the running test (created).
inline fs::path cli_temp_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path d = cli_temp_root() / (std::string(info->test_suite_name()) + "." + info->name());
  fs::create_directories(d);
  return d;
}

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct CliRun {
  int code = -1;
  std::string out, err;
};

inline std::string quote(const std::string& s) { return "'" + s + "'"; }

/// popslam ARGS (already quoted where needed); exit code, stdout, stderr.
inline CliRun run_cli(const std::string& args) {
  const fs::path d = cli_temp_dir() / "run";
  fs::create_directories(d);
  const std::string cmd = quote(POPSLAM_CLI) + " " + args + " >" + quote((d / "out").string()) + " 2>" +
                          quote((d / "err").string());
  const int status = std::system(cmd.c_str());
  CliRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(d / "out");
  r.err = slurp(d / "err");
  fs::remove_all(d);
  return r;
}

}  // namespace popslam::testing
