// Ground-edge reprojection factor and the wall vertical prior: zero residual
// on exact data, pixel geometry, Jacobians vs central differences, and that
// edges make camera roll, pitch and height observable in the graph.
#include <gtest/gtest.h>

#include <random>

#include "popslam/backend/factors.h"
#include "popslam/backend/ground_edge_factor.h"
#include "popslam/backend/plane_graph.h"

namespace popslam {
namespace {

using backend::ground_edge_error;
using Vec6 = Eigen::Matrix<double, 6, 1>;

const backend::Intrinsics kK(525.0, 520.0, 319.5, 239.5);

Eigen::Vector2d project(const SE3& T_world_cam, const Eigen::Vector3d& Xw) {
  const Eigen::Vector3d Xc = T_world_cam.inverse() * Xw;
  return {kK(0) * Xc.x() / Xc.z() + kK(2), kK(1) * Xc.y() / Xc.z() + kK(3)};
}

// A level camera 1.2 m above the floor looking along world +y, yawed and tilted
// by small angles; a wall 3 m ahead (normal -y, slightly rotated).
SE3 camera(double roll, double pitch, double yaw, double height) {
  Eigen::Matrix3d R0;  // camera x right = world x, y down = -z, z forward = +y
  R0 << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitY()))
                                .toRotationMatrix() *
                            R0;
  return SE3(R, Eigen::Vector3d(0.1, -0.2, height));
}

Plane wall(double yaw, double dist) {
  const Eigen::Vector3d n(std::sin(yaw), -std::cos(yaw), 0);
  return Plane::from_point_normal(-dist * n, n);
}

// Two floor points on the wall's base line, inside the image.
std::pair<Eigen::Vector3d, Eigen::Vector3d> base_points(const Plane& w) {
  const Eigen::Vector3d n = w.normal();
  const Eigen::Vector3d along = Eigen::Vector3d::UnitZ().cross(n).normalized();
  const Eigen::Vector3d c = -w.offset() * n;  // foot of the origin, z = 0
  return {c - 0.8 * along, c + 0.8 * along};
}

TEST(GroundEdgeFactor, ZeroOnExactEdgeAndPixelDistanceOtherwise) {
  const SE3 T = camera(0.02, -0.25, 0.1, 1.2);
  const Plane w = wall(0.05, 3.0);
  const auto [A, B] = base_points(w);
  const Eigen::Vector2d a = project(T, A), b = project(T, B);
  ASSERT_GT(a.y(), 0);
  ASSERT_LT(a.y(), 480);
  EXPECT_LT(ground_edge_error(T, w, a, b, kK).norm(), 1e-9);
  // Any point of the projected line gives zero (endpoints need not match).
  const Eigen::Vector2d mid = 0.3 * a + 0.7 * b;
  EXPECT_LT(std::abs(ground_edge_error(T, w, mid, b, kK)(0)), 1e-9);
  // Moving an endpoint 2 px along the line's normal gives 2 px.
  const Eigen::Vector2d dir = (b - a).normalized(), nrm(-dir.y(), dir.x());
  const Eigen::Vector2d e = ground_edge_error(T, w, a + 2.0 * nrm, b - 3.0 * nrm, kK);
  EXPECT_NEAR(std::abs(e(0)), 2.0, 1e-9);
  EXPECT_NEAR(std::abs(e(1)), 3.0, 1e-9);
  EXPECT_LT(e(0) * e(1), 0);  // opposite sides
  // The wall's sign flips the residuals' sign only (the cost is the same).
  const Plane w_neg(Eigen::Vector4d(-w.coeffs()));
  EXPECT_LT((ground_edge_error(T, w_neg, a + nrm, b, kK) + ground_edge_error(T, w, a + nrm, b, kK)).norm(), 1e-9);
}

