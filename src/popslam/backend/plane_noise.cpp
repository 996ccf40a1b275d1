#include "popslam/backend/plane_noise.h"

#include <algorithm>
#include <cmath>

#include "popslam/backend/factors.h"
#include "popslam/backend/lie_jacobians.h"
#include "popslam/core/error.h"

namespace popslam {

void PlaneNoiseOptions::check() const {
  if (!(angle0_deg > 0 && angle_per_m_deg >= 0 && offset0 > 0 && offset_per_m2 >= 0))
    throw Error("plane noise: angle0_deg and offset0 must be > 0, growth terms >= 0");
  if (!(min_distance >= 0 && max_distance >= min_distance))
    throw Error("plane noise: need 0 <= min_distance <= max_distance");
}

static double clamp_distance(double d, const PlaneNoiseOptions& o) {
  if (!std::isfinite(d)) return o.max_distance;
  return std::clamp(std::abs(d), o.min_distance, o.max_distance);
}

double PlaneNoiseOptions::sigma_angle(double distance) const {
  return (angle0_deg + angle_per_m_deg * clamp_distance(distance, *this)) * M_PI / 180.0;
}

double PlaneNoiseOptions::sigma_offset(double distance) const {
  const double d = clamp_distance(distance, *this);
  return offset0 + offset_per_m2 * d * d;
}

Eigen::Matrix3d plane_sqrt_information(const Plane& z, double sigma_angle, double sigma_offset,
                                       PlaneErrorModel model) {
  const Eigen::Vector3d w(1.0 / sigma_angle, 1.0 / sigma_angle, 1.0 / sigma_offset);
  if (model == PlaneErrorModel::kNormalOffset) return w.asDiagonal();
  // Physical perturbation p = (alpha1, alpha2, dd) of z = (n, d)/s, s = sqrt(1+d^2):
  // dpi/dalpha_i = (b_i, 0)/s, dpi/dd = (-d n, 1)/s^3; e = MinusJacobian(z) dpi,
  // so e = J p and Sigma_e = J S J^T, i.e. L = S^-1/2 J^-1. The three columns
  // are orthogonal tangent vectors of S^3 at z, so J is always invertible.
  const Eigen::Vector3d n = z.normal();
  const double d = z.offset();
  const double s = std::sqrt(1.0 + d * d);
  const Eigen::Matrix<double, 3, 2> B = backend::tangent_basis(n);
  Eigen::Matrix<double, 4, 3> dpi;
  dpi.block<3, 2>(0, 0) = B / s;
  dpi.block<1, 2>(3, 0).setZero();
  dpi.block<3, 1>(0, 2) = -d * n / (s * s * s);
  dpi(3, 2) = 1.0 / (s * s * s);
  // z.coeffs() == (n, d)/s exactly (normal() and offset() are its own scaling).
  const Eigen::Matrix3d J = backend::plane_minus_jacobian(z.data()) * dpi;
  return w.asDiagonal() * J.inverse();
}

Eigen::Matrix3d plane_sqrt_information(const Plane& z, double distance, const PlaneNoiseOptions& noise,
                                       PlaneErrorModel model) {
  return plane_sqrt_information(z, noise.sigma_angle(distance), noise.sigma_offset(distance), model);
}

Eigen::Matrix<double, 6, 6> pose_sqrt_information(const Eigen::Vector3d& sigma_xyz, const Eigen::Vector3d& sigma_rpy) {
  Eigen::Matrix<double, 6, 1> w;
  w << sigma_xyz.cwiseInverse(), sigma_rpy.cwiseInverse();
  return w.asDiagonal();
}

}  // namespace popslam
