#include "popslam/backend/factors.h"

#include <cmath>

#include "popslam/backend/lie_jacobians.h"
#include "popslam/geometry/plane_jacobians.h"
#include "popslam/geometry/so3.h"

namespace popslam::backend {

using RowMat37 = Eigen::Matrix<double, 3, 7, Eigen::RowMajor>;
using RowMat34 = Eigen::Matrix<double, 3, 4, Eigen::RowMajor>;
using RowMat67 = Eigen::Matrix<double, 6, 7, Eigen::RowMajor>;

Eigen::Matrix<double, 3, 2> tangent_basis(const Eigen::Vector3d& n) {
  // Cross with the axis of smallest |n_i|: never near-parallel to n.
  int k = 0;
  n.cwiseAbs().minCoeff(&k);
  const Eigen::Vector3d b1 = n.cross(Eigen::Vector3d::Unit(k)).normalized();
  Eigen::Matrix<double, 3, 2> B;
  B.col(0) = b1;
  B.col(1) = n.cross(b1);
  return B;
}

Eigen::Vector3d plane_measurement_error(const SE3& T, const Plane& pw, const Plane& z, PlaneErrorModel model,
                                        Mat36* J_pose, Eigen::Matrix3d* J_plane) {
  Eigen::Matrix<double, 4, 6> du_dxi;
  Eigen::Matrix<double, 4, 3> du_dd;
  const bool want = J_pose || J_plane;
  const Eigen::Vector4d u = plane_transform_unnormalised(pw, T, want ? &du_dxi : nullptr, want ? &du_dd : nullptr);

  Eigen::Vector3d e;
  Eigen::Matrix<double, 3, 4> de_du;
  if (model == PlaneErrorModel::kQuaternion) {
    const double un = u.norm();
    const Plane h(u);  // normalised
    e = h.error(z);
    if (want) {
      // Left tangent at h: eps = MinusJacobian(h) du/|u| (MinusJacobian(h) h = 0,
      // so the normalisation's radial part drops out); then
      // Log(Exp(eps) Exp(e)) ~ e + J_l^-1(e) eps. Valid for either sign of h
      // and z: the SO(3) rotation of q and -q is the same.
      de_du = so3_left_jacobian_inv(e) * plane_minus_jacobian(h.data()) / un;
    }
  } else {
    // Canonical sign of z (largest normal component positive) so that z and
    // -z give the same basis B and hence the same error.
    Eigen::Vector3d nz = z.normal();
    double dz = z.offset();
    int imax = 0;
    nz.cwiseAbs().maxCoeff(&imax);
    if (nz(imax) < 0) {
      nz = -nz;
      dz = -dz;
    }
    const double gv = u.head<3>().norm();
    const double s = (u.head<3>().dot(nz) >= 0) ? 1.0 : -1.0;
    const Eigen::Vector3d nh = s * u.head<3>() / gv;
    const double dh = s * u(3) / gv;
    const Eigen::Matrix<double, 3, 2> B = tangent_basis(nz);
    e.head<2>() = B.transpose() * nh;
    e(2) = dh - dz;
    if (want) {
      de_du.setZero();
      de_du.block<2, 3>(0, 0) = s * B.transpose() * (Eigen::Matrix3d::Identity() - nh * nh.transpose()) / gv;
      de_du.block<1, 3>(2, 0) = -s * dh * nh.transpose() / gv;
      de_du(2, 3) = s / gv;
    }
  }
  if (J_pose) *J_pose = de_du * du_dxi;
  if (J_plane) *J_plane = de_du * du_dd;
  return e;
}

Vec6 odometry_error(const SE3& Ta, const SE3& Tb, const SE3& Z, Mat6* J_a, Mat6* J_b) {
  const SE3 Tab = Ta.inverse() * Tb;
  const Vec6 e = (Z.inverse() * Tab).log();
  if (J_a || J_b) {
    const Mat6 Jri = se3_right_jacobian_inv(e);
    if (J_b) *J_b = Jri;
    if (J_a) *J_a = -Jri * Tab.inverse().adjoint();
  }
  return e;
}

Vec6 pose_prior_error(const SE3& T, const SE3& P, Mat6* J) {
  const Vec6 e = (P.inverse() * T).log();
  if (J) *J = se3_right_jacobian_inv(e);
  return e;
}

Eigen::Vector3d plane_prior_error(const Plane& pi, const Plane& prior, Eigen::Matrix3d* J) {
  const Eigen::Vector3d e = pi.error(prior);
  if (J) *J = so3_left_jacobian_inv(e);
  return e;
}

double vertical_error(const Plane& pi, Eigen::Matrix<double, 1, 3>* J) {
  const Eigen::Vector3d v = pi.coeffs().head<3>();
  const double nv = v.norm();
  const double e = v.z() / nv;
  if (J) {
    // d(v_z / |v|)/dv = (e_z - e v / |v|)^T / |v|; the offset does not enter.
    Eigen::Matrix<double, 1, 4> de_dpi = Eigen::Matrix<double, 1, 4>::Zero();
    de_dpi.head<3>() = (Eigen::Vector3d::UnitZ() - e * v / nv).transpose() / nv;
    *J = de_dpi * plane_plus_jacobian(pi.data());
  }
  return e;
}

static Plane plane_from(const double* p) { return Plane(Eigen::Vector4d(p[0], p[1], p[2], p[3])); }

bool PlaneMeasurementCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const SE3 T = SE3::from_data(parameters[0]);
  const Plane pw = plane_from(parameters[1]);
  Mat36 Jx;
  Eigen::Matrix3d Jp;
  const bool jx = jacobians && jacobians[0], jp = jacobians && jacobians[1];
  const Eigen::Vector3d e = plane_measurement_error(T, pw, z_, model_, jx ? &Jx : nullptr, jp ? &Jp : nullptr);
  Eigen::Map<Eigen::Vector3d>{residuals} = L_ * e;
  if (jx) Eigen::Map<RowMat37>{jacobians[0]} = L_ * Jx * pose_minus_jacobian(parameters[0]);
  if (jp) Eigen::Map<RowMat34>{jacobians[1]} = L_ * Jp * plane_minus_jacobian(pw.data());
  return e.allFinite();
}