TEST(GroundEdgeFactor, JacobiansMatchCentralDifferences) {
  // h = 1e-6 on residuals of O(100 px) per unit of tangent: truncation ~h^2 *
  // third derivative and rounding ~1e-16 * 1e3 / h, both << 1e-4 px.
  constexpr double kH = 1e-6;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 20; ++trial) {
    const SE3 T = camera(0.1 * u(rng), -0.3 + 0.2 * u(rng), 0.5 * u(rng), 1.0 + 0.4 * u(rng));
    const Plane w(Eigen::Vector3d(u(rng), -1.0, 0.2 * u(rng)), 2.0 + u(rng));
    const Eigen::Vector2d p0(100 + 50 * u(rng), 300 + 50 * u(rng)), p1(500 + 50 * u(rng), 320 + 50 * u(rng));
    Eigen::Matrix<double, 2, 6> Jx;
    Eigen::Matrix<double, 2, 3> Jp;
    ground_edge_error(T, w, p0, p1, kK, &Jx, &Jp);
    for (int c = 0; c < 6; ++c) {
      Vec6 d = Vec6::Zero();
      d(c) = kH;
      const Eigen::Vector2d num =
          (ground_edge_error(T * SE3::exp(d), w, p0, p1, kK) - ground_edge_error(T * SE3::exp(-d), w, p0, p1, kK)) /
          (2 * kH);
      EXPECT_LT((num - Jx.col(c)).norm(), 1e-4 * (1 + num.norm())) << "pose col " << c;
    }
    for (int c = 0; c < 3; ++c) {
      Eigen::Vector3d d = Eigen::Vector3d::Zero();
      d(c) = kH;
      const Eigen::Vector2d num =
          (ground_edge_error(T, w.retract(d), p0, p1, kK) - ground_edge_error(T, w.retract(-d), p0, p1, kK)) / (2 * kH);
      EXPECT_LT((num - Jp.col(c)).norm(), 1e-4 * (1 + num.norm())) << "plane col " << c;
    }
  }
}

// A horizontal edge higher on the wall (an object face's top, z = 0.55):
// zero on its exact image, not on the floor line's; the Jacobians, the
// height's included, match central differences there.
TEST(GroundEdgeFactor, EdgeAtAHeightOnTheWall) {
  const SE3 T = camera(0.02, -0.25, 0.1, 1.2);
  const Plane w = wall(0.05, 3.0);
  const auto [A, B] = base_points(w);
  const Eigen::Vector3d up(0, 0, 0.55);
  const Eigen::Vector2d a = project(T, A + up), b = project(T, B + up);
  EXPECT_LT(ground_edge_error(T, w, a, b, kK, nullptr, nullptr, 0.55).norm(), 1e-9);
  EXPECT_GT(ground_edge_error(T, w, a, b, kK).cwiseAbs().minCoeff(), 20.0);
  constexpr double kH = 1e-6;
  const Eigen::Vector2d p0 = a + Eigen::Vector2d(3, -4), p1 = b;
  const auto e = [&](const SE3& X, const Plane& W, double h) {
    return ground_edge_error(X, W, p0, p1, kK, nullptr, nullptr, h);
  };
  Eigen::Matrix<double, 2, 6> Jx;
  Eigen::Matrix<double, 2, 3> Jp;
  Eigen::Vector2d Jh;
  ground_edge_error(T, w, p0, p1, kK, &Jx, &Jp, 0.55, &Jh);
  for (int c = 0; c < 6; ++c) {
    Vec6 d = Vec6::Zero();
    d(c) = kH;
    const Eigen::Vector2d num = (e(T * SE3::exp(d), w, 0.55) - e(T * SE3::exp(-d), w, 0.55)) / (2 * kH);
    EXPECT_LT((num - Jx.col(c)).norm(), 1e-4 * (1 + num.norm())) << "pose col " << c;
  }
  for (int c = 0; c < 3; ++c) {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    d(c) = kH;
    const Eigen::Vector2d num = (e(T, w.retract(d), 0.55) - e(T, w.retract(-d), 0.55)) / (2 * kH);
    EXPECT_LT((num - Jp.col(c)).norm(), 1e-4 * (1 + num.norm())) << "plane col " << c;
  }
  const Eigen::Vector2d num_h = (e(T, w, 0.55 + kH) - e(T, w, 0.55 - kH)) / (2 * kH);
  EXPECT_LT((num_h - Jh).norm(), 1e-4 * (1 + num_h.norm()));
  // At height 0 the edge is the floor contact, as before.
  EXPECT_LT((e(T, w, 0.0) - ground_edge_error(T, w, p0, p1, kK)).norm(), 1e-12);
}

