// ATE and RPE (eval/ate.h, eval/rpe.h) against reference computations written
// here independently of the library:
//  - association: brute force over all |gt| x |est| pairs, as associate.py;
//  - rotation: Horn's closed-form quaternion (J. Opt. Soc. Am. A 4(4), 1987):
//    the eigenvector of the largest eigenvalue of the 4x4 matrix N;
//  - scale: Horn's asymmetric least-squares scale given R, and a direct
//    Umeyama (1991) from its formulas, which must agree with each other;
//  - RPE: 4x4 homogeneous matrices, brute-force closest-index search and
//    evaluate_rpe.py's arccos((tr R - 1)/2) angle.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <tuple>

#include "popslam/core/error.h"
#include "popslam/core/error_stats.h"
#include "popslam/eval/ate.h"
#include "popslam/eval/rpe.h"
#include "popslam/io/trajectory.h"

namespace popslam {
namespace {

const std::string kDir = std::string(POPSLAM_SHARED_DIR) + "/data/trajectories/";

// ---------------------------------------------------------------- references
std::vector<std::pair<std::size_t, std::size_t>> ref_associate(const Trajectory& gt, const Trajectory& est,
                                                                double max_diff) {
  std::vector<std::tuple<double, double, double, std::size_t, std::size_t>> cand;
  for (std::size_t i = 0; i < gt.size(); ++i)
    for (std::size_t j = 0; j < est.size(); ++j) {
      const double d = std::abs(gt[i].t - est[j].t);
      if (d < max_diff) cand.emplace_back(d, gt[i].t, est[j].t, i, j);
    }
  std::sort(cand.begin(), cand.end());
  std::vector<bool> ua(gt.size()), ub(est.size());
  std::vector<std::pair<std::size_t, std::size_t>> out;
  for (const auto& c : cand) {
    const std::size_t i = std::get<3>(c), j = std::get<4>(c);
    if (ua[i] || ub[j]) continue;
    ua[i] = ub[j] = true;
    out.emplace_back(i, j);
  }
  std::sort(out.begin(), out.end());
  return out;
}

struct RefAte {
  double rmse = 0, mean = 0, median = 0, std = 0, min = 0, max = 0, scale = 1, gt_length = 0;
  std::size_t pairs = 0;
  double umeyama_scale = 1;
};

// Horn's quaternion rotation taking the centred est points m onto the centred gt points d.
Eigen::Matrix3d horn_rotation(const std::vector<Eigen::Vector3d>& m, const std::vector<Eigen::Vector3d>& d) {
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();  // M(a, b) = S_ab = sum m_a d_b
  for (std::size_t k = 0; k < m.size(); ++k) M += m[k] * d[k].transpose();
  const double Sxx = M(0, 0), Sxy = M(0, 1), Sxz = M(0, 2), Syx = M(1, 0), Syy = M(1, 1), Syz = M(1, 2),
               Szx = M(2, 0), Szy = M(2, 1), Szz = M(2, 2);
  Eigen::Matrix4d N;
  N << Sxx + Syy + Szz, Syz - Szy, Szx - Sxz, Sxy - Syx,  //
      Syz - Szy, Sxx - Syy - Szz, Sxy + Syx, Szx + Sxz,   //
      Szx - Sxz, Sxy + Syx, -Sxx + Syy - Szz, Syz + Szy,  //
      Sxy - Syx, Szx + Sxz, Syz + Szy, -Sxx - Syy + Szz;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(N);
  const Eigen::Vector4d q = es.eigenvectors().col(3);  // eigenvalues ascending
  return Eigen::Quaterniond(q(0), q(1), q(2), q(3)).normalized().toRotationMatrix();
}

RefAte ref_ate(const Trajectory& gt, const Trajectory& est, const std::string& align, double max_diff = 0.02) {
  const auto m = ref_associate(gt, est, max_diff);
  RefAte r;
  r.pairs = m.size();
  std::vector<Eigen::Vector3d> P(m.size()), G(m.size());
  Eigen::Vector3d mp = Eigen::Vector3d::Zero(), mg = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < m.size(); ++k) {
    P[k] = est[m[k].second].T_world_cam.translation();
    G[k] = gt[m[k].first].T_world_cam.translation();
    mp += P[k] / double(m.size());
    mg += G[k] / double(m.size());
  }
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  double s = 1;
  if (align != "none") {
    std::vector<Eigen::Vector3d> pc(m.size()), gc(m.size());
    for (std::size_t k = 0; k < m.size(); ++k) pc[k] = P[k] - mp, gc[k] = G[k] - mg;
    R = horn_rotation(pc, gc);
    if (align == "sim3") {
      double num = 0, den = 0;  // argmin_s sum |gc - s R pc|^2
      for (std::size_t k = 0; k < m.size(); ++k) num += gc[k].dot(R * pc[k]), den += pc[k].squaredNorm();
      s = num / den;
      // Umeyama, written from the paper: Sigma = (1/n) sum gc pc^T = U D V^T,
      // c = tr(D S) / sigma_p^2.
      Eigen::Matrix3d Sigma = Eigen::Matrix3d::Zero();
      for (std::size_t k = 0; k < m.size(); ++k) Sigma += gc[k] * pc[k].transpose() / double(m.size());
      Eigen::JacobiSVD<Eigen::Matrix3d> svd(Sigma, Eigen::ComputeFullU | Eigen::ComputeFullV);
      const double sign = (svd.matrixU().determinant() * svd.matrixV().determinant()) < 0 ? -1 : 1;
      const Eigen::Vector3d dv = svd.singularValues();
      r.umeyama_scale = (dv(0) + dv(1) + sign * dv(2)) / (den / double(m.size()));
    }
    t = mg - s * R * mp;
  }
  r.scale = s;
  std::vector<double> e;
  for (std::size_t k = 0; k < m.size(); ++k) e.push_back((s * R * P[k] + t - G[k]).norm());
  for (std::size_t k = 1; k < m.size(); ++k) r.gt_length += (G[k] - G[k - 1]).norm();
  double sum = 0, sum2 = 0;
  for (double v : e) sum += v, sum2 += v * v;
  r.mean = sum / e.size();
  r.rmse = std::sqrt(sum2 / e.size());
  double var = 0;
  for (double v : e) var += (v - r.mean) * (v - r.mean);
  r.std = std::sqrt(var / e.size());
  std::vector<double> sorted = e;
  std::sort(sorted.begin(), sorted.end());
  r.min = sorted.front();
  r.max = sorted.back();
  const std::size_t h = sorted.size() / 2;
  r.median = sorted.size() % 2 ? sorted[h] : (sorted[h - 1] + sorted[h]) / 2;
  return r;
}

void expect_ate_matches(const AteResult& a, const RefAte& r, double tol) {
  EXPECT_EQ(a.pairs, r.pairs);
  EXPECT_NEAR(a.stats.rmse, r.rmse, tol);
  EXPECT_NEAR(a.stats.mean, r.mean, tol);
  EXPECT_NEAR(a.stats.median, r.median, tol);
  EXPECT_NEAR(a.stats.std, r.std, tol);
  EXPECT_NEAR(a.stats.min, r.min, tol);
  EXPECT_NEAR(a.stats.max, r.max, tol);
  EXPECT_NEAR(a.gt_length, r.gt_length, tol);
}

// ------------------------------------------------------------ real data ATE
// Two exact closed forms (SVD vs quaternion eigenvector) differ only by
// rounding, ~1e-12 m here; 1e-9 m is far inside the 1e-6 m requirement.
constexpr double kAgree = 1e-9;

TEST(Ate, Fr1XyzRgbdslamSe3MatchesHornReference) {
  const Trajectory gt = read_trajectory(kDir + "freiburg1_xyz-groundtruth.txt");
  const Trajectory est = read_trajectory(kDir + "freiburg1_xyz-rgbdslam.txt");
  AteOptions opt;
  opt.align = AlignMode::kSe3;
  const AteResult a = compute_ate(gt, est, opt);
  const RefAte r = ref_ate(gt, est, "se3");
  expect_ate_matches(a, r, kAgree);
  EXPECT_EQ(a.scale, 1.0);
  std::printf("fr1/xyz rgbdslam se3: rmse %.6f mean %.6f median %.6f max %.6f pairs %zu gt_length %.4f\n",
              a.stats.rmse, a.stats.mean, a.stats.median, a.stats.max, a.pairs, a.gt_length);
  // Plain-language check: RGBD-SLAM on fr1/xyz is known to be accurate to a
  // few centimetres (TUM/evo examples); 1..5 cm brackets that.
  EXPECT_GT(a.stats.rmse, 0.01);
  EXPECT_LT(a.stats.rmse, 0.05);
  // GT is at 100 Hz over the whole run: all but a couple of the 788 estimate
  // stamps find a GT stamp within 20 ms.
  EXPECT_GE(a.pairs, est.size() - 5);
}

TEST(Ate, Fr2DeskOrbMonoSim3MatchesHornAndUmeyamaReferences) {
  const Trajectory gt = read_trajectory(kDir + "fr2_desk_groundtruth.txt");
  const Trajectory est = read_trajectory(kDir + "fr2_desk_ORB_kf_mono.txt");
  AteOptions opt;
  opt.align = AlignMode::kSim3;
  const AteResult a = compute_ate(gt, est, opt);
  const RefAte r = ref_ate(gt, est, "sim3");
  expect_ate_matches(a, r, kAgree);
  // Horn's LS scale and Umeyama's tr(DS)/sigma^2 are the same quantity.
  EXPECT_NEAR(r.scale, r.umeyama_scale, 1e-9 * r.scale);
  EXPECT_NEAR(a.scale, r.scale, 1e-9 * r.scale);
  std::printf("fr2/desk ORB mono sim3: rmse %.6f mean %.6f median %.6f max %.6f pairs %zu scale %.6f gt_length %.4f\n",
              a.stats.rmse, a.stats.mean, a.stats.median, a.stats.max, a.pairs, a.scale, a.gt_length);
  // A monocular estimate without scale alignment is far off; with it, ORB-SLAM
  // keyframes on fr2/desk are at centimetre level.
  EXPECT_LT(a.stats.rmse, 0.05);
  opt.align = AlignMode::kSe3;
  EXPECT_GT(compute_ate(gt, est, opt).stats.rmse, 2 * a.stats.rmse);
}

TEST(Ate, Fr1XyzOrbMonoSim3MatchesReference) {
  const Trajectory gt = read_trajectory(kDir + "freiburg1_xyz-groundtruth.txt");
  const Trajectory est = read_trajectory(kDir + "freiburg1_xyz-ORB_kf_mono.txt");
  AteOptions opt;
  opt.align = AlignMode::kSim3;
  const AteResult a = compute_ate(gt, est, opt);
  const RefAte r = ref_ate(gt, est, "sim3");
  expect_ate_matches(a, r, kAgree);
  EXPECT_NEAR(a.scale, r.scale, 1e-9 * r.scale);
  std::printf("fr1/xyz ORB mono sim3: rmse %.6f pairs %zu scale %.6f\n", a.stats.rmse, a.pairs, a.scale);
}

TEST(Ate, NoAlignmentMatchesReference) {
  const Trajectory gt = read_trajectory(kDir + "freiburg1_xyz-groundtruth.txt");
  const Trajectory est = read_trajectory(kDir + "freiburg1_xyz-rgbdslam.txt");
  AteOptions opt;
  opt.align = AlignMode::kNone;
  const AteResult a = compute_ate(gt, est, opt);
  expect_ate_matches(a, ref_ate(gt, est, "none"), kAgree);
  // Alignment minimises the sum of squares, so it can only lower the rmse.
  opt.align = AlignMode::kSe3;
  EXPECT_LE(compute_ate(gt, est, opt).stats.rmse, a.stats.rmse);
}

TEST(Ate, MaxDiffChangesAssociationLikeTheReference) {
  const Trajectory gt = read_trajectory(kDir + "fr2_desk_groundtruth.txt");
  const Trajectory est = read_trajectory(kDir + "fr2_desk_ORB_kf_mono.txt");
  AteOptions opt;
  opt.align = AlignMode::kSim3;
  opt.max_diff = 0.004;  // below half the ~10 ms GT spacing: some keyframes lose their match
  const AteResult a = compute_ate(gt, est, opt);
  const RefAte r = ref_ate(gt, est, "sim3", 0.004);
  expect_ate_matches(a, r, kAgree);
  EXPECT_LT(a.pairs, est.size());
  EXPECT_GT(a.pairs, 10u);
}

// ------------------------------------------------------------ synthetic ATE
Trajectory wavy_trajectory(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 0.02);
  Trajectory tr;
  for (int k = 0; k < n; ++k) {
    const double a = 0.1 * k;
    const Eigen::Vector3d p(std::cos(a) + g(rng), std::sin(1.3 * a) + g(rng), 0.3 * std::sin(0.7 * a) + 1.2);
    tr.push_back({100.0 + 0.1 * k, SE3(Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ())), p)});
  }
  return tr;
}

