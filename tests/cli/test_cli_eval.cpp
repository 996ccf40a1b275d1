// `popslam eval ate|rpe` end to end: the real binary on the shared TUM
// trajectories and on bad inputs (exit code 2, message naming file and line).
#include <gtest/gtest.h>

#include "cli_run.h"
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>

#include "popslam/eval/ate.h"
#include "popslam/eval/rpe.h"

namespace popslam {
namespace {

namespace fs = std::filesystem;
const std::string kDir = std::string(POPSLAM_SHARED_DIR) + "/data/trajectories/";
const std::string kGt1 = kDir + "freiburg1_xyz-groundtruth.txt";
const std::string kEst1 = kDir + "freiburg1_xyz-rgbdslam.txt";
const std::string kGt2 = kDir + "fr2_desk_groundtruth.txt";
const std::string kEst2 = kDir + "fr2_desk_ORB_kf_mono.txt";

using testing::CliRun;
using testing::quote;
using testing::slurp;
CliRun run(const std::string& args) { return testing::run_cli(args); }
fs::path temp_dir() { return testing::cli_temp_dir(); }

// Removes this process's scratch files when the run ends.
class ScratchCleanup : public ::testing::Environment {
 public:
  void TearDown() override { fs::remove_all(testing::cli_temp_root()); }
};
const auto* const kCleanup = ::testing::AddGlobalTestEnvironment(new ScratchCleanup);

std::set<std::string> keys(const nlohmann::json& j) {
  std::set<std::string> k;
  for (auto it = j.begin(); it != j.end(); ++it) k.insert(it.key());
  return k;
}

const std::set<std::string> kAteKeys = {"rmse", "mean", "median", "std", "min", "max", "pairs", "scale", "gt_length"};

TEST(CliEval, AteJsonFr1XyzSe3) {
  const CliRun r = run("eval ate --gt " + quote(kGt1) + " --est " + quote(kEst1) + " --align se3 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);  // one object, nothing else on stdout
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(keys(j), kAteKeys);
  // The CLI must print what the library computes (JSON keeps full precision).
  AteOptions opt;
  const AteResult lib = evaluate_ate_files(kGt1, kEst1, TrajectoryFormat::kTum, opt);
  EXPECT_DOUBLE_EQ(j["rmse"].get<double>(), lib.stats.rmse);
  EXPECT_DOUBLE_EQ(j["median"].get<double>(), lib.stats.median);
  EXPECT_DOUBLE_EQ(j["gt_length"].get<double>(), lib.gt_length);
  EXPECT_EQ(j["pairs"].get<int>(), static_cast<int>(lib.pairs));
  EXPECT_EQ(j["scale"].get<double>(), 1.0);
  // RGBD-SLAM on fr1/xyz: a few centimetres.
  EXPECT_GT(j["rmse"].get<double>(), 0.01);
  EXPECT_LT(j["rmse"].get<double>(), 0.05);
}

TEST(CliEval, AteJsonFr2DeskMonoSim3HasScale) {
  const CliRun r = run("eval ate --gt " + quote(kGt2) + " --est " + quote(kEst2) + " --align sim3 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(keys(j), kAteKeys);
  AteOptions opt;
  opt.align = AlignMode::kSim3;
  const AteResult lib = evaluate_ate_files(kGt2, kEst2, TrajectoryFormat::kTum, opt);
  EXPECT_DOUBLE_EQ(j["scale"].get<double>(), lib.scale);
  EXPECT_DOUBLE_EQ(j["rmse"].get<double>(), lib.stats.rmse);
  EXPECT_NE(j["scale"].get<double>(), 1.0);  // monocular: arbitrary scale
}

TEST(CliEval, AteTextPrintsOneLinePerFigure) {
  const CliRun r = run("eval ate --gt " + quote(kGt1) + " --est " + quote(kEst1));
  ASSERT_EQ(r.code, 0) << r.err;
  std::istringstream in(r.out);
  std::string line;
  std::vector<std::string> names;
  while (std::getline(in, line)) names.push_back(line.substr(0, line.find(' ')));
  EXPECT_EQ(names, (std::vector<std::string>{"rmse", "mean", "median", "std", "min", "max", "pairs", "scale",
                                             "gt_length"}));
}

TEST(CliEval, RpeJsonKeys) {
  const CliRun r = run("eval rpe --gt " + quote(kGt1) + " --est " + quote(kEst1) + " --delta 1 --delta-unit s --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  std::set<std::string> expect = {"pairs"};
  for (const char* p : {"trans_", "rot_"})
    for (const char* s : {"rmse", "mean", "median", "std", "min", "max"}) expect.insert(std::string(p) + s);
  EXPECT_EQ(keys(j), expect);
  RpeOptions opt;
  opt.delta = 1;
  opt.delta_unit = DeltaUnit::kSeconds;
  const RpeResult lib = evaluate_rpe_files(kGt1, kEst1, TrajectoryFormat::kTum, opt);
  EXPECT_EQ(j["pairs"].get<std::size_t>(), lib.pairs.size());
  EXPECT_DOUBLE_EQ(j["trans_rmse"].get<double>(), lib.trans.rmse);
  EXPECT_DOUBLE_EQ(j["rot_rmse"].get<double>(), lib.rot_deg.rmse);
}

TEST(CliEval, EurocAndKittiFormatsGiveTheTumFigures) {
  const Trajectory gt = read_trajectory(kGt2), est = read_trajectory(kEst2);
  const fs::path d = temp_dir();
  write_trajectory((d / "gt.csv").string(), gt, TrajectoryFormat::kEuroc);
  write_trajectory((d / "est.csv").string(), est, TrajectoryFormat::kEuroc);
  const CliRun tum = run("eval ate --gt " + quote(kGt2) + " --est " + quote(kEst2) + " --align sim3 --json");
  const CliRun euroc = run("eval ate --gt " + quote((d / "gt.csv").string()) + " --est " +
                           quote((d / "est.csv").string()) + " --align sim3 --format euroc --json");
  ASSERT_EQ(tum.code, 0) << tum.err;
  ASSERT_EQ(euroc.code, 0) << euroc.err;
  const auto a = nlohmann::json::parse(tum.out), b = nlohmann::json::parse(euroc.out);
  EXPECT_EQ(a["pairs"], b["pairs"]);
  // Same poses (shortest round-trip text); stamps move by < 1 us, which
  // changes no association at 0.02 s here, so the figures agree to rounding.
  EXPECT_NEAR(a["rmse"].get<double>(), b["rmse"].get<double>(), 1e-12);
  EXPECT_NEAR(a["scale"].get<double>(), b["scale"].get<double>(), 1e-12);

  // KITTI has no stamps (pose i at t = i): the associated GT poses, written
  // one per estimate pose, pair by index.
  AteOptions opt;
  opt.align = AlignMode::kSim3;
  const AteResult lib = compute_ate(gt, est, opt);
  Trajectory g2, e2;
  for (const auto& [i, j] : lib.matches) g2.push_back(gt[i]), e2.push_back(est[j]);
  write_trajectory((d / "gt.kitti").string(), g2, TrajectoryFormat::kKitti);
  write_trajectory((d / "est.kitti").string(), e2, TrajectoryFormat::kKitti);
  const CliRun kitti = run("eval ate --gt " + quote((d / "gt.kitti").string()) + " --est " +
                           quote((d / "est.kitti").string()) + " --align sim3 --format kitti --json");
  ASSERT_EQ(kitti.code, 0) << kitti.err;
  const auto k = nlohmann::json::parse(kitti.out);
  EXPECT_EQ(k["pairs"], a["pairs"]);
  EXPECT_NEAR(k["rmse"].get<double>(), a["rmse"].get<double>(), 1e-12);
}

TEST(CliEval, MissingFileExits2NamingIt) {
  const std::string missing = (temp_dir() / "nope.txt").string();
  const CliRun r = run("eval ate --gt " + quote(kGt1) + " --est " + quote(missing));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(missing + ": cannot open"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
}

TEST(CliEval, MalformedLineExits2NamingFileAndLine) {
  const fs::path bad = temp_dir() / "bad.txt";
  std::ofstream(bad) << "# header\n1305031102.160407 1.34 0.62 1.66 0.65 0.61 -0.29 -0.32\n"
                        "1305031102.194330 1.34 oops 1.65 0.65 0.61 -0.29 -0.32\n";
  for (const std::string cmd : {"ate", "rpe --delta 1 --delta-unit f"}) {
    const CliRun r = run("eval " + cmd + " --gt " + quote(kGt1) + " --est " + quote(bad.string()));
    EXPECT_EQ(r.code, 2) << cmd;
    EXPECT_NE(r.err.find(bad.string() + ":3:"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("'oops'"), std::string::npos) << r.err;
  }
}

TEST(CliEval, NoAssociatedPairsExits2) {
  // The fr2/desk keyframes against the fr1/xyz ground truth: two months apart.
  const CliRun r = run("eval ate --gt " + quote(kGt1) + " --est " + quote(kEst2));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("no estimated pose is within 0.02 s"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(kEst2), std::string::npos) << r.err;
}

TEST(CliEval, BadOptionValuesExit2) {
  EXPECT_EQ(run("eval ate --gt " + quote(kGt1) + " --est " + quote(kEst1) + " --align affine").code, 2);
  EXPECT_EQ(run("eval rpe --gt " + quote(kGt1) + " --est " + quote(kEst1) + " --delta 1 --delta-unit rad").code, 2);
  const CliRun r = run("eval rpe --gt " + quote(kGt1) + " --est " + quote(kEst1) + " --delta 1.5 --delta-unit f");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("integer"), std::string::npos) << r.err;
}

TEST(CliEval, RpeHelpDocumentsPairSelection) {
  const CliRun r = run("eval rpe --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("j = n-1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(P_j^-1 P_i)^-1 (Q_j^-1 Q_i)"), std::string::npos) << r.out;
}

// The shipped configs/default.yaml (the README's list of every option) is
// what `popslam config --defaults` prints: options added without it drift
// out of the documented file (loop_closure and object_tops had).
TEST(CliConfig, ShippedDefaultsFileMatchesTheBinary) {
  const CliRun r = run("config --defaults");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, slurp(fs::path(POPSLAM_SOURCE_DIR) / "configs" / "default.yaml"))
      << "regenerate it: popslam config --defaults > configs/default.yaml";
}

}  // namespace
}  // namespace popslam
