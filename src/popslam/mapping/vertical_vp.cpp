#include "popslam/mapping/vertical_vp.h"

#include <Eigen/SVD>
#include <cmath>
#include <random>

#include "popslam/core/error.h"

namespace popslam {

void VerticalVpOptions::check() const {
  auto fail = [](const char* what) { throw Error(std::string("vertical VP options: ") + what); };
  if (!(vertical_tolerance_deg > 0 && vertical_tolerance_deg < 90)) fail("vertical_tolerance_deg must be in (0, 90)");
  if (!(inlier_deg > 0 && inlier_deg < 45)) fail("inlier_deg must be in (0, 45)");
  if (min_inliers < 2) fail("min_inliers must be >= 2");
  if (iterations < 1) fail("iterations must be >= 1");
  if (!(max_tilt_deg > 0 && max_tilt_deg <= 90)) fail("max_tilt_deg must be in (0, 90]");
}

std::optional<VerticalVpResult> estimate_up_direction(const LineSegments& lines, const Camera& cam,
                                                      const VerticalVpOptions& opt) {
  const Eigen::Matrix3d Kinv = cam.K_inv();
  std::vector<Eigen::Vector3d> normals;
  std::vector<double> weights;
  for (const auto& s : lines) {
    if (s.length() < opt.min_length) continue;
    const Eigen::Vector2d d = s.p1 - s.p0;
    const double a = std::atan2(std::abs(d.x()), std::abs(d.y())) * 180.0 / M_PI;  // 0 = vertical
    if (a > opt.vertical_tolerance_deg) continue;
    const Eigen::Vector3d x0 = Kinv * Eigen::Vector3d(s.p0.x(), s.p0.y(), 1.0);
    const Eigen::Vector3d x1 = Kinv * Eigen::Vector3d(s.p1.x(), s.p1.y(), 1.0);
    const Eigen::Vector3d l = x0.cross(x1);
    if (!(l.norm() > 1e-12) || !l.allFinite()) continue;
    normals.push_back(l.normalized());
    weights.push_back(s.length());
  }
  const int n = static_cast<int>(normals.size());
  if (n < opt.min_inliers) return std::nullopt;
  const double sin_tol = std::sin(opt.inlier_deg * M_PI / 180.0);
  const double cos_tilt = std::cos(opt.max_tilt_deg * M_PI / 180.0);
  const Eigen::Vector3d image_up(0, -1, 0);

  std::mt19937 rng(static_cast<unsigned>(opt.seed));
  std::uniform_int_distribution<int> pick(0, n - 1);
  double best_support = -1;
  Eigen::Vector3d best = image_up;
  for (int it = 0; it < opt.iterations; ++it) {
    const int i = pick(rng), j = pick(rng);
    if (i == j) continue;
    Eigen::Vector3d d = normals[static_cast<std::size_t>(i)].cross(normals[static_cast<std::size_t>(j)]);
    if (d.norm() < 1e-9) continue;
    d.normalize();
    if (d.dot(image_up) < 0) d = -d;
    if (d.dot(image_up) < cos_tilt) continue;
    double support = 0;
    for (int k = 0; k < n; ++k) {
      if (std::abs(normals[static_cast<std::size_t>(k)].dot(d)) < sin_tol) support += weights[static_cast<std::size_t>(k)];
    }
    if (support > best_support) {
      best_support = support;
      best = d;
    }
  }
  if (best_support < 0) return std::nullopt;
  // Refine on the inliers: the direction most orthogonal to all their normals.
  Eigen::MatrixXd A(n, 3);
  int m = 0;
  for (int k = 0; k < n; ++k) {
    if (std::abs(normals[static_cast<std::size_t>(k)].dot(best)) < sin_tol) {
      A.row(m++) = std::sqrt(weights[static_cast<std::size_t>(k)]) * normals[static_cast<std::size_t>(k)].transpose();
    }
  }
  if (m < opt.min_inliers) return std::nullopt;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A.topRows(m), Eigen::ComputeFullV);
  Eigen::Vector3d d = svd.matrixV().col(2).normalized();
  if (d.dot(image_up) < 0) d = -d;
  if (!d.allFinite() || d.dot(image_up) < cos_tilt) return std::nullopt;
  return VerticalVpResult{d, m};
}

SE3 pose_from_up(const Eigen::Vector3d& up_cam, double height) {
  const Eigen::Vector3d z = up_cam.normalized();
  Eigen::Vector3d y = Eigen::Vector3d::UnitZ() - z.z() * z;  // camera forward on the floor
  if (y.norm() < 1e-6) y = Eigen::Vector3d::UnitY() - z.y() * z;
  y.normalize();
  const Eigen::Vector3d x = y.cross(z);
  Eigen::Matrix3d Rt;  // R_wc^T: columns are the world axes in the camera frame
  Rt.col(0) = x;
  Rt.col(1) = y;
  Rt.col(2) = z;
  return SE3(Eigen::Matrix3d(Rt.transpose()), Eigen::Vector3d(0, 0, height));
}

}  // namespace popslam