TEST(Ate, KnownSim3GivesZeroErrorAndTheInverseScale) {
  const Trajectory gt = wavy_trajectory(80, 5);
  const double s = 2.5;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(4, -1, 0.5);
  Trajectory est = gt;
  for (auto& p : est) {
    const Eigen::Vector3d q = s * R * gt[&p - est.data()].T_world_cam.translation() + t;
    p.T_world_cam.translation() = q;
  }
  AteOptions opt;
  opt.align = AlignMode::kSim3;
  const AteResult a = compute_ate(gt, est, opt);
  // est = s R gt + t exactly, so gt = (1/s) R^T (est - t): zero error up to rounding.
  EXPECT_LT(a.stats.rmse, 1e-12);
  EXPECT_NEAR(a.scale, 1 / s, 1e-12);
  EXPECT_LT((a.alignment.R - R.transpose()).norm(), 1e-12);
  EXPECT_EQ(a.pairs, 80u);
  // se3 cannot undo the scale.
  opt.align = AlignMode::kSe3;
  EXPECT_GT(compute_ate(gt, est, opt).stats.rmse, 0.1);
}

TEST(Ate, KnownRigidMotionGivesZeroErrorWithSe3) {
  const Trajectory gt = wavy_trajectory(60, 6);
  const SE3 T(Eigen::Quaterniond(Eigen::AngleAxisd(2.0, Eigen::Vector3d(0, 1, 1).normalized())),
              Eigen::Vector3d(1, 2, 3));
  Trajectory est = gt;
  for (auto& p : est) p.T_world_cam = T * p.T_world_cam;
  AteOptions opt;
  const AteResult a = compute_ate(gt, est, opt);
  EXPECT_LT(a.stats.rmse, 1e-12);
  EXPECT_EQ(a.scale, 1.0);
}

