#pragma once
// Small closed-form derivatives used by the backend factors (double only).
//
//  - quaternion product matrices in Eigen coefficient order (x, y, z, w);
//  - SE(3) left/right Jacobians with the tangent ordering (rho, omega) of
//    geometry/se3.h (Barfoot, "State Estimation for Robotics", eq. 7.86);
//  - the tangent-space <-> ambient maps of the pose and plane manifolds
//    (used to lift tangent Jacobians into the ambient Jacobians Ceres wants).
#include <Eigen/Core>

#include "popslam/geometry/plane.h"
#include "popslam/geometry/se3.h"
#include "popslam/geometry/so3.h"

namespace popslam::backend {

using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

/// Q(rho, omega) block of the SE(3) left Jacobian.
Eigen::Matrix3d se3_q_block(const Eigen::Vector3d& rho, const Eigen::Vector3d& omega);
/// Left Jacobian J_l(xi) of SE(3): Exp(xi + d) ~ Exp(J_l d) Exp(xi).
Mat6 se3_left_jacobian(const Vec6& xi);
/// Inverse of the SE(3) left Jacobian.
Mat6 se3_left_jacobian_inv(const Vec6& xi);
/// Inverse of the SE(3) right Jacobian, J_r^-1(xi) = J_l^-1(-xi):
/// Log(Exp(xi) Exp(d)) ~ xi + J_r^-1(xi) d.
inline Mat6 se3_right_jacobian_inv(const Vec6& xi) { return se3_left_jacobian_inv(-xi); }

/// d(x (+) delta)/d delta at delta = 0 for the pose manifold T * Exp(xi),
/// ambient [qx qy qz qw tx ty tz] (7x6, row major as Ceres wants it).
Eigen::Matrix<double, 7, 6> pose_plus_jacobian(const double* x);
/// d Minus(y, x)/dy at y = x (6x7); pose_minus_jacobian * pose_plus_jacobian = I.
Eigen::Matrix<double, 6, 7> pose_minus_jacobian(const double* x);
/// d(q(delta) * q(pi))/d delta at 0 for the plane manifold (4x3).
Eigen::Matrix<double, 4, 3> plane_plus_jacobian(const double* x);
/// d Minus(y, x)/dy at y = x (3x4); minus * plus = I on the unit sphere.
Eigen::Matrix<double, 3, 4> plane_minus_jacobian(const double* x);

}  // namespace popslam::backend
