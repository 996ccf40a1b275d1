// Issue 35: command-line numbers are checked like the YAML keys they override
// (exit 2, one message naming the option), folders given as files and
// repeated YAML keys name the file, and degenerate evaluations are refused.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <string>
#include <vector>

#include "cli_run.h"

namespace popslam {
namespace {

namespace fs = std::filesystem;
using testing::CliRun;
using testing::quote;
using testing::run_cli;
const std::string kImage = std::string(POPSLAM_SHARED_DIR) + "/data/popup_corridor_samples/rgb_0115.png";
const std::string kGt = std::string(POPSLAM_SHARED_DIR) + "/data/trajectories/freiburg1_xyz-groundtruth.txt";

fs::path camera_file() {
  const fs::path p = testing::cli_temp_dir() / "camera.yaml";
  std::ofstream(p) << "fx: 570.3422\nfy: 570.3422\ncx: 319.5\ncy: 239.5\nwidth: 640\nheight: 480\n";
  return p;
}

struct BadNumber {
  std::string command;  // everything but the bad option
  std::string option, value, rule;
};

TEST(CliChecks, BadNumbersExit2NamingTheOption) {
  const fs::path d = testing::cli_temp_dir();
  const std::string out = " --out " + quote((d / "out").string());
  const std::string run = "run --dataset " + quote((d / "data").string()) + " --camera tum-fr3" + out;
  const std::string synth = "synth --preset room" + out;
  const std::string popup = "popup --image " + quote(kImage) + " --camera " + quote(camera_file().string()) + out;
  const std::string ate = "eval ate --gt " + quote(kGt) + " --est " + quote(kGt);
  const std::string rpe = "eval rpe --gt " + quote(kGt) + " --est " + quote(kGt) + " --delta-unit s";
  const std::vector<BadNumber> cases = {
      {run, "--keyframe-every", "0", ">= 1"},
      {run, "--keyframe-every", "-3", ">= 1"},
      {run, "--camera-height", "-1", "> 0"},
      {run, "--camera-height", "nan", "> 0"},
      {run, "--fps", "nan", "in [0.001, 10000]"},  // CLI::Range lets NaN through
      {run, "--first-frame", "-1", ">= 0"},
      {synth, "--frames", "-1", ">= 0"},
      {synth, "--width", "0", "in [8, 16384]"},
      {synth, "--speed", "nan", "> 0"},
      {synth, "--height", "inf", "> 0"},
      {popup, "--cloud-step", "0", ">= 1"},
      {popup, "--ceiling-height", "-2", ">= 0"},
      {popup, "--pitch", "nan", "in [-90, 90]"},
      {popup, "--roll", "inf", "in [-180, 180]"},
      {popup, "--height", "0", "> 0"},
      {popup, "--height", "-1", "> 0"},
      {popup, "--height", "nan", "> 0"},
      {ate, "--max-diff", "nan", "> 0"},
      {rpe, "--delta", "-1", "> 0"},
  };
  for (const BadNumber& c : cases) {
    const CliRun r = run_cli(c.command + " " + c.option + " " + c.value);
    EXPECT_EQ(r.code, 2) << c.option << " " << c.value << "\n" << r.err;
    EXPECT_NE(r.err.find("error: " + c.option + ": must be " + c.rule + " (got " + c.value + ")"), std::string::npos)
        << c.option << " " << c.value << "\n" << r.err;
    EXPECT_FALSE(fs::exists(d / "out")) << c.option << " " << c.value;  // refused before any work
  }
}

TEST(CliChecks, DirectoryAsCameraOrConfigIsNamed) {
  const fs::path d = testing::cli_temp_dir();
  const fs::path dir = d / "a_folder";
  fs::create_directories(dir);
  const std::string out = " --out " + quote((d / "out").string());
  // With --keyframe-every given, the run reaches the camera whatever keyframes.every defaults to.
  const std::string run = "run --keyframe-every 10 --dataset " + quote(d.string());
  const std::string expected = "error: " + dir.string() + ": is a directory, not a file";
  for (const std::string& args :
       {run + " --camera " + quote(dir.string()) + out, run + " --camera tum-fr3 --config " + quote(dir.string()) + out,
        "popup --image " + quote(kImage) + " --camera " + quote(dir.string()) + out,
        "popup --image " + quote(kImage) + " --camera " + quote(camera_file().string()) + " --config " +
            quote(dir.string()) + out}) {
    const CliRun r = run_cli(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(expected), std::string::npos) << args << "\n" << r.err;
    EXPECT_EQ(r.err.find("basic_filebuf"), std::string::npos) << r.err;
  }
}

TEST(CliChecks, DuplicateYamlKeysNameFileAndLine) {
  const fs::path d = testing::cli_temp_dir();
  const fs::path cfg = d / "run.yaml";
  std::ofstream(cfg) << "keyframes:\n  every: 5\noutputs: {}\nkeyframes:\n  every: 7\n";
  CliRun r = run_cli("run --dataset " + quote(d.string()) + " --camera tum-fr3 --config " + quote(cfg.string()) +
                     " --out " + quote((d / "out").string()));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("error: " + cfg.string() + ":4: duplicate key 'keyframes' (first at line 1)"), std::string::npos)
      << r.err;

