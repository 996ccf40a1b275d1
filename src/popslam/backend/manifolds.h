#pragma once
// Ceres manifolds whose parameter blocks are the geometry types' memory.
//
//  - PoseManifold: SE3::data() = [qx qy qz qw tx ty tz], tangent
//    xi = (rho, omega), right perturbation  T (+) xi = T * SE3::exp(xi),
//    Minus(y, x) = Log(x^-1 y)  (geometry/se3.h).
//  - PlaneManifold: Plane::data() = (a, b, c, d) = quaternion d + ai + bj + ck,
//    left HALF-angle retraction  pi (+) delta = q(delta) * q(pi) (Kaess 2015,
//    geometry/plane.h), Minus(y, x) = Log(q(y) q(x)^-1), invariant to the sign
//    of y. Ceres's QuaternionManifold is the full-angle map: not used.
#include <ceres/manifold.h>

namespace popslam::backend {

class PoseManifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 7; }
  int TangentSize() const override { return 6; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

class PlaneManifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 4; }
  int TangentSize() const override { return 3; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

}  // namespace popslam::backend
