#include "popslam/backend/ground_edge_factor.h"

#include <cmath>
#include <limits>

#include "popslam/backend/factors.h"
#include "popslam/backend/lie_jacobians.h"
#include "popslam/geometry/plane_jacobians.h"
#include "popslam/geometry/so3.h"

namespace popslam::backend {

Eigen::Vector2d ground_edge_error(const SE3& T, const Plane& wall, const Eigen::Vector2d& p0,
                                  const Eigen::Vector2d& p1, const Intrinsics& K, Eigen::Matrix<double, 2, 6>* J_pose,
                                  Eigen::Matrix<double, 2, 3>* J_plane, double height, Eigen::Vector2d* J_height) {
  const bool want = J_pose || J_plane || J_height;
  Eigen::Matrix<double, 4, 6> Aw_xi;
  Eigen::Matrix<double, 4, 3> Aw_dd;
  const Eigen::Vector4d uw = plane_transform_unnormalised(wall, T, want ? &Aw_xi : nullptr, want ? &Aw_dd : nullptr);
  // The horizontal plane (0, 0, 1, -height) in the camera frame (as
  // plane_transform_unnormalised: m is homogeneous in it): (R^T e_z, t_z - h).
  const Eigen::Vector3d nw = uw.head<3>(), ng = T.rotation().transpose() * Eigen::Vector3d::UnitZ();
  const double dw = uw(3), dg = T.translation().z() - height;
  Eigen::Matrix<double, 4, 6> Ag_xi = Eigen::Matrix<double, 4, 6>::Zero();
  Ag_xi.block<3, 3>(0, 3) = hat<double>(ng);
  Ag_xi.block<1, 3>(3, 0) = ng.transpose();
  const Eigen::Vector3d m = dg * nw - dw * ng;

  const double fx = K(0), fy = K(1), cx = K(2), cy = K(3);
  Eigen::Matrix3d KinvT;  // l = K^-T m
  KinvT << 1 / fx, 0, 0, 0, 1 / fy, 0, -cx / fx, -cy / fy, 1;
  const Eigen::Vector3d l = KinvT * m;
  const double s = std::hypot(l(0), l(1));
  // |l_xy| relative to |l| ~ 0 means the projected line is at infinity.
  if (!(s > 1e-12 * (l.norm() + 1e-300)) || !std::isfinite(s)) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    return {nan, nan};
  }
  const Eigen::Vector3d q0(p0.x(), p0.y(), 1), q1(p1.x(), p1.y(), 1);
  const Eigen::Vector2d e(l.dot(q0) / s, l.dot(q1) / s);
  if (want) {
    Eigen::Matrix<double, 2, 3> de_dl;
    const Eigen::RowVector3d lxy(l(0), l(1), 0);
    de_dl.row(0) = q0.transpose() / s - e(0) * lxy / (s * s);
    de_dl.row(1) = q1.transpose() / s - e(1) * lxy / (s * s);
    const Eigen::Matrix<double, 2, 3> de_dm = de_dl * KinvT;
    if (J_pose) {
      // dm = dg dnw + nw ddg - dw dng - ng ddw.
      const Eigen::Matrix<double, 3, 6> dm_dxi = dg * Aw_xi.topRows<3>() + nw * Ag_xi.row(3) -
                                                 dw * Ag_xi.topRows<3>() - ng * Aw_xi.row(3);
      *J_pose = de_dm * dm_dxi;
    }
    if (J_plane) {
      const Eigen::Matrix3d dm_dd = dg * Aw_dd.topRows<3>() - ng * Aw_dd.row(3);
      *J_plane = de_dm * dm_dd;
    }
    if (J_height) *J_height = -(de_dm * nw);  // d dg / dh = -1
  }
  return e;
}

namespace {

// Both costs: residual w e and the Jacobians asked for (row-major, w.r.t. the
// pose's 7 and the plane's 4 ambient parameters, and the height).
bool evaluate_edge(const double* pose, const double* plane, double height, const Eigen::Vector2d& p0,
                   const Eigen::Vector2d& p1, const Intrinsics& K, double w, double* residuals, double* J_pose,
                   double* J_plane, double* J_height) {
  const SE3 T = SE3::from_data(pose);
  const Plane wall(Eigen::Vector4d(plane[0], plane[1], plane[2], plane[3]));
  Eigen::Matrix<double, 2, 6> Jx;
  Eigen::Matrix<double, 2, 3> Jp;
  Eigen::Vector2d Jh;
  const Eigen::Vector2d e = ground_edge_error(T, wall, p0, p1, K, J_pose ? &Jx : nullptr, J_plane ? &Jp : nullptr,
                                              height, J_height ? &Jh : nullptr);
  if (!e.allFinite()) return false;
  Eigen::Map<Eigen::Vector2d>{residuals} = w * e;
  using RowMat27 = Eigen::Matrix<double, 2, 7, Eigen::RowMajor>;
  using RowMat24 = Eigen::Matrix<double, 2, 4, Eigen::RowMajor>;
  if (J_pose) Eigen::Map<RowMat27>{J_pose} = w * Jx * pose_minus_jacobian(pose);
  if (J_plane) Eigen::Map<RowMat24>{J_plane} = w * Jp * plane_minus_jacobian(wall.data());
  if (J_height) Eigen::Map<Eigen::Vector2d>{J_height} = w * Jh;
  return true;
}

double* jacobian(double** jacobians, int i) { return jacobians ? jacobians[i] : nullptr; }

}  // namespace

bool GroundEdgeCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  return evaluate_edge(parameters[0], parameters[1], 0.0, p0_, p1_, K_, w_, residuals, jacobian(jacobians, 0),
                       jacobian(jacobians, 1), nullptr);
}

bool TopEdgeCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  return evaluate_edge(parameters[0], parameters[1], parameters[2][0], p0_, p1_, K_, w_, residuals,
                       jacobian(jacobians, 0), jacobian(jacobians, 1), jacobian(jacobians, 2));
}

}  // namespace popslam::backend