  const fs::path cam = d / "cam.yaml";
  std::ofstream(cam) << "fx: 570\nfy: 570\ncx: 319.5\ncy: 239.5\nwidth: 640\nheight: 480\ncx: 300\n";
  r = run_cli("popup --image " + quote(kImage) + " --camera " + quote(cam.string()) + " --out " +
              quote((d / "out").string()));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("error: " + cam.string() + ":7: duplicate key 'cx' (first at line 3)"), std::string::npos)
      << r.err;
}

// A non-finite real in a configuration, an absurd count and an absurd calibration: exit 2 and
// one line naming the file (and line) and the option.
TEST(CliChecks, NonFiniteOptionsAbsurdCountsAndCalibrationsExit2) {
  const fs::path d = testing::cli_temp_dir();
  const std::string out = " --out " + quote((d / "out").string());
  const std::string run = "run --dataset " + quote(d.string()) + " --camera tum-fr3" + out + " --config ";
  const fs::path inf = d / "inf.yaml";
  std::ofstream(inf) << "motion:\n  sigma_rotation_deg: 10\n  sigma_translation: .inf\n";
  CliRun r = run_cli(run + quote(inf.string()));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("error: " + inf.string() +
                       ":3: option 'motion.sigma_translation' must be a finite number (got '.inf')"),
            std::string::npos)
      << r.err;

  const fs::path many = d / "many.yaml";
  std::ofstream(many) << "odometry:\n  features:\n    max_features: 2000000000\n";
  r = run_cli(run + quote(many.string()));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("features.max_features must be in [10, 100000]"), std::string::npos) << r.err;

  const fs::path cam = d / "cam.yaml";
  std::ofstream(cam) << "fx: 1e-300\nfy: 570\ncx: 319.5\ncy: 239.5\nwidth: 640\nheight: 480\n";
  r = run_cli("popup --image " + quote(kImage) + " --camera " + quote(cam.string()) + out);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("error: " + cam.string() + ":1: camera fx 1e-300 must be in [2.7926, 36668.4]"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(d / "out"));
}

// sim3 against a GT that never moves would score ~1e-15 m at scale ~1e-28;
// RPE in metres of an estimate that never moves has no pair at 1 m.
TEST(CliChecks, DegenerateEvaluationsExit2) {
  const fs::path d = testing::cli_temp_dir();
  const fs::path still = d / "still.txt";
  {
    std::ofstream f(still);
    f << std::fixed << std::setprecision(6);
    for (int k = 0; k < 50; ++k) f << 1305031102.175304 + 0.03 * k << " 1.3 0.6 1.6 0 0 0 1\n";
  }
  const fs::path moving = d / "moving.txt";
  {
    std::ofstream f(moving);
    f << std::fixed << std::setprecision(6);
    for (int k = 0; k < 50; ++k) f << 1305031102.175304 + 0.03 * k << " " << 0.1 * k << " 0.6 1.6 0 0 0 1\n";
  }
  CliRun r = run_cli("eval ate --align sim3 --gt " + quote(still.string()) + " --est " + quote(moving.string()));
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("error: " + still.string() + ": sim3 alignment: the ground-truth positions do not spread"),
            std::string::npos)
      << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;

  r = run_cli("eval rpe --delta 1 --delta-unit m --gt " + quote(moving.string()) + " --est " + quote(still.string()));
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("no pose pair is 1 m apart"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("the estimate travels 0 m in all"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(still.string()), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

}  // namespace
}  // namespace popslam