// One object face (a wall 2 m ahead with its top at 0.55 m) seen from three
// poses whose heights differ (1.2 / 1.1 / 1.3 m); the odometry says the
// camera stayed at one height (sigma 5 cm) and gives the rotation (as the
// vanishing points do; the two lines' image positions leave pitch, height
// and distance one degree of freedom), the first pose is known. Foot edges
// alone leave the heights to the odometry; with the top edges the
// landmark's top (started 0.15 m wrong) is recovered and the heights follow
// the object.
TEST(GroundEdgeFactor, TopEdgesHoldTheCameraHeightAtAnObject) {
  const Plane w = wall(0.0, 2.0);
  const std::vector<SE3> truth = {camera(0.0, -0.35, 0.0, 1.2), camera(0.0, -0.3, 0.15, 1.1),
                                  camera(0.0, -0.4, -0.15, 1.3)};
  const auto [A, B] = base_points(w);
  const Eigen::Vector3d up(0, 0, 0.55);
  const auto solve = [&](bool tops) {
    PlaneGraphOptions opt;
    opt.robust_loss = RobustLoss::kNone;
    PlaneGraph g(opt);
    std::vector<PoseId> ids;
    for (std::size_t k = 0; k < truth.size(); ++k) ids.push_back(g.add_pose(truth[0], static_cast<double>(k)));
    g.add_pose_prior(ids[0], truth[0], Matrix6d::Identity() * 1e3);
    Matrix6d L = Matrix6d::Identity() * 1e3;  // rotation 1 mrad
    L.block<3, 3>(0, 0) = Eigen::Matrix3d::Identity() / 0.05;
    for (std::size_t k = 1; k < truth.size(); ++k) {
      SE3 z = truth[k - 1].inverse() * truth[k];
      const Eigen::Vector3d level = truth[k - 1].rotation().transpose() *
                                    Eigen::Vector3d(0, 0, truth[k - 1].translation().z() - truth[k].translation().z());
      z = SE3(z.rotation(), Eigen::Vector3d(z.translation() + level));  // no height change
      g.add_odometry(ids[k - 1], ids[k], z, L);
    }
    const PlaneId pid = g.add_plane(w, PlaneLabel::kWall);
    g.add_vertical_prior(pid, 0.01);
    for (std::size_t k = 0; k < truth.size(); ++k) {
      g.add_ground_edge(ids[k], pid, project(truth[k], A), project(truth[k], B), kK, 1.0);
      if (tops) g.add_top_edge(ids[k], pid, project(truth[k], A + up), project(truth[k], B + up), kK, 1.0, 0.7);
    }
    EXPECT_TRUE(g.optimize_batch().ok);
    if (tops) {
      EXPECT_TRUE(g.top_height(pid).has_value());
      EXPECT_NEAR(*g.top_height(pid), 0.55, 1e-3);
    } else {
      EXPECT_FALSE(g.top_height(pid).has_value());
    }
    double worst = 0;
    for (std::size_t k = 1; k < truth.size(); ++k)
      worst = std::max(worst, std::abs(g.pose(ids[k]).translation().z() - truth[k].translation().z()));
    return worst;
  };
  // Measured 36 mm without the top edges, 5.3 mm with them (the rest is the
  // compromise with the odometry's wrong height change, 5 cm sigma).
  EXPECT_GT(solve(false), 0.03);
  EXPECT_LT(solve(true), 0.01);
}

