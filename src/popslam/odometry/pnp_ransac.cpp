#include "popslam/odometry/pnp_ransac.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "popslam/core/error.h"
#include "popslam/odometry/p3p.h"

namespace popslam {

namespace {

struct Model {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
};

// cv::solveP3P (AP3P) on the same input: normalised rays, identity K.
int solve_p3p_opencv(const std::array<Eigen::Vector3d, 3>& X, const std::array<Eigen::Vector3d, 3>& y,
                     std::array<P3pSolution, 4>& out) {
  std::vector<cv::Point3d> S;
  std::vector<cv::Point2d> s;
  for (int k = 0; k < 3; ++k) {
    const auto i = static_cast<std::size_t>(k);
    S.emplace_back(X[i].x(), X[i].y(), X[i].z());
    s.emplace_back(y[i].x() / y[i].z(), y[i].y() / y[i].z());
  }
  std::vector<cv::Mat> rvecs, tvecs;
  if (cv::solveP3P(S, s, cv::Matx33d::eye(), cv::noArray(), rvecs, tvecs, cv::SOLVEPNP_AP3P) <= 0) return 0;
  int n = 0;
  for (std::size_t k = 0; k < rvecs.size() && n < 4; ++k) {
    cv::Mat Rm;
    cv::Rodrigues(rvecs[k], Rm);
    P3pSolution& o = out[static_cast<std::size_t>(n++)];
    cv::cv2eigen(Rm, o.R);
    cv::cv2eigen(tvecs[k], o.t);
  }
  return n;
}

// MSAC score (sum of squared errors truncated at the threshold: lower is
// better) and the inliers of a model.
double score(const Camera& cam, const std::vector<Eigen::Vector3d>& X, const std::vector<Eigen::Vector2d>& x,
             const Model& m, double th2, std::vector<int>* inliers) {
  double s = 0;
  if (inliers) inliers->clear();
  for (std::size_t i = 0; i < X.size(); ++i) {
    const Eigen::Vector3d p = m.R * X[i] + m.t;
    double e2 = th2;
    if (p.z() > 1e-9) {
      const double u = cam.fx() * p.x() / p.z() + cam.cx() - x[i].x();
      const double v = cam.fy() * p.y() / p.z() + cam.cy() - x[i].y();
      e2 = std::min(u * u + v * v, th2);
    }
    if (e2 < th2 && inliers) inliers->push_back(static_cast<int>(i));
    s += e2;
  }
  return s;
}

// More inliers first (the consensus), the lower truncated error on ties.
bool better(std::size_t n_a, double s_a, std::size_t n_b, double s_b) {
  return n_a > n_b || (n_a == n_b && s_a < s_b);
}

// Gauss-Newton on the reprojection error of the points idx, started at m
// (left perturbation R <- exp(w) R, t <- exp(w) t + dt). A handful of
// iterations from a minimal-sample pose: cheap enough to refine every
// promising sample, not just each new best.
Model refine(const Camera& cam, const std::vector<Eigen::Vector3d>& X, const std::vector<Eigen::Vector2d>& x,
             const std::vector<int>& idx, Model m, int iterations) {
  const double fx = cam.fx(), fy = cam.fy(), cx = cam.cx(), cy = cam.cy();
  for (int it = 0; it < iterations; ++it) {
    Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
    for (int i : idx) {
      const Eigen::Vector3d p = m.R * X[static_cast<std::size_t>(i)] + m.t;
      if (p.z() < 1e-6) continue;
      const double iz = 1 / p.z(), iz2 = iz * iz;
      const Eigen::Vector2d r(fx * p.x() * iz + cx - x[static_cast<std::size_t>(i)].x(),
                              fy * p.y() * iz + cy - x[static_cast<std::size_t>(i)].y());
      Eigen::Matrix<double, 2, 3> Jp;
      Jp << fx * iz, 0, -fx * p.x() * iz2, 0, fy * iz, -fy * p.y() * iz2;
      Eigen::Matrix<double, 2, 6> J;
      J.leftCols<3>() = Jp;
      // d(exp(w) p)/dw = -[p]x
      Eigen::Matrix3d px;
      px << 0, -p.z(), p.y(), p.z(), 0, -p.x(), -p.y(), p.x(), 0;
      J.rightCols<3>() = -Jp * px;
      H.noalias() += J.transpose() * J;
      g.noalias() += J.transpose() * r;
    }
    const Eigen::Matrix<double, 6, 1> d = H.ldlt().solve(-g);
    if (!d.allFinite()) break;
    const Eigen::Vector3d w = d.tail<3>();
    const Eigen::Matrix3d dR = Eigen::AngleAxisd(w.norm(), w.norm() > 1e-15 ? Eigen::Vector3d(w / w.norm()) : Eigen::Vector3d::UnitX()).toRotationMatrix();
    m.R = dR * m.R;
    m.t = dR * m.t + d.head<3>();
    if (d.norm() < 1e-10) break;
  }
  return m;
}

}  // namespace

PnpRansacResult pnp_ransac(const Camera& cam, const std::vector<Eigen::Vector3d>& X,
                           const std::vector<Eigen::Vector2d>& x, const PnpRansacOptions& opt) {
  if (X.size() != x.size()) throw Error("pnp_ransac: as many 3D points as pixels needed");
  if (!(opt.threshold_px > 0) || opt.max_iterations < 1 || !(opt.confidence > 0 && opt.confidence < 1))
    throw Error("pnp_ransac: bad options");
  PnpRansacResult res;
  const int n = static_cast<int>(X.size());
  if (n < 4) return res;
  const double th2 = opt.threshold_px * opt.threshold_px;
  std::mt19937 rng(opt.seed);
  std::uniform_int_distribution<int> pick(0, n - 1);
  Model best;
  double best_score = std::numeric_limits<double>::infinity();
  std::vector<int> best_inliers, inl;
  int needed = opt.max_iterations;
  std::array<Eigen::Vector3d, 3> S, s;  // sample points and their rays
  std::array<P3pSolution, 4> solutions;
  int it = 0;
  for (; it < needed; ++it) {
    int a = pick(rng), b = pick(rng), c = pick(rng);
    if (a == b || a == c || b == c) continue;
    for (int k = 0; k < 3; ++k) {
      const auto i = static_cast<std::size_t>(k == 0 ? a : k == 1 ? b : c);
      S[static_cast<std::size_t>(k)] = X[i];
      s[static_cast<std::size_t>(k)] = {(x[i].x() - cam.cx()) / cam.fx(), (x[i].y() - cam.cy()) / cam.fy(), 1.0};
    }
    // Degenerate samples (collinear points) give no solution: skipped.
    const int n_solutions = opt.minimal == PnpRansacOptions::MinimalSolver::lambda_twist
                                ? solve_p3p(S, s, solutions)
                                : solve_p3p_opencv(S, s, solutions);
    for (int k = 0; k < n_solutions; ++k) {
      Model m{solutions[static_cast<std::size_t>(k)].R, solutions[static_cast<std::size_t>(k)].t};
      if (!m.R.allFinite() || !m.t.allFinite()) continue;
      double sc = score(cam, X, x, m, th2, &inl);
      // A minimal sample's pose is noisy: one near the best count may still
      // refine past it.
      if (static_cast<double>(inl.size()) < opt.lo_candidate_ratio * static_cast<double>(best_inliers.size())) continue;
      // Local optimisation: refit on the consensus set, recount.
      for (int r = 0; r < opt.local_refinements && inl.size() >= 6; ++r) {
        std::vector<int> wide;
        score(cam, X, x, m, th2 * opt.lo_factor * opt.lo_factor, &wide);
        const Model mr = refine(cam, X, x, wide, m, 3);
        std::vector<int> inl_r;
        const double sr = score(cam, X, x, mr, th2, &inl_r);
        if (!better(inl_r.size(), sr, inl.size(), sc)) break;
        m = mr;
        sc = sr;
        inl.swap(inl_r);
      }
      if (!better(inl.size(), sc, best_inliers.size(), best_score)) continue;
      best = m;
      best_score = sc;
      best_inliers = inl;
      // Draws needed for a 3-point all-inlier sample at this inlier ratio.
      const double w = static_cast<double>(best_inliers.size()) / n;
      const double p_good = w * w * w;
      if (p_good >= 1 - 1e-12) {
        needed = it + 1;
      } else if (p_good > 0) {
        const double k_needed = std::log(1 - opt.confidence) / std::log(1 - p_good);
        needed = std::min(needed, static_cast<int>(std::ceil(std::min(k_needed, 1e9))));
      }
    }
  }
  res.iterations = it;
  if (best_inliers.size() < 4) return res;
  res.ok = true;
  res.T_cam_world = SE3(best.R, best.t);
  res.inliers = best_inliers;
  return res;
}

}  // namespace popslam