bool OdometryCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const SE3 Ta = SE3::from_data(parameters[0]), Tb = SE3::from_data(parameters[1]);
  Mat6 Ja, Jb;
  const bool ja = jacobians && jacobians[0], jb = jacobians && jacobians[1];
  const Vec6 e = odometry_error(Ta, Tb, Z_, ja ? &Ja : nullptr, jb ? &Jb : nullptr);
  Eigen::Map<Vec6>{residuals} = L_ * e;
  if (ja) Eigen::Map<RowMat67>{jacobians[0]} = L_ * Ja * pose_minus_jacobian(parameters[0]);
  if (jb) Eigen::Map<RowMat67>{jacobians[1]} = L_ * Jb * pose_minus_jacobian(parameters[1]);
  return e.allFinite();
}

bool PosePriorCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const SE3 T = SE3::from_data(parameters[0]);
  Mat6 J;
  const bool j = jacobians && jacobians[0];
  const Vec6 e = pose_prior_error(T, P_, j ? &J : nullptr);
  Eigen::Map<Vec6>{residuals} = L_ * e;
  if (j) Eigen::Map<RowMat67>{jacobians[0]} = L_ * J * pose_minus_jacobian(parameters[0]);
  return e.allFinite();
}

bool PlanePriorCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const Plane p = plane_from(parameters[0]);
  Eigen::Matrix3d J;
  const bool j = jacobians && jacobians[0];
  const Eigen::Vector3d e = plane_prior_error(p, P_, j ? &J : nullptr);
  Eigen::Map<Eigen::Vector3d>{residuals} = L_ * e;
  if (j) Eigen::Map<RowMat34>{jacobians[0]} = L_ * J * plane_minus_jacobian(p.data());
  return e.allFinite();
}

bool VerticalPriorCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const Plane p = plane_from(parameters[0]);
  Eigen::Matrix<double, 1, 3> J;
  const bool j = jacobians && jacobians[0];
  const double e = vertical_error(p, j ? &J : nullptr);
  residuals[0] = w_ * e;
  if (j) Eigen::Map<Eigen::Matrix<double, 1, 4>>{jacobians[0]} = w_ * J * plane_minus_jacobian(p.data());
  return std::isfinite(e);
}

}  // namespace popslam::backend