// Two faces of one object (tops at 0.55 m), each seen from one pose: face A
// from the known first pose, face B only from a second pose whose odometry
// says it stayed at 1.2 m (it is at 1.1 m). B's own top variable (started at
// 0.7 m) leaves B's foot and top lines one degree of freedom, which the
// odometry fills; tied to A's (tie_tops), B's top is A's 0.55 m and the
// second pose's height follows the object.
TEST(GroundEdgeFactor, TiedTopsCarryTheHeightFromFaceToFace) {
  const Plane wa = wall(0.0, 2.0), wb = wall(0.4, 2.5);
  const SE3 t0 = camera(0.0, -0.35, 0.0, 1.2), t1 = camera(0.0, -0.3, 0.1, 1.1);
  const Eigen::Vector3d up(0, 0, 0.55);
  const auto solve = [&](bool tie) {
    PlaneGraphOptions opt;
    opt.robust_loss = RobustLoss::kNone;
    PlaneGraph g(opt);
    const PoseId p0 = g.add_pose(t0, 0.0), p1 = g.add_pose(t0, 1.0);
    g.add_pose_prior(p0, t0, Matrix6d::Identity() * 1e3);
    Matrix6d L = Matrix6d::Identity() * 1e3;  // rotation 1 mrad
    L.block<3, 3>(0, 0) = Eigen::Matrix3d::Identity() / 0.05;
    SE3 z = t0.inverse() * t1;
    z = SE3(z.rotation(), Eigen::Vector3d(z.translation() + t0.rotation().transpose() *
                                                                Eigen::Vector3d(0, 0, t0.translation().z() - t1.translation().z())));
    g.add_odometry(p0, p1, z, L);
    const PlaneId a = g.add_plane(wa, PlaneLabel::kWall), b = g.add_plane(wb, PlaneLabel::kWall);
    g.add_vertical_prior(a, 0.01);
    g.add_vertical_prior(b, 0.01);
    const auto [A0, A1] = base_points(wa);
    const auto [B0, B1] = base_points(wb);
    g.add_ground_edge(p0, a, project(t0, A0), project(t0, A1), kK, 1.0);
    g.add_top_edge(p0, a, project(t0, A0 + up), project(t0, A1 + up), kK, 1.0, 0.7);
    g.add_ground_edge(p1, b, project(t1, B0), project(t1, B1), kK, 1.0);
    g.add_top_edge(p1, b, project(t1, B0 + up), project(t1, B1 + up), kK, 1.0, 0.7);
    if (tie) g.tie_tops(a, b);
    EXPECT_TRUE(g.optimize_batch().ok);
    if (tie) {
      // 1.3 mm measured: the compromise with the odometry's 0.1 m wrong
      // height change (5 cm sigma), as in the test above.
      EXPECT_NEAR(*g.top_height(b), 0.55, 3e-3);
      EXPECT_EQ(*g.top_height(a), *g.top_height(b));
    }
    return std::abs(g.pose(p1).translation().z() - t1.translation().z());
  };
  // Measured: 0.100 m (the odometry's height) untied, 5.7 mm tied.
  const double untied = solve(false), tied = solve(true);
  EXPECT_GT(untied, 0.05);
  EXPECT_LT(tied, 0.01);
  RecordProperty("height_error_untied_m", std::to_string(untied));
  RecordProperty("height_error_tied_m", std::to_string(tied));
}

TEST(GroundEdgeFactor, LineAtInfinityIsNaNNotACrash) {
  // m = 0 when the wall's floor line passes through the camera centre: a
  // camera on the floor (height 0) inside the wall's plane.
  const SE3 T(Eigen::Matrix3d(camera(0, 0, 0, 1).rotation()), Eigen::Vector3d(0, 0, 0));
  const Plane w = wall(0.0, 0.0);
  const Eigen::Vector2d e = ground_edge_error(T, w, {10, 10}, {20, 20}, kK);
  EXPECT_FALSE(e.allFinite());
  backend::GroundEdgeCost cost({10, 10}, {20, 20}, kK, 1.0);
  const double* params[2] = {T.data(), w.data()};
  double r[2];
  EXPECT_FALSE(cost.Evaluate(params, r, nullptr));
}