TEST(Ate, ConstantOffsetGivesTheOffsetWithoutAlignment) {
  const Trajectory gt = wavy_trajectory(41, 7);
  Trajectory est = gt;
  for (auto& p : est) p.T_world_cam.translation() += Eigen::Vector3d(0.03, -0.04, 0);  // |offset| = 0.05 m
  AteOptions opt;
  opt.align = AlignMode::kNone;
  const AteResult a = compute_ate(gt, est, opt);
  EXPECT_NEAR(a.stats.rmse, 0.05, 1e-12);
  EXPECT_NEAR(a.stats.mean, 0.05, 1e-12);
  EXPECT_NEAR(a.stats.median, 0.05, 1e-12);
  EXPECT_NEAR(a.stats.min, 0.05, 1e-12);
  EXPECT_NEAR(a.stats.max, 0.05, 1e-12);
  EXPECT_NEAR(a.stats.std, 0, 1e-12);
  opt.align = AlignMode::kSe3;  // a translation is exactly what se3 removes
  EXPECT_LT(compute_ate(gt, est, opt).stats.rmse, 1e-12);
}

TEST(Ate, GtLengthIsThePathOverAssociatedPoses) {
  Trajectory gt, est;
  for (int k = 0; k <= 10; ++k) gt.push_back({double(k), SE3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.1 * k, 0, 0))});
  // Estimate only at even stamps: the associated GT path is still 0..1 m.
  for (int k = 0; k <= 10; k += 2) est.push_back(gt[k]);
  AteOptions opt;
  const AteResult a = compute_ate(gt, est, opt);
  EXPECT_EQ(a.pairs, 6u);
  EXPECT_NEAR(a.gt_length, 1.0, 1e-12);
}

