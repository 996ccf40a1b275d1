// Trajectory reading/writing (io/trajectory.h): round trips in every format
// and every kind of bad input, which must name the file and the line.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>

#include "popslam/core/error.h"
#include "popslam/io/trajectory.h"

namespace popslam {
namespace {

namespace fs = std::filesystem;

fs::path own_temp_dir() { return fs::temp_directory_path() / ("popslam_traj_" + std::to_string(::getpid())); }

// Removes this process's scratch files when the run ends.
class ScratchCleanup : public ::testing::Environment {
 public:
  void TearDown() override { fs::remove_all(own_temp_dir()); }
};
const auto* const kCleanup = ::testing::AddGlobalTestEnvironment(new ScratchCleanup);

std::string temp_path(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = own_temp_dir();
  fs::create_directories(dir);
  return (dir / (std::string(info->name()) + "_" + name)).string();
}

std::string write_text(const std::string& name, const std::string& text) {
  const std::string p = temp_path(name);
  std::ofstream(p) << text;
  return p;
}

Trajectory random_trajectory(int n, double t0, double dt, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  Trajectory tr;
  for (int k = 0; k < n; ++k) {
    Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
    tr.push_back({t0 + dt * k, SE3(q.normalized(), Eigen::Vector3d(g(rng), g(rng), g(rng)) * 3.0)});
  }
  return tr;
}

// Same rotation up to the quaternion sign; coordinates to within tol.
void expect_pose_near(const SE3& a, const SE3& b, double tol) {
  EXPECT_LT((a.translation() - b.translation()).norm(), tol);
  EXPECT_LT((a.rotation() - b.rotation()).norm(), tol);
}

// Expects InputError whose file is `path` and whose line is `line`.
void expect_input_error(const std::string& path, TrajectoryFormat fmt, int line, const std::string& what_part) {
  try {
    read_trajectory(path, fmt);
    ADD_FAILURE() << "no error for " << path;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.line(), line) << e.what();
    const std::string expect_prefix = line > 0 ? path + ":" + std::to_string(line) + ":" : path + ":";
    EXPECT_EQ(std::string(e.what()).rfind(expect_prefix, 0), 0u) << e.what();
    EXPECT_NE(std::string(e.what()).find(what_part), std::string::npos) << e.what();
  }
}

TEST(TrajectoryIo, TumRoundTripIsExactAtEpochStamps) {
  // Epoch-sized stamps: %.9f prints 19 significant digits, more than the 17 a
  // double needs, so the stamp survives bit-exactly; poses use shortest
  // round-trip text, so only the reader's re-normalisation (1 ulp) remains.
  const Trajectory tr = random_trajectory(50, 1305031102.175304, 0.0333, 1);
  const std::string p = temp_path("tum.txt");
  write_trajectory(p, tr, TrajectoryFormat::kTum);
  const Trajectory back = read_trajectory(p, TrajectoryFormat::kTum);
  ASSERT_EQ(back.size(), tr.size());
  for (std::size_t k = 0; k < tr.size(); ++k) {
    EXPECT_EQ(back[k].t, tr[k].t);
    expect_pose_near(back[k].T_world_cam, tr[k].T_world_cam, 1e-14);
  }
}

TEST(TrajectoryIo, TumRoundTripSmallStampsToNanosecond) {
  const Trajectory tr = random_trajectory(20, 0.123456789123, 0.1, 2);
  const std::string p = temp_path("tum.txt");
  write_trajectory(p, tr, TrajectoryFormat::kTum);
  const Trajectory back = read_trajectory(p, TrajectoryFormat::kTum);
  ASSERT_EQ(back.size(), tr.size());
  for (std::size_t k = 0; k < tr.size(); ++k) EXPECT_NEAR(back[k].t, tr[k].t, 0.5e-9 + 1e-15);  // %.9f rounding
}

TEST(TrajectoryIo, KittiRoundTripGivesIndexStamps) {
  const Trajectory tr = random_trajectory(30, 0.0, 1.0, 3);
  const std::string p = temp_path("kitti.txt");
  write_trajectory(p, tr, TrajectoryFormat::kKitti);
  const Trajectory back = read_trajectory(p, TrajectoryFormat::kKitti);
  ASSERT_EQ(back.size(), tr.size());
  for (std::size_t k = 0; k < tr.size(); ++k) {
    EXPECT_EQ(back[k].t, static_cast<double>(k));
    // matrix -> quaternion -> matrix: a few ulps of the unit entries.
    expect_pose_near(back[k].T_world_cam, tr[k].T_world_cam, 1e-14);
  }
  std::ifstream in(p);
  std::string first;
  std::getline(in, first);
  int tokens = 0;
  for (std::size_t i = 0; i < first.size();) {
    while (i < first.size() && first[i] == ' ') ++i;
    if (i < first.size()) ++tokens;
    while (i < first.size() && first[i] != ' ') ++i;
  }
  EXPECT_EQ(tokens, 12);
}

TEST(TrajectoryIo, EurocRoundTripToOneUlpOfTheStamp) {
  const Trajectory tr = random_trajectory(40, 1403636579.763555584, 0.005, 4);
  const std::string p = temp_path("euroc.csv");
  write_trajectory(p, tr, TrajectoryFormat::kEuroc);
  const Trajectory back = read_trajectory(p, TrajectoryFormat::kEuroc);
  ASSERT_EQ(back.size(), tr.size());
  // Integer ns in the file; the double stamp has a 2.4e-7 s ulp at 1.4e9 s,
  // so the round trip is exact to within one ulp (plus the 0.5 ns rounding).
  const double ulp = std::nextafter(tr.back().t, 1e10) - tr.back().t;
  for (std::size_t k = 0; k < tr.size(); ++k) {
    EXPECT_NEAR(back[k].t, tr[k].t, ulp + 0.5e-9);
    expect_pose_near(back[k].T_world_cam, tr[k].T_world_cam, 1e-14);
  }
}

TEST(TrajectoryIo, EurocReadsWFirstNanosecondsAndIgnoresExtraColumns) {
  // The EuRoC state ground truth has velocity and bias columns after q.
  const std::string p = write_text("gt.csv",
                                   "#timestamp, p_x, p_y, p_z, q_w, q_x, q_y, q_z, v_x, v_y, v_z\n"
                                   "1403636579763555584,4.688319,-1.786938,0.783338,0.534108,-0.153029,-0.827383,"
                                   "-0.082152,-0.027876,0.033207,0.800006\n"
                                   "1403636579768555520, 1, 2, 3, 0, 0, 0, 1\n");
  const Trajectory tr = read_trajectory(p, TrajectoryFormat::kEuroc);
  ASSERT_EQ(tr.size(), 2u);
  EXPECT_NEAR(tr[0].t, 1403636579.763555584, 2.4e-7);  // one ulp at this magnitude
  EXPECT_NEAR(tr[1].t - tr[0].t, 0.004999936, 4.8e-7);
  const Eigen::Quaterniond q0 = Eigen::Quaterniond(0.534108, -0.153029, -0.827383, -0.082152).normalized();
  EXPECT_NEAR(std::abs(tr[0].T_world_cam.quaternion().dot(q0)), 1.0, 1e-12);
  EXPECT_NEAR(tr[0].T_world_cam.translation().x(), 4.688319, 1e-15);
  // (w, x, y, z) = (0, 0, 0, 1): 180 degrees about z.
  EXPECT_NEAR(std::abs(tr[1].T_world_cam.quaternion().z()), 1.0, 1e-15);
}

TEST(TrajectoryIo, TumAcceptsCommentsTabsCommasAndCrlf) {
  const std::string p = write_text("mixed.txt",
                                   "# comment line\n"
                                   "\n"
                                   "1.0\t0.5\t0\t0\t0\t0\t0\t1\n"
                                   "  # indented comment\n"
                                   "2.0,1.5,0,0,0,0,0.7071067811865476,0.7071067811865476\r\n"
                                   "3.0 , 2.5 , 0 , 0 , 0 , 0 , 0 , 1\n");
  const Trajectory tr = read_trajectory(p, TrajectoryFormat::kTum);
  ASSERT_EQ(tr.size(), 3u);
  EXPECT_EQ(tr[1].t, 2.0);
  EXPECT_EQ(tr[2].T_world_cam.translation().x(), 2.5);
  // 90 degrees about z maps x to y.
  EXPECT_NEAR((tr[1].T_world_cam.rotation() * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 0,
              1e-15);
}

TEST(TrajectoryIo, ReadsTheSharedGroundTruth) {
  const Trajectory tr =
      read_trajectory(std::string(POPSLAM_SHARED_DIR) + "/data/trajectories/freiburg1_xyz-groundtruth.txt");
  ASSERT_EQ(tr.size(), 3000u);  // 3003 lines, 3 of them comments
  EXPECT_EQ(tr.front().t, 1305031098.6659);
  EXPECT_EQ(tr.front().T_world_cam.translation().z(), 1.6380);
}

TEST(TrajectoryIo, RepeatedStampKeepsTheLaterPoseAsTumTools) {
  const std::string p = write_text("dup.txt", "1 0 0 0 0 0 0 1\n2 5 0 0 0 0 0 1\n2 7 0 0 0 0 0 1\n3 0 0 0 0 0 0 1\n");
  const Trajectory tr = read_trajectory(p);
  ASSERT_EQ(tr.size(), 3u);
  EXPECT_EQ(tr[1].t, 2.0);
  EXPECT_EQ(tr[1].T_world_cam.translation().x(), 7.0);
}

TEST(TrajectoryIo, EmptyFileIsAnEmptyTrajectory) {
  const std::string p = write_text("empty.txt", "# only a comment\n");
  EXPECT_TRUE(read_trajectory(p).empty());
}

TEST(TrajectoryIo, BadInputsNameFileAndLine) {
  const std::string good = "1 0 0 0 0 0 0 1\n";
  auto tum = TrajectoryFormat::kTum;
  expect_input_error(temp_path("does_not_exist.txt"), tum, 0, "cannot open");
  expect_input_error(write_text("word.txt", "# c\n" + good + "2 0 0 zero 0 0 0 1\n"), tum, 3, "'zero'");
  expect_input_error(write_text("short.txt", good + "2 0 0 0 0 0 1\n"), tum, 2, "got 7");
  expect_input_error(write_text("long.txt", good + "2 0 0 0 0 0 0 1 9\n"), tum, 2, "got 9");
  expect_input_error(write_text("nan.txt", good + "2 nan 0 0 0 0 0 1\n"), tum, 2, "'nan'");
  expect_input_error(write_text("back.txt", good + "3 0 0 0 0 0 0 1\n2 0 0 0 0 0 0 1\n"), tum, 3, "goes back");
  expect_input_error(write_text("qbig.txt", good + "2 0 0 0 0 0 0 2\n"), tum, 2, "quaternion norm 2");
  expect_input_error(write_text("qzero.txt", good + "2 0 0 0 0 0 0 0\n"), tum, 2, "quaternion norm 0");
  // Just outside the 1e-2 tolerance: 1.011.
  expect_input_error(write_text("qoff.txt", "1 0 0 0 0 0 0 1.011\n"), tum, 1, "quaternion norm");

  auto kitti = TrajectoryFormat::kKitti;
  const std::string kgood = "1 0 0 0 0 1 0 0 0 0 1 0\n";
  expect_input_error(write_text("k11.txt", kgood + "1 0 0 0 0 1 0 0 0 0 1\n"), kitti, 2, "got 11");
  expect_input_error(write_text("kscale.txt", kgood + "2 0 0 0 0 2 0 0 0 0 2 0\n"), kitti, 2, "not a rotation");
  expect_input_error(write_text("kmirror.txt", kgood + "-1 0 0 0 0 1 0 0 0 0 1 0\n"), kitti, 2, "not a rotation");

  auto euroc = TrajectoryFormat::kEuroc;
  expect_input_error(write_text("efloat.csv", "#h\n1.5e9,0,0,0,1,0,0,0\n"), euroc, 2, "nanosecond");
  expect_input_error(write_text("eneg.csv", "-5,0,0,0,1,0,0,0\n"), euroc, 1, "nanosecond");
  expect_input_error(write_text("e7.csv", "5,0,0,0,1,0,0\n"), euroc, 1, "at least 8");
  expect_input_error(write_text("eorder.csv", "5,0,0,0,1,0,0,0\n4,0,0,0,1,0,0,0\n"), euroc, 2, "goes back");
}

TEST(TrajectoryIo, UnknownFormatNameThrows) {
  EXPECT_EQ(parse_trajectory_format("euroc"), TrajectoryFormat::kEuroc);
  EXPECT_THROW(parse_trajectory_format("TUM "), Error);
}

}  // namespace
}  // namespace popslam
