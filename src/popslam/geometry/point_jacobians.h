#pragma once
// Analytic Jacobians of transforming a point, for hand-written factors.
// Perturbations are on the right (geometry/se3.h, geometry/sim3.h):
//   d/dxi [ (T exp(xi)) p ] at xi = 0, and d/dp [ T p ].
// tests/geometry/test_jacobians.cpp checks each against central differences.
#include <Eigen/Core>

#include "popslam/geometry/se3.h"
#include "popslam/geometry/sim3.h"
#include "popslam/geometry/so3.h"

namespace popslam {

/// d(T exp(xi) p)/d xi at xi = 0, xi = (rho, omega): R [I, -[p]x]  (3x6).
template <class S>
Eigen::Matrix<S, 3, 6> d_transform_point_d_xi(const SE3T<S>& T, const Eigen::Matrix<S, 3, 1>& p) {
  Eigen::Matrix<S, 3, 6> J;
  const Eigen::Matrix<S, 3, 3> R = T.rotation();
  J.template leftCols<3>() = R;
  J.template rightCols<3>() = -R * hat<S>(p);
  return J;
}

/// d(T p)/dp = R.
template <class S>
Eigen::Matrix<S, 3, 3> d_transform_point_d_p(const SE3T<S>& T) {
  return T.rotation();
}

/// d(S exp(xi) p)/d xi at xi = 0, xi = (rho, omega, sigma): s R [I, -[p]x, p]  (3x7).
template <class S>
Eigen::Matrix<S, 3, 7> d_transform_point_d_xi(const Sim3T<S>& T, const Eigen::Matrix<S, 3, 1>& p) {
  Eigen::Matrix<S, 3, 7> J;
  const Eigen::Matrix<S, 3, 3> sR = T.scale() * T.rotation();
  J.template leftCols<3>() = sR;
  J.template block<3, 3>(0, 3) = -sR * hat<S>(p);
  J.template rightCols<1>() = sR * p;
  return J;
}

/// d(S p)/dp = s R.
template <class S>
Eigen::Matrix<S, 3, 3> d_transform_point_d_p(const Sim3T<S>& T) {
  return T.scale() * T.rotation();
}

}  // namespace popslam