TEST(Ate, AssociationIsGreedyByDifferenceNotOptimal) {
  // gt 0.000, 0.010; est 0.009, 0.028: (0.010, 0.009) is the closest pair and
  // is taken first; 0.000 then has no partner (0.028 is 0.028 away), and
  // 0.028 is 0.018 from the used 0.010. One pair only, as associate.py.
  Trajectory gt = {{0.000, SE3()}, {0.010, SE3()}};
  Trajectory est = {{0.009, SE3()}, {0.028, SE3()}};
  AteOptions opt;
  opt.align = AlignMode::kNone;
  const AteResult a = compute_ate(gt, est, opt);
  ASSERT_EQ(a.pairs, 1u);
  EXPECT_EQ(a.matches[0], std::make_pair(std::size_t(1), std::size_t(0)));
  EXPECT_EQ(ref_associate(gt, est, 0.02).size(), 1u);
}

TEST(Ate, ErrorsAreThrownNotNan) {
  const Trajectory gt = wavy_trajectory(10, 8);
  Trajectory late = gt;
  for (auto& p : late) p.t += 1000;
  AteOptions opt;
  EXPECT_THROW(compute_ate(gt, late, opt), Error);                        // nothing associates
  EXPECT_THROW(compute_ate(gt, Trajectory(gt.begin(), gt.begin() + 2), opt), Error);  // 2 < 3 poses
  Trajectory still = gt;
  for (auto& p : still) p.T_world_cam.translation().setConstant(1.0);
  opt.align = AlignMode::kSim3;
  EXPECT_THROW(compute_ate(gt, still, opt), Error);  // no spread: scale undetermined
  EXPECT_THROW(parse_enum<AlignMode>("affine", "align"), Error);
}

