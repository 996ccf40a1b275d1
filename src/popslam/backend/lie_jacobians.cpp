#include "popslam/backend/lie_jacobians.h"

#include <cmath>

#include "popslam/geometry/plane_jacobians.h"

namespace popslam::backend {

Eigen::Matrix3d se3_q_block(const Eigen::Vector3d& rho, const Eigen::Vector3d& omega) {
  const Eigen::Matrix3d P = hat<double>(omega), Rh = hat<double>(rho);
  const double t2 = omega.squaredNorm();
  double c1, c2, c3;
  if (t2 < 1e-6) {
    // Taylor series of the three coefficients (cancellation below |omega| ~ 1e-3).
    c1 = 1.0 / 6 - t2 / 120;
    c2 = 1.0 / 24 - t2 / 720;
    c3 = 1.0 / 120 - t2 / 2520;
  } else {
    const double t = std::sqrt(t2), s = std::sin(t), c = std::cos(t);
    c1 = (t - s) / (t2 * t);
    c2 = (t2 + 2 * c - 2) / (2 * t2 * t2);
    c3 = (2 * t - 3 * s + t * c) / (2 * t2 * t2 * t);
  }
  return 0.5 * Rh + c1 * (P * Rh + Rh * P + P * Rh * P) + c2 * (P * P * Rh + Rh * P * P - 3 * P * Rh * P) +
         c3 * (P * Rh * P * P + P * P * Rh * P);
}

Mat6 se3_left_jacobian(const Vec6& xi) {
  const Eigen::Vector3d rho = xi.head<3>(), omega = xi.tail<3>();
  Mat6 J = Mat6::Zero();
  const Eigen::Matrix3d Jl = so3_left_jacobian(omega);
  J.topLeftCorner<3, 3>() = Jl;
  J.bottomRightCorner<3, 3>() = Jl;
  J.topRightCorner<3, 3>() = se3_q_block(rho, omega);
  return J;
}

Mat6 se3_left_jacobian_inv(const Vec6& xi) {
  const Eigen::Vector3d rho = xi.head<3>(), omega = xi.tail<3>();
  Mat6 J = Mat6::Zero();
  const Eigen::Matrix3d Ji = so3_left_jacobian_inv(omega);
  J.topLeftCorner<3, 3>() = Ji;
  J.bottomRightCorner<3, 3>() = Ji;
  J.topRightCorner<3, 3>() = -Ji * se3_q_block(rho, omega) * Ji;
  return J;
}

Eigen::Matrix<double, 7, 6> pose_plus_jacobian(const double* x) {
  // q' = q * (omega/2, 1): d vec/d omega = (qw I + [qv]x)/2, d w/d omega = -qv^T/2;
  // t' = t + R rho.
  const Eigen::Vector3d qv(x[0], x[1], x[2]);
  const double qw = x[3];
  Eigen::Matrix<double, 7, 6> J = Eigen::Matrix<double, 7, 6>::Zero();
  J.block<3, 3>(0, 3) = 0.5 * (qw * Eigen::Matrix3d::Identity() + hat<double>(qv));
  J.block<1, 3>(3, 3) = -0.5 * qv.transpose();
  J.block<3, 3>(4, 0) = Eigen::Quaterniond(qw, qv.x(), qv.y(), qv.z()).toRotationMatrix();
  return J;
}

Eigen::Matrix<double, 6, 7> pose_minus_jacobian(const double* x) {
  // omega ~ 2 vec(q^-1 * q_y), rho ~ R^T (t_y - t).
  const Eigen::Vector3d qv(x[0], x[1], x[2]);
  const double qw = x[3];
  Eigen::Matrix<double, 6, 7> J = Eigen::Matrix<double, 6, 7>::Zero();
  J.block<3, 3>(3, 0) = 2.0 * (qw * Eigen::Matrix3d::Identity() - hat<double>(qv));
  J.block<3, 1>(3, 3) = -2.0 * qv;
  J.block<3, 3>(0, 4) = Eigen::Quaterniond(qw, qv.x(), qv.y(), qv.z()).toRotationMatrix().transpose();
  return J;
}

Eigen::Matrix<double, 4, 3> plane_plus_jacobian(const double* x) {
  return plane_retraction_jacobian(Eigen::Vector4d(x[0], x[1], x[2], x[3]));
}

Eigen::Matrix<double, 3, 4> plane_minus_jacobian(const double* x) {
  // delta ~ 2 vec(q_y * q^-1) = 2 (qw y_v - y_w qv + [qv]x y_v).
  const Eigen::Vector3d qv(x[0], x[1], x[2]);
  const double qw = x[3];
  Eigen::Matrix<double, 3, 4> J;
  J.leftCols<3>() = 2.0 * (qw * Eigen::Matrix3d::Identity() + hat<double>(qv));
  J.col(3) = -2.0 * qv;
  return J;
}

}  // namespace popslam::backend