TEST(VerticalPrior, ErrorAndJacobian) {
  const Plane w(Eigen::Vector3d(0.6, -0.8, 0.1), 2.0);
  Eigen::Matrix<double, 1, 3> J;
  const double e = backend::vertical_error(w, &J);
  EXPECT_NEAR(e, 0.1 / std::sqrt(1.01), 1e-12);
  for (int c = 0; c < 3; ++c) {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    d(c) = 1e-6;
    const double num = (backend::vertical_error(w.retract(d)) - backend::vertical_error(w.retract(-d))) / 2e-6;
    EXPECT_NEAR(num, J(c), 1e-7);
  }
  EXPECT_NEAR(backend::vertical_error(wall(0.3, 2.0)), 0.0, 1e-15);
}

// Two walls (a corner) seen from three poses; the poses' initial roll, pitch
// and height are wrong by 2 deg / 2 deg / 10 cm and the odometry is weak:
// the edges alone pull them back to the truth.
TEST(GroundEdgeFactor, GraphRecoversAttitudeAndHeight) {
  const std::vector<Plane> walls = {wall(0.0, 3.0), wall(M_PI / 2, 2.0)};  // front (+y 3 m), right (+x 2 m)
  const std::vector<SE3> truth = {camera(0.0, -0.3, 0.3, 1.2), camera(0.01, -0.28, 0.4, 1.21),
                                  camera(-0.01, -0.32, 0.5, 1.19)};
  PlaneGraphOptions opt;
  opt.robust_loss = RobustLoss::kNone;
  PlaneGraph g(opt);
  std::vector<PoseId> ids;
  std::mt19937_64 rng(3);
  for (std::size_t k = 0; k < truth.size(); ++k) {
    const SE3 wrong = truth[k] * SE3::exp((Vec6() << 0.05, 0.1, -0.05, 0.035, 0.05, 0.035).finished());
    ids.push_back(g.add_pose(k == 0 ? truth[k] : wrong, static_cast<double>(k)));
  }
  Matrix6d L0 = Matrix6d::Identity() * 1e3;
  g.add_pose_prior(ids[0], truth[0], L0);
  for (std::size_t k = 1; k < truth.size(); ++k)
    g.add_odometry(ids[k - 1], ids[k], truth[k - 1].inverse() * truth[k], Matrix6d::Identity() * 1.0);  // weak
  std::vector<PlaneId> pid;
  for (const Plane& w : walls) {
    pid.push_back(g.add_plane(w.retract(Eigen::Vector3d(0.02, -0.01, 0.03)), PlaneLabel::kWall));
    g.add_vertical_prior(pid.back(), 0.01);
  }
  int edges = 0;
  for (std::size_t k = 0; k < truth.size(); ++k)
    for (std::size_t j = 0; j < walls.size(); ++j) {
      const auto [A, B] = base_points(walls[j]);
      g.add_ground_edge(ids[k], pid[j], project(truth[k], A), project(truth[k], B), kK, 1.0);
      ++edges;
    }
  EXPECT_EQ(g.stats().edge_factors, edges);
  const SolveSummary s = g.optimize_batch();
  ASSERT_TRUE(s.ok) << s.message;
  // Exact data: the optimum is the truth; LM to 1e-8 relative cost change
  // leaves far less than 1 mm / 0.01 deg.
  for (std::size_t k = 0; k < truth.size(); ++k) {
    const Vec6 err = (truth[k].inverse() * g.pose(ids[k])).log();
    EXPECT_LT(err.head<3>().norm(), 1e-3) << k;
    EXPECT_LT(err.tail<3>().norm(), 2e-4) << k;
  }
  for (std::size_t j = 0; j < walls.size(); ++j) EXPECT_LT(g.plane(pid[j]).error(walls[j]).norm(), 1e-3);
  // Counted as plane support of the pose (one corner = two normals).
  EXPECT_EQ(g.pose_constraint(ids[1]).num_planes, 2);
}

}  // namespace
}  // namespace popslam