// A GT whose poses all coincide: sim3 could shrink any estimate onto it
// (scale ~1e-28, rmse ~1e-15) and call that perfect. It is refused, naming
// the GT file; se3 keeps scoring (the estimate's spread about its centroid).
TEST(Ate, Sim3RefusesAGroundTruthThatDoesNotSpread) {
  const Trajectory est = wavy_trajectory(30, 9);
  Trajectory still = est;
  for (auto& p : still) p.T_world_cam.translation() = Eigen::Vector3d(1.5, -2.0, 0.7);
  AteOptions opt;
  opt.align = AlignMode::kSim3;
  EXPECT_THROW(compute_ate(still, est, opt), DegenerateGroundTruth);
  // Spread at rounding level of large coordinates is no spread either.
  Trajectory far = still;
  for (std::size_t k = 0; k < far.size(); ++k)
    far[k].T_world_cam.translation() = Eigen::Vector3d(1e8, 1e8, 1e8) + Eigen::Vector3d::Constant(1e-8 * (k % 2));
  EXPECT_THROW(compute_ate(far, est, opt), DegenerateGroundTruth);
  // A GT that moves 1 mm is fine.
  Trajectory small = still;
  for (std::size_t k = 0; k < small.size(); ++k) small[k].T_world_cam.translation().x() += 1e-3 * k / small.size();
  EXPECT_NO_THROW(compute_ate(small, est, opt));
  opt.align = AlignMode::kSe3;
  EXPECT_GT(compute_ate(still, est, opt).stats.rmse, 0.01);

  const std::string dir = ::testing::TempDir();
  const std::string gt_file = dir + "popslam_ate_still_gt.txt", est_file = dir + "popslam_ate_still_est.txt";
  write_trajectory(gt_file, still);
  write_trajectory(est_file, est);
  opt.align = AlignMode::kSim3;
  try {
    evaluate_ate_files(gt_file, est_file, TrajectoryFormat::kTum, opt);
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), gt_file);
    EXPECT_NE(std::string(e.what()).find("ground-truth positions do not spread"), std::string::npos) << e.what();
  }
  std::remove(gt_file.c_str());
  std::remove(est_file.c_str());
}

