#pragma once
// Analytic Jacobians of transforming a plane (Pop-up SLAM eq. (1),
// pi_b = T_a_b^T pi_a), the one implementation the backend's plane factors
// (backend/factors.h, backend/ground_edge_factor.h) build on.
//
// What is differentiated, exactly. Let h(T, pi) = pi.transformed_to(T)
// (normalised to a unit 4-vector) and h0 = h(T_a_b, pi_a). The error
//
//   e(xi, delta) = Log( q(h(T_a_b * SE3::exp(xi), pi_a.retract(delta))) * q(h0)^-1 )
//                = h(T_a_b exp(xi), pi_a (+) delta).error(h0)
//
// lives on the tangent of the plane manifold at h0 (left, half-angle
// retraction of geometry/plane.h: h0.retract(e) is the perturbed plane to
// first order). The Jacobians are de/dxi (3x6, xi = (rho, omega), right pose
// perturbation as geometry/se3.h) and de/ddelta (3x3, delta the left
// retraction of pi_a), both at xi = 0, delta = 0. Invariant to the sign of
// pi_a. tests/geometry/test_jacobians.cpp checks them against central
// differences of exactly the expression above.
//
// Closed form, with pi_a = (n, d), M = T^T = [R^T 0; t^T 1], u = M pi_a,
// h0 = u/|u| = (hv, hw):
//   de/du     = (2/|u|) A(h0),        A(p) = [p_w I + [p_v]x, -p_v]   (3x4)
//   du/dxi    = [0, [R^T n]x; n^T R, 0]                               (4x6)
//   du/ddelta = M B(pi_a),            B(p) = 1/2 [p_w I - [p_v]x; -p_v^T] (4x3)
#include <Eigen/Core>

#include "popslam/geometry/plane.h"
#include "popslam/geometry/se3.h"
#include "popslam/geometry/so3.h"

namespace popslam {

/// d(pi.retract(delta))/d delta at delta = 0 (4x3): B(pi) above, the
/// tangent-to-ambient map of the plane's left half-angle retraction.
inline Eigen::Matrix<double, 4, 3> plane_retraction_jacobian(const Eigen::Vector4d& pi) {
  // (delta/2, 1) * q: d vec/d delta = (qw I - [qv]x)/2, d w/d delta = -qv^T/2.
  const Eigen::Vector3d qv = pi.head<3>();
  const double qw = pi(3);
  Eigen::Matrix<double, 4, 3> J;
  J.topRows<3>() = 0.5 * (qw * Eigen::Matrix3d::Identity() - hat<double>(qv));
  J.row(3) = -0.5 * qv.transpose();
  return J;
}

/// u = T_a_b^T pi_a (eq. (1), not normalised) and, where the pointers are
/// non-null, du/dxi (4x6, right pose perturbation) and du/ddelta (4x3, left
/// retraction of pi_a) of the closed form above.
inline Eigen::Vector4d plane_transform_unnormalised(const Plane& plane_a, const SE3& T_a_b,
                                                    Eigen::Matrix<double, 4, 6>* du_dxi = nullptr,
                                                    Eigen::Matrix<double, 4, 3>* du_ddelta = nullptr) {
  const Eigen::Vector4d& pi = plane_a.coeffs();
  const Eigen::Vector3d n = pi.head<3>();
  const Eigen::Matrix3d R = T_a_b.rotation();
  const Eigen::Vector3d t = T_a_b.translation();
  const Eigen::Vector3d n_b = R.transpose() * n;
  Eigen::Vector4d u;
  u << n_b, n.dot(t) + pi(3);
  // Right perturbation: n_b' = Exp(-w) R^T n ~ n_b + [n_b]x w, d_b' = d_b + n_b . rho.
  if (du_dxi) {
    du_dxi->setZero();
    du_dxi->block<3, 3>(0, 3) = hat<double>(n_b);
    du_dxi->block<1, 3>(3, 0) = n_b.transpose();
  }
  // du/ddelta = M B(pi_a), M = [R^T 0; t^T 1].
  if (du_ddelta) {
    const Eigen::Matrix<double, 4, 3> B = plane_retraction_jacobian(pi);
    du_ddelta->topRows<3>() = R.transpose() * B.topRows<3>();
    du_ddelta->row(3) = t.transpose() * B.topRows<3>() + B.row(3);
  }
  return u;
}

/// Returns h0 = plane_a.transformed_to(T_a_b) and, where the pointers are
/// non-null, de/dxi and de/ddelta of the error e defined above.
inline Plane plane_transform_with_jacobians(const Plane& plane_a, const SE3& T_a_b,
                                            Eigen::Matrix<double, 3, 6>* J_pose,
                                            Eigen::Matrix3d* J_plane) {
  Eigen::Matrix<double, 4, 6> du_dxi;
  Eigen::Matrix<double, 4, 3> du_ddelta;
  const Eigen::Vector4d u =
      plane_transform_unnormalised(plane_a, T_a_b, J_pose ? &du_dxi : nullptr, J_plane ? &du_ddelta : nullptr);
  const double norm_u = u.norm();
  const Plane h0(u);
  if (!J_pose && !J_plane) return h0;

  const Eigen::Vector3d hv = h0.coeffs().head<3>();
  const double hw = h0.coeffs()(3);
  Eigen::Matrix<double, 3, 4> de_du;
  de_du.leftCols<3>() = hw * Eigen::Matrix3d::Identity() + hat<double>(hv);
  de_du.col(3) = -hv;
  de_du *= 2.0 / norm_u;
  if (J_pose) *J_pose = de_du * du_dxi;
  if (J_plane) *J_plane = de_du * du_ddelta;
  return h0;
}

/// Plane measurement residual r = h(T_a_b, pi_a).error(measured_b)
///   = Log(q(pi_a.transformed_to(T_a_b)) * q(measured_b)^-1),
/// e.g. a = world, b = camera, measured_b the plane seen by the camera. The
/// Jacobians are dr/dxi (right pose perturbation) and dr/ddelta (left
/// retraction of pi_a) at zero, i.e. J_l^-1(r) times those of
/// plane_transform_with_jacobians (r(Exp(e) h0) = Log(Exp(e) Exp(r))).
inline Eigen::Vector3d plane_measurement_residual(const Plane& plane_a, const SE3& T_a_b, const Plane& measured_b,
                                                  Eigen::Matrix<double, 3, 6>* J_pose, Eigen::Matrix3d* J_plane) {
  const Plane h0 = plane_transform_with_jacobians(plane_a, T_a_b, J_pose, J_plane);
  const Eigen::Vector3d r = h0.error(measured_b);
  if (J_pose || J_plane) {
    const Eigen::Matrix3d Jl_inv = so3_left_jacobian_inv(r);
    if (J_pose) *J_pose = Jl_inv * *J_pose;
    if (J_plane) *J_plane = Jl_inv * *J_plane;
  }
  return r;
}

}  // namespace popslam
