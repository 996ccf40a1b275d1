#pragma once
// Factors of the plane graph (Pop-up SLAM Sec. IV-B, Kaess ICRA 2015), as
// plain functions (error + tangent Jacobians, used by the tests) and as Ceres
// cost functions with analytic Jacobians.
//
// Tangent Jacobians are w.r.t. the manifolds of backend/manifolds.h: right
// pose perturbation xi = (rho, omega), left half-angle plane retraction delta.
// Ceres wants Jacobians w.r.t. the ambient parameters; the cost functions pass
// J_tangent * MinusJacobian(x), which Ceres multiplies by PlusJacobian(x)
// (MinusJacobian * PlusJacobian = I), so the solver sees J_tangent exactly.
#include <ceres/sized_cost_function.h>

#include <Eigen/Core>

#include "popslam/backend/plane_noise.h"
#include "popslam/geometry/plane.h"
#include "popslam/geometry/se3.h"

namespace popslam::backend {

using Mat36 = Eigen::Matrix<double, 3, 6>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

/// Unwhitened plane measurement error (Sec. IV-B), h = T_world_cam^T pi_world:
///  - kQuaternion:   e = Log(q(normalize(h)) * q(z)^-1)   (Kaess 2015);
///  - kNormalOffset: e = [B(n_z)^T n_h ; d_h - d_z] with (n_h, d_h) the
///    unit-normal form of h, sign chosen so that n_h . n_z >= 0, and B(n_z) a
///    fixed orthonormal basis of the plane orthogonal to n_z (GTSAM-like).
/// Both are invariant to the signs of pi_world and z.
Eigen::Vector3d plane_measurement_error(const SE3& T_world_cam, const Plane& plane_world, const Plane& z_cam,
                                        PlaneErrorModel model, Mat36* J_pose = nullptr,
                                        Eigen::Matrix3d* J_plane = nullptr);

/// Odometry error e = Log(Z^-1 T_a^-1 T_b) (Z = measured T_a_b), with
/// de/dxi_a = -J_r^-1(e) Ad(T_b^-1 T_a), de/dxi_b = J_r^-1(e).
Vec6 odometry_error(const SE3& T_a, const SE3& T_b, const SE3& Z, Mat6* J_a = nullptr, Mat6* J_b = nullptr);

/// Pose prior e = Log(P^-1 T), de/dxi = J_r^-1(e).
Vec6 pose_prior_error(const SE3& T, const SE3& P, Mat6* J = nullptr);

/// Plane prior e = Log(q(pi) q(prior)^-1), de/ddelta = J_l^-1(e) (SO(3)).
Eigen::Vector3d plane_prior_error(const Plane& pi, const Plane& prior, Eigen::Matrix3d* J = nullptr);

/// Verticality of a wall: e = n_z of its unit normal (0 for a vertical wall),
/// de/ddelta (1x3).
double vertical_error(const Plane& pi, Eigen::Matrix<double, 1, 3>* J = nullptr);

/// Orthonormal basis (3x2) of the plane orthogonal to unit n.
Eigen::Matrix<double, 3, 2> tangent_basis(const Eigen::Vector3d& n);

// ---- Ceres cost functions: residual = sqrt_info * error.

class PlaneMeasurementCost final : public ceres::SizedCostFunction<3, 7, 4> {
 public:
  PlaneMeasurementCost(const Plane& z_cam, const Eigen::Matrix3d& sqrt_info, PlaneErrorModel model)
      : z_(z_cam), L_(sqrt_info), model_(model) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;
  void set_measurement(const Plane& z_cam, const Eigen::Matrix3d& sqrt_info) {
    z_ = z_cam;
    L_ = sqrt_info;
  }
  const Plane& measurement() const { return z_; }
  const Eigen::Matrix3d& sqrt_info() const { return L_; }

 private:
  Plane z_;
  Eigen::Matrix3d L_;
  PlaneErrorModel model_;
};

class OdometryCost final : public ceres::SizedCostFunction<6, 7, 7> {
 public:
  OdometryCost(const SE3& T_a_b, const Mat6& sqrt_info) : Z_(T_a_b), L_(sqrt_info) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  SE3 Z_;
  Mat6 L_;
};

class PosePriorCost final : public ceres::SizedCostFunction<6, 7> {
 public:
  PosePriorCost(const SE3& prior, const Mat6& sqrt_info) : P_(prior), L_(sqrt_info) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  SE3 P_;
  Mat6 L_;
};

class PlanePriorCost final : public ceres::SizedCostFunction<3, 4> {
 public:
  PlanePriorCost(const Plane& prior, const Eigen::Matrix3d& sqrt_info) : P_(prior), L_(sqrt_info) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  Plane P_;
  Eigen::Matrix3d L_;
};

/// Residual = e / sigma with e = vertical_error (walls are vertical,
/// Sec. III-C; a prior for landmarks measured only through their ground edge).
class VerticalPriorCost final : public ceres::SizedCostFunction<1, 4> {
 public:
  explicit VerticalPriorCost(double sigma) : w_(1.0 / sigma) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  double w_;
};

}  // namespace popslam::backend