// ------------------------------------------------------------------ RPE
Eigen::Matrix4d mat(const SE3& T) { return T.matrix(); }

Eigen::Matrix4d rz(double a, const Eigen::Vector3d& t) {
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  M.topLeftCorner<3, 3>() = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  M.topRightCorner<3, 1>() = t;
  return M;
}

SE3 to_se3(const Eigen::Matrix4d& M) { return SE3(M); }

// GT: 0.1 m forward and 3 degrees left per frame at 10 Hz; estimate: the same
// steps, each followed by the per-step error D.
std::pair<Trajectory, Trajectory> drift_pair(int n, const Eigen::Matrix4d& D) {
  const Eigen::Matrix4d M = rz(3 * M_PI / 180, Eigen::Vector3d(0.1, 0, 0));
  Eigen::Matrix4d Q = Eigen::Matrix4d::Identity(), P = Q;
  Trajectory gt, est;
  for (int k = 0; k < n; ++k) {
    gt.push_back({10.0 + 0.1 * k, to_se3(Q)});
    est.push_back({10.0 + 0.1 * k, to_se3(P)});
    Q = Q * M;
    P = P * M * D;
  }
  return {gt, est};
}

TEST(Rpe, PerStepTranslationErrorIsRecoveredPerFrame) {
  // D = pure translation d: E = M D M^-1 has translation R_M d, so every pair
  // has translational error |d| = 0.005 m and no rotation error.
  const auto [gt, est] = drift_pair(50, rz(0, Eigen::Vector3d(0.003, 0.004, 0)));
  RpeOptions opt;
  opt.delta = 1;
  opt.delta_unit = DeltaUnit::kFrames;
  const RpeResult r = compute_rpe(gt, est, opt);
  EXPECT_EQ(r.pairs.size(), 48u);  // i = 0..47: j = i+1 = 49 (the last pose) is dropped, as evaluate_rpe.py
  EXPECT_NEAR(r.trans.rmse, 0.005, 1e-12);
  EXPECT_NEAR(r.trans.min, 0.005, 1e-12);
  EXPECT_NEAR(r.trans.max, 0.005, 1e-12);
  EXPECT_NEAR(r.rot_deg.max, 0.0, 1e-9);
}

TEST(Rpe, PerStepRotationErrorGivesKnownAngleAndLever) {
  // D = rotation phi about z; M = (R_z(3 deg), (0.1, 0, 0)) commutes in
  // rotation, so E = M D M^-1 = (R_z(phi), (I - R_z(phi)) t_M):
  // angle phi, translation 2 sin(phi/2) |t_M|.
  const double phi = 0.5 * M_PI / 180;
  const auto [gt, est] = drift_pair(30, rz(phi, Eigen::Vector3d::Zero()));
  RpeOptions opt;
  opt.delta = 1;
  opt.delta_unit = DeltaUnit::kFrames;
  const RpeResult r = compute_rpe(gt, est, opt);
  EXPECT_NEAR(r.rot_deg.mean, 0.5, 1e-10);
  EXPECT_NEAR(r.rot_deg.std, 0.0, 1e-10);
  EXPECT_NEAR(r.trans.mean, 2 * std::sin(phi / 2) * 0.1, 1e-12);
}

