// The three-point pose (odometry/p3p.h) on generated problems: the true pose is
// among the solutions, every solution explains the three rays, OpenCV's AP3P
// finds no valid pose that it misses, degenerate samples give none.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <random>

#include "popslam/odometry/p3p.h"

namespace popslam {
namespace {

struct Problem {
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  std::array<Eigen::Vector3d, 3> X, y;
};

// A random pose and three points 1-7 m in front of the camera within a
// 110 x 100 deg field of view (wider than any preset's).
Problem random_problem(std::mt19937& rng) {
  std::uniform_real_distribution<double> U(-1, 1);
  Problem p;
  p.R = Eigen::Quaterniond(Eigen::Vector4d(U(rng), U(rng), U(rng), U(rng)).normalized()).toRotationMatrix();
  p.t = Eigen::Vector3d(U(rng), U(rng), U(rng));
  for (std::size_t i = 0; i < 3; ++i) {
    const Eigen::Vector3d pc(1.5 * U(rng), 1.2 * U(rng), 4.0 + 3.0 * U(rng));
    p.X[i] = p.R.transpose() * (pc - p.t);
    p.y[i] = pc / pc.z();
  }
  return p;
}

// Largest angle between a solution's camera-frame point and its ray [rad];
// infinity when a point is behind the camera.
double ray_error(const P3pSolution& s, const Problem& p) {
  double e = 0;
  for (std::size_t i = 0; i < 3; ++i) {
    const Eigen::Vector3d q = s.R * p.X[i] + s.t;
    if (!(q.z() > 0)) return std::numeric_limits<double>::infinity();
    // The sine of the angle (acos near 1 would only resolve ~1e-8).
    e = std::max(e, q.normalized().cross(p.y[i].normalized()).norm());
  }
  return e;
}

double pose_distance(const P3pSolution& s, const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  return (s.R - R).norm() + (s.t - t).norm();
}

// Tolerances from double precision: the depths are polished by Gauss-Newton
// to ~1e-15 relative, and the worst of 20000 random problems measured
// 3e-9 in pose (ill-conditioned samples lose digits): 1e-7 leaves a margin
// while a wrong branch or a lost solution is off by the scene's size.
TEST(P3p, TruePoseIsAmongTheSolutionsAndEverySolutionFitsTheRays) {
  std::mt19937 rng(7);
  int solutions = 0;
  double worst_pose = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const Problem p = random_problem(rng);
    std::array<P3pSolution, 4> out;
    const int n = solve_p3p(p.X, p.y, out);
    ASSERT_GE(n, 1) << "trial " << trial;
    ASSERT_LE(n, 4);
    double best = std::numeric_limits<double>::infinity();
    for (int s = 0; s < n; ++s) {
      const P3pSolution& sol = out[static_cast<std::size_t>(s)];
      best = std::min(best, pose_distance(sol, p.R, p.t));
      EXPECT_LT(ray_error(sol, p), 1e-9) << "trial " << trial << " solution " << s;
      EXPECT_LT((sol.R.transpose() * sol.R - Eigen::Matrix3d::Identity()).norm(), 1e-9);
      EXPECT_GT(sol.R.determinant(), 0);
    }
    EXPECT_LT(best, 1e-7) << "trial " << trial;
    worst_pose = std::max(worst_pose, best);
    solutions += n;
  }
  // P3P has one to four solutions, two typically: a solver that returns
  // only the true one would be suspicious here.
  EXPECT_GT(solutions, 30000);
  std::printf("worst pose error %.3g, %d solutions\n", worst_pose, solutions);
}

// OpenCV's AP3P on the same problems: each of its poses that explains the
// rays to 1e-10 is one of ours. AP3P's exact solutions fit to ~1e-15; it also
// returns inexact copies (1e-7 off the rays, up to 5e-4 off in pose where the
// problem is ill-conditioned) and poses that fit no ray at all.
TEST(P3p, FindsEveryValidPoseOfOpenCvAp3p) {
  std::mt19937 rng(8);
  int valid = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Problem p = random_problem(rng);
    std::array<P3pSolution, 4> out;
    const int n = solve_p3p(p.X, p.y, out);
    std::vector<cv::Point3d> S;
    std::vector<cv::Point2d> s;
    for (std::size_t i = 0; i < 3; ++i) {
      S.emplace_back(p.X[i].x(), p.X[i].y(), p.X[i].z());
      s.emplace_back(p.y[i].x(), p.y[i].y());
    }
    std::vector<cv::Mat> rv, tv;
    const int m = cv::solveP3P(S, s, cv::Matx33d::eye(), cv::noArray(), rv, tv, cv::SOLVEPNP_AP3P);
    for (int k = 0; k < m; ++k) {
      cv::Mat Rm;
      cv::Rodrigues(rv[static_cast<std::size_t>(k)], Rm);
      P3pSolution c;
      cv::cv2eigen(Rm, c.R);
      cv::cv2eigen(tv[static_cast<std::size_t>(k)], c.t);
      if (!(ray_error(c, p) < 1e-10)) continue;
      ++valid;
      double best = std::numeric_limits<double>::infinity();
      for (int q = 0; q < n; ++q) best = std::min(best, pose_distance(out[static_cast<std::size_t>(q)], c.R, c.t));
      EXPECT_LT(best, 1e-6) << "trial " << trial << " AP3P solution " << k;
    }
  }
  EXPECT_GT(valid, 2000);
}

TEST(P3p, RayLengthDoesNotMatter) {
  std::mt19937 rng(9);
  const Problem p = random_problem(rng);
  Problem q = p;
  for (std::size_t i = 0; i < 3; ++i) q.y[i] *= 0.3 + static_cast<double>(i);
  std::array<P3pSolution, 4> a, b;
  const int na = solve_p3p(p.X, p.y, a), nb = solve_p3p(q.X, q.y, b);
  ASSERT_EQ(na, nb);
  for (int s = 0; s < na; ++s) EXPECT_LT(pose_distance(a[static_cast<std::size_t>(s)], b[static_cast<std::size_t>(s)].R, b[static_cast<std::size_t>(s)].t), 1e-9);
}

TEST(P3p, DegenerateSamplesGiveNoSolution) {
  std::mt19937 rng(10);
  const Problem p = random_problem(rng);
  std::array<P3pSolution, 4> out;
  {  // collinear world points
    Problem q = p;
    q.X[2] = q.X[0] + 2.0 * (q.X[1] - q.X[0]);
    EXPECT_EQ(solve_p3p(q.X, q.y, out), 0);
  }
  {  // coincident world points
    Problem q = p;
    q.X[1] = q.X[0];
    EXPECT_EQ(solve_p3p(q.X, q.y, out), 0);
  }
  {  // the same ray twice
    Problem q = p;
    q.y[1] = q.y[0];
    EXPECT_EQ(solve_p3p(q.X, q.y, out), 0);
  }
  {  // a zero or non-finite ray
    Problem q = p;
    q.y[2] = Eigen::Vector3d::Zero();
    EXPECT_EQ(solve_p3p(q.X, q.y, out), 0);
    q.y[2] = Eigen::Vector3d(std::nan(""), 0, 1);
    EXPECT_EQ(solve_p3p(q.X, q.y, out), 0);
  }
  {  // a non-finite point
    Problem q = p;
    q.X[0].x() = std::numeric_limits<double>::infinity();
    EXPECT_EQ(solve_p3p(q.X, q.y, out), 0);
  }
}

}  // namespace
}  // namespace popslam
