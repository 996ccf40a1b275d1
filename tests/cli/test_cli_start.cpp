// `popslam run` started without ground truth (start.from = vp): frames that
// cannot start the map (no floor in view, no vertical vanishing point) are
// skipped with a log line saying why, a sequence that never allows a start
// exits 2, and stats.json reports the start (docs/start.md).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "cli_run.h"
#include "popslam/io/sequence.h"
#include "popslam/io/trajectory.h"

namespace popslam {
namespace {

namespace fs = std::filesystem;
using testing::CliRun;
using testing::quote;
using testing::run_cli;

// The synthetic room at 320x240, `frames` frames at 30 Hz, in the test's scratch folder.
fs::path room(int frames) {
  const fs::path d = testing::cli_temp_dir() / "room";
  const CliRun r = run_cli("synth --preset room --width 320 --image-height 240 --samples 1 --frames " +
                           std::to_string(frames) + " --out " + quote(d.string()));
  EXPECT_EQ(r.code, 0) << r.err;
  return d;
}

std::vector<SequenceFrame> frames_of(const fs::path& d) { return read_sequence(d.string()).frames; }

// A featureless grey picture in place of frame i: a camera against a blank
// wall or the ceiling (no line, no floor).
void blank(const SequenceFrame& f) {
  ASSERT_TRUE(cv::imwrite(f.rgb_path, cv::Mat(240, 320, CV_8UC3, cv::Scalar(170, 170, 170))));
}

nlohmann::json stats(const fs::path& out) { return nlohmann::json::parse(testing::slurp(out / "stats.json")); }

std::string run_args(const fs::path& d, const fs::path& out, const std::string& extra = "") {
  return "run --dataset " + quote(d.string()) + " --camera " + quote((d / "calib.yaml").string()) +
         " --keyframe-every 5 --no-progress " + extra + " --out " + quote(out.string());
}

TEST(CliStart, FramesWithoutAVanishingPointStartLater) {
  const fs::path d = room(40);
  const std::vector<SequenceFrame> f = frames_of(d);
  for (int i = 0; i < 8; ++i) blank(f[static_cast<std::size_t>(i)]);
  const fs::path out = testing::cli_temp_dir() / "out";
  const CliRun r = run_cli(run_args(d, out));
  ASSERT_EQ(r.code, 0) << r.err;
  // Keyframes every 5th frame: frames 0 and 5 are blank, 10 is the first that can start.
  const std::string log = r.out + r.err;
  EXPECT_NE(log.find("frame 0 (" + f[0].stem() + ") cannot start the map: no vertical vanishing point"), std::string::npos)
      << log;
  EXPECT_NE(log.find("starting at frame 10"), std::string::npos) << log;
  const nlohmann::json s = stats(out);
  EXPECT_EQ(s["start"]["frame"], 10);
  EXPECT_EQ(s["start"]["skipped"], 2);
  const Trajectory t = read_trajectory((out / "trajectory.txt").string());
  ASSERT_FALSE(t.empty());
  EXPECT_DOUBLE_EQ(t.front().t, f[10].timestamp);
}

TEST(CliStart, FramesWithoutFloorStartLater) {
  const fs::path d = room(40);
  const std::vector<SequenceFrame> f = frames_of(d);
  // The room's own floor masks (segment backend masks): the first frames' empty.
  for (int i = 0; i < 6; ++i)
    ASSERT_TRUE(cv::imwrite((d / "masks" / (f[static_cast<std::size_t>(i)].stem() + ".png")).string(),
                            cv::Mat(240, 320, CV_8UC1, cv::Scalar(0))));
  const fs::path out = testing::cli_temp_dir() / "out";
  const CliRun r = run_cli(run_args(d, out, "--masks " + quote((d / "masks").string())));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string log = r.out + r.err;
  EXPECT_NE(log.find("cannot start the map: the floor covers 0.0 % of the image"), std::string::npos) << log;
  const nlohmann::json s = stats(out);
  EXPECT_EQ(s["start"]["frame"], 10);
  EXPECT_EQ(s["start"]["skipped"], 2);
  EXPECT_NE(s["start"]["skipped_because"].get<std::string>().find("floor"), std::string::npos);
}

TEST(CliStart, SequenceThatNeverAllowsAStartExits2) {
  const fs::path d = room(12);
  for (const SequenceFrame& f : frames_of(d)) blank(f);
  const fs::path out = testing::cli_temp_dir() / "out";
  const CliRun r = run_cli(run_args(d, out));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("no frame of the 3 from frame 0 can start the map"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no vertical vanishing point"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out / "trajectory.txt"));
}

TEST(CliStart, StatsReportTheStartsGravityAgainstTheGroundTruth) {
  const fs::path d = room(30);
  const fs::path out = testing::cli_temp_dir() / "out";
  const CliRun r = run_cli(run_args(d, out));
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json s = stats(out)["start"];
  // The same angle from the outputs: the first pose's up against the
  // synthetic ground truth's (its world is z up with the floor at z = 0).
  const Trajectory t = read_trajectory((out / "trajectory.txt").string());
  const Trajectory gt = read_trajectory((out / "groundtruth_keyframes.txt").string());
  ASSERT_FALSE(t.empty());
  ASSERT_FALSE(gt.empty());
  const Eigen::Vector3d up = t.front().T_world_cam.rotation().transpose() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d up_gt = gt.front().T_world_cam.rotation().transpose() * Eigen::Vector3d::UnitZ();
  const double expected = std::atan2(up.cross(up_gt).norm(), up.dot(up_gt)) * 180 / M_PI;
  // The reported angle is against the RANSAC floor of the rendered depth
  // (any GT world convention), which is level to 0.04 deg at 640x480 and to
  // about 0.1 deg on these 320x240 frames (3 mm depth noise).
  EXPECT_NEAR(s["gravity_error_vs_gt_deg"].get<double>(), expected, 0.15);
  EXPECT_EQ(s["frame"], 0);
  EXPECT_EQ(s["skipped"], 0);
}

}  // namespace
}  // namespace popslam