TEST(Rpe, SecondsAndMetresSelectTheSamePairsAsFrames) {
  const auto [gt, est] = drift_pair(40, rz(0.002, Eigen::Vector3d(0.001, 0.002, -0.001)));
  RpeOptions f;
  f.delta = 5;
  f.delta_unit = DeltaUnit::kFrames;
  RpeOptions s = f;
  s.delta = 0.5;  // 10 Hz: 5 frames
  s.delta_unit = DeltaUnit::kSeconds;
  RpeOptions m = f;
  // Each estimate step P_k -> P_k M D moves by |t_M + R_M t_D|, the same for every k:
  const Eigen::Matrix4d MD = rz(3 * M_PI / 180, Eigen::Vector3d(0.1, 0, 0)) *
                             rz(0.002, Eigen::Vector3d(0.001, 0.002, -0.001));
  m.delta = 5 * MD.block<3, 1>(0, 3).norm();
  m.delta_unit = DeltaUnit::kMetres;
  const RpeResult rf = compute_rpe(gt, est, f), rs = compute_rpe(gt, est, s), rm = compute_rpe(gt, est, m);
  ASSERT_EQ(rf.pairs.size(), 34u);  // i = 0..33 (j = i + 5 <= 38; 39 is the last)
  ASSERT_EQ(rs.pairs.size(), rf.pairs.size());
  ASSERT_EQ(rm.pairs.size(), rf.pairs.size());
  for (std::size_t k = 0; k < rf.pairs.size(); ++k) {
    EXPECT_EQ(rf.pairs[k].j, rf.pairs[k].i + 5);
    EXPECT_EQ(rs.pairs[k].j, rf.pairs[k].j);
    EXPECT_EQ(rm.pairs[k].j, rf.pairs[k].j);
  }
  EXPECT_DOUBLE_EQ(rs.trans.rmse, rf.trans.rmse);
  EXPECT_GT(rf.trans.rmse, 0.0);
}

// Reference RPE: 4x4 matrices, brute-force closest index (first minimum), arccos angle.
struct RefRpe {
  std::vector<double> trans, rot;
};
RefRpe ref_rpe(const Trajectory& gt, const Trajectory& est, double delta, char unit) {
  auto m = ref_associate(gt, est, 0.02);
  std::sort(m.begin(), m.end(), [](auto a, auto b) { return a.second < b.second; });
  const std::size_t n = m.size();
  std::vector<double> idx(n);
  for (std::size_t k = 0; k < n; ++k) {
    if (unit == 'f') idx[k] = double(k);
    if (unit == 's') idx[k] = est[m[k].second].t;
    if (unit == 'm')
      idx[k] = k ? idx[k - 1] + (mat(est[m[k].second].T_world_cam).block<3, 1>(0, 3) -
                                 mat(est[m[k - 1].second].T_world_cam).block<3, 1>(0, 3))
                                    .norm()
                 : 0;
  }
  RefRpe r;
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t j = 0;
    for (std::size_t k = 1; k < n; ++k)
      if (std::abs(idx[k] - (idx[i] + delta)) < std::abs(idx[j] - (idx[i] + delta))) j = k;
    if (j == n - 1) continue;
    const Eigen::Matrix4d Pi = mat(est[m[i].second].T_world_cam), Pj = mat(est[m[j].second].T_world_cam);
    const Eigen::Matrix4d Qi = mat(gt[m[i].first].T_world_cam), Qj = mat(gt[m[j].first].T_world_cam);
    const Eigen::Matrix4d E = (Pj.inverse() * Pi).inverse() * (Qj.inverse() * Qi);
    r.trans.push_back(E.block<3, 1>(0, 3).norm());
    r.rot.push_back(std::acos(std::clamp((E.topLeftCorner<3, 3>().trace() - 1) / 2, -1.0, 1.0)) * 180 / M_PI);
  }
  return r;
}

