#include "popslam/backend/manifolds.h"

#include <Eigen/Core>

#include "popslam/backend/lie_jacobians.h"
#include "popslam/geometry/plane.h"
#include "popslam/geometry/se3.h"

namespace popslam::backend {

using RowMat76 = Eigen::Matrix<double, 7, 6, Eigen::RowMajor>;
using RowMat67 = Eigen::Matrix<double, 6, 7, Eigen::RowMajor>;
using RowMat43 = Eigen::Matrix<double, 4, 3, Eigen::RowMajor>;
using RowMat34 = Eigen::Matrix<double, 3, 4, Eigen::RowMajor>;

bool PoseManifold::Plus(const double* x, const double* delta, double* out) const {
  const SE3 T = SE3::from_data(x) * SE3::exp(Eigen::Map<const Vec6>(delta));
  for (int i = 0; i < 7; ++i) out[i] = T.data()[i];
  return true;
}

bool PoseManifold::PlusJacobian(const double* x, double* jacobian) const {
  Eigen::Map<RowMat76>{jacobian} = pose_plus_jacobian(x);
  return true;
}

bool PoseManifold::Minus(const double* y, const double* x, double* out) const {
  Eigen::Map<Vec6>{out} = (SE3::from_data(x).inverse() * SE3::from_data(y)).log();
  return true;
}

bool PoseManifold::MinusJacobian(const double* x, double* jacobian) const {
  Eigen::Map<RowMat67>{jacobian} = pose_minus_jacobian(x);
  return true;
}

bool PlaneManifold::Plus(const double* x, const double* delta, double* out) const {
  const Plane p = Plane(Eigen::Vector4d(x[0], x[1], x[2], x[3])).retract(Eigen::Map<const Eigen::Vector3d>(delta));
  for (int i = 0; i < 4; ++i) out[i] = p.data()[i];
  return true;
}

bool PlaneManifold::PlusJacobian(const double* x, double* jacobian) const {
  Eigen::Map<RowMat43>{jacobian} = plane_plus_jacobian(x);
  return true;
}

bool PlaneManifold::Minus(const double* y, const double* x, double* out) const {
  const Plane py(Eigen::Vector4d(y[0], y[1], y[2], y[3])), px(Eigen::Vector4d(x[0], x[1], x[2], x[3]));
  Eigen::Map<Eigen::Vector3d>{out} = py.error(px);
  return true;
}

bool PlaneManifold::MinusJacobian(const double* x, double* jacobian) const {
  Eigen::Map<RowMat34>{jacobian} = plane_minus_jacobian(x);
  return true;
}

}  // namespace popslam::backend
