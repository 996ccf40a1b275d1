// `popslam synth-segment`: a small run writes the documented files; bad
// arguments are refused with one message and exit code 2 before any work.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cli_run.h"

namespace popslam {
namespace {

namespace fs = std::filesystem;
using testing::CliRun;
using testing::quote;
using testing::run_cli;

TEST(CliSynthSegment, WritesSamplesAndIndex) {
  const fs::path out = testing::cli_temp_dir() / "seg";
  const CliRun r = run_cli("synth-segment --out " + quote(out.string()) +
                           " --count 3 --seed 2 --width 96 --image-height 72 --views-per-scene 2");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"rgb_000000.png", "classes_000001.png", "label_000002.png", "samples.csv"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  EXPECT_FALSE(fs::exists(out / "rgb_000003.png"));
  const std::string csv = testing::slurp(out / "samples.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 4);
  EXPECT_NE(r.err.find("floor"), std::string::npos) << "the class fractions are reported";
}

TEST(CliSynthSegment, BadArgumentsExit2) {
  const fs::path d = testing::cli_temp_dir();
  const fs::path file = d / "a_file";
  std::ofstream(file) << "x";
  const std::string out = " --out " + quote((d / "out").string());
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"synth-segment --count 0" + out, "error: --count: must be >= 1 (got 0)"},
      {"synth-segment --count 2 --width 4" + out, "error: --width: must be in [8, 16384] (got 4)"},
      {"synth-segment --count 2 --image-height nan" + out, "error: --image-height: must be in [8, 16384] (got nan)"},
      {"synth-segment --count 2 --views-per-scene 0" + out, "error: --views-per-scene: must be >= 1 (got 0)"},
      {"synth-segment --count 2 --seed -1" + out, "error: --seed: must be >= 0 (got -1)"},
      {"synth-segment --count 2", "error: synth-segment: --out DIR is required"},
      {"synth-segment" + out, "error: synth-segment: --count N is required"},
      {"synth-segment --count 2 --out " + quote(file.string()), "is an existing file"},
  };
  for (const auto& [args, message] : cases) {
    const CliRun r = run_cli(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(d / "out")) << args;
  }
}

}  // namespace
}  // namespace popslam