TEST(Rpe, Fr1XyzRgbdslamMatchesMatrixReference) {
  const Trajectory gt = read_trajectory(kDir + "freiburg1_xyz-groundtruth.txt");
  const Trajectory est = read_trajectory(kDir + "freiburg1_xyz-rgbdslam.txt");
  for (const auto& [delta, unit] : {std::pair{1.0, 's'}, std::pair{1.0, 'f'}, std::pair{0.1, 'm'}}) {
    RpeOptions opt;
    opt.delta = delta;
    opt.delta_unit = parse_enum<DeltaUnit>(std::string(1, unit), "delta_unit");
    const RpeResult r = compute_rpe(gt, est, opt);
    const RefRpe ref = ref_rpe(gt, est, delta, unit);
    ASSERT_EQ(r.pairs.size(), ref.trans.size()) << unit;
    const ErrorStats t = compute_error_stats(ref.trans), a = compute_error_stats(ref.rot);
    EXPECT_NEAR(r.trans.rmse, t.rmse, 1e-12);
    EXPECT_NEAR(r.trans.median, t.median, 1e-12);
    EXPECT_NEAR(r.trans.max, t.max, 1e-12);
    // arccos loses precision near 0 (d angle ~ eps / sin(angle)); the
    // smallest angles here are ~1e-3 deg, so 1e-6 deg is ample.
    EXPECT_NEAR(r.rot_deg.rmse, a.rmse, 1e-6);
    EXPECT_NEAR(r.rot_deg.max, a.max, 1e-6);
    std::printf("fr1/xyz rgbdslam RPE delta %g %c: trans rmse %.6f m mean %.6f, rot rmse %.6f deg mean %.6f, "
                "pairs %zu\n",
                delta, unit, r.trans.rmse, r.trans.mean, r.rot_deg.rmse, r.rot_deg.mean, r.pairs.size());
  }
}

TEST(Rpe, BadOptionsAndShortTrajectoriesThrow) {
  const auto [gt, est] = drift_pair(10, Eigen::Matrix4d::Identity());
  RpeOptions opt;
  opt.delta_unit = DeltaUnit::kFrames;
  opt.delta = 1.5;
  EXPECT_THROW(compute_rpe(gt, est, opt), Error);  // frames must be whole
  opt.delta = 0;
  EXPECT_THROW(compute_rpe(gt, est, opt), Error);
  opt.delta = 9;  // j = i + 9 only for i = 0, and j = 9 is the last pose
  EXPECT_THROW(compute_rpe(gt, est, opt), Error);
  opt.delta = 8;
  EXPECT_EQ(compute_rpe(gt, est, opt).pairs.size(), 1u);
  EXPECT_THROW(parse_enum<DeltaUnit>("deg", "delta_unit"), Error);
}

// An estimate that never moves has no pose 1 m ahead of any other: an error,
// not every pose paired with pose 0. One that stops half way pairs only
// forwards (j > i).
TEST(Rpe, MetresOnAStillEstimateThrowsAndPairsGoForwards) {
  auto [gt, est] = drift_pair(20, Eigen::Matrix4d::Identity());
  Trajectory still = est;
  for (auto& p : still) p.T_world_cam = est.front().T_world_cam;
  RpeOptions opt;
  opt.delta_unit = DeltaUnit::kMetres;
  opt.delta = 0.5;
  try {
    compute_rpe(gt, still, opt);
    ADD_FAILURE() << "expected Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("the estimate travels 0 m"), std::string::npos) << e.what();
  }
  Trajectory stops = est;
  for (std::size_t k = 10; k < stops.size(); ++k) stops[k].T_world_cam = est[9].T_world_cam;
  const RpeResult r = compute_rpe(gt, stops, opt);
  ASSERT_FALSE(r.pairs.empty());
  EXPECT_EQ(r.pairs.size(), 9u);  // i = 0..8; from pose 9 on nothing lies ahead
  for (const RpePair& p : r.pairs) {
    EXPECT_GT(p.j, p.i);
    EXPECT_LE(p.j, 9u);
  }
}

}  // namespace
}  // namespace popslam
