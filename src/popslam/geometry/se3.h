#pragma once
// Rigid transform SE(3), templated on the scalar (double or ceres::Jet).
//
// Conventions (used everywhere in popslam):
//  - A pose is named for the frames it maps: T_world_cam maps camera
//    coordinates to world coordinates, p_world = T_world_cam * p_cam
//    (camera-to-world, as TUM ground truth).
//  - Memory: 7 contiguous scalars [qx qy qz qw tx ty tz]; data() is the Ceres
//    parameter block of a pose (see backend/manifolds.h).
//  - Tangent vector xi = (rho, omega): translation part first, rotation part
//    last (as Sophus). exp(xi) = [exp(omega), J_l(omega) rho; 0 1].
//  - Perturbations are applied on the right: T (+) xi = T * exp(xi).
#include <cmath>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "popslam/geometry/so3.h"

namespace popslam {

template <class S>
class SE3T {
 public:
  using Vec3 = Eigen::Matrix<S, 3, 1>;
  using Vec6 = Eigen::Matrix<S, 6, 1>;
  using Mat3 = Eigen::Matrix<S, 3, 3>;
  using Mat4 = Eigen::Matrix<S, 4, 4>;
  using Quat = Eigen::Quaternion<S>;

  SE3T() { set(Quat::Identity(), Vec3::Zero()); }
  SE3T(const Quat& q, const Vec3& t) { set(q.normalized(), t); }
  SE3T(const Mat3& R, const Vec3& t) { set(Quat(R).normalized(), t); }
  explicit SE3T(const Mat4& T) { set(Quat(Mat3(T.template topLeftCorner<3, 3>())).normalized(), T.template topRightCorner<3, 1>()); }
  /// View of a raw parameter block [qx qy qz qw tx ty tz].
  static SE3T from_data(const S* d) {
    SE3T out;
    for (int i = 0; i < 7; ++i) out.d_[i] = d[i];
    return out;
  }

  static SE3T identity() { return SE3T(); }

  Eigen::Map<const Quat> quaternion() const { return Eigen::Map<const Quat>(d_); }
  Eigen::Map<const Vec3> translation() const { return Eigen::Map<const Vec3>(d_ + 4); }
  Eigen::Map<Vec3> translation() { return Eigen::Map<Vec3>(d_ + 4); }
  Mat3 rotation() const { return quaternion().toRotationMatrix(); }
  Mat4 matrix() const {
    Mat4 m = Mat4::Identity();
    m.template topLeftCorner<3, 3>() = rotation();
    m.template topRightCorner<3, 1>() = translation();
    return m;
  }
  Eigen::Matrix<S, 3, 4> matrix3x4() const { return matrix().template topRows<3>(); }

  const S* data() const { return d_; }
  S* data() { return d_; }
  /// Every one of the seven stored scalars finite.
  bool all_finite() const {
    for (int i = 0; i < 7; ++i)
      if (!std::isfinite(d_[i])) return false;
    return true;
  }

  void set_quaternion(const Quat& q) {
    Eigen::Map<Quat> m(d_);
    m = q.normalized();
  }

  SE3T inverse() const {
    const Quat qi = quaternion().conjugate();
    return SE3T(qi, -(qi * translation()));
  }
  SE3T operator*(const SE3T& o) const {
    return SE3T(quaternion() * o.quaternion(), translation() + quaternion() * o.translation());
  }
  Vec3 operator*(const Vec3& p) const { return quaternion() * p + translation(); }

  /// exp: R^6 (rho, omega) -> SE(3).
  static SE3T exp(const Vec6& xi) {
    const Vec3 rho = xi.template head<3>(), omega = xi.template tail<3>();
    const Quat q = so3_exp<S>(omega);
    return SE3T(q, left_jacobian(omega) * rho);
  }
  /// log: SE(3) -> R^6 (rho, omega), |omega| <= pi.
  Vec6 log() const {
    const Vec3 omega = so3_log<S>(quaternion());
    Vec6 xi;
    xi.template head<3>() = left_jacobian_inv(omega) * translation();
    xi.template tail<3>() = omega;
    return xi;
  }

  /// Adjoint: exp(Ad * xi) = T exp(xi) T^-1.
  Eigen::Matrix<S, 6, 6> adjoint() const {
    Eigen::Matrix<S, 6, 6> A = Eigen::Matrix<S, 6, 6>::Zero();
    const Mat3 R = rotation();
    A.template topLeftCorner<3, 3>() = R;
    A.template topRightCorner<3, 3>() = hat<S>(Vec3(translation())) * R;
    A.template bottomRightCorner<3, 3>() = R;
    return A;
  }

  template <class T>
  SE3T<T> cast() const {
    SE3T<T> o;
    for (int i = 0; i < 7; ++i) o.data()[i] = T(d_[i]);
    return o;
  }

 private:
  void set(const Quat& q, const Vec3& t) {
    Eigen::Map<Quat> mq(d_);
    Eigen::Map<Vec3> mt(d_ + 4);
    mq = q;
    mt = t;
  }
  // Generic-scalar left Jacobian (series near zero so Jets stay finite).
  static Mat3 left_jacobian(const Vec3& w) {
    using std::cos;
    using std::sin;
    using std::sqrt;
    const S t2 = w.squaredNorm();
    const Mat3 W = hat<S>(w);
    if (t2 < S(1e-10)) return Mat3::Identity() + S(0.5) * W + W * W / S(6);
    const S t = sqrt(t2);
    return Mat3::Identity() + (S(1) - cos(t)) / t2 * W + (t - sin(t)) / (t2 * t) * W * W;
  }
  static Mat3 left_jacobian_inv(const Vec3& w) {
    using std::sqrt;
    using std::tan;
    const S t2 = w.squaredNorm();
    const Mat3 W = hat<S>(w);
    if (t2 < S(1e-10)) return Mat3::Identity() - S(0.5) * W + W * W / S(12);
    const S t = sqrt(t2);
    // cot(t/2) form: finite up to and including t = pi.
    return Mat3::Identity() - S(0.5) * W + (S(1) / t2 - S(1) / (S(2) * t * tan(t / S(2)))) * W * W;
  }

  S d_[7];
};

using SE3 = SE3T<double>;

/// T turned by the smallest rotation that makes the world's z, seen from the
/// camera, up_cam (unit); heading (as near as that allows) and translation kept.
inline SE3 with_camera_up(const SE3& T, const Eigen::Vector3d& up_cam) {
  const Eigen::Vector3d u = T.rotation().transpose() * Eigen::Vector3d::UnitZ();
  const Eigen::Matrix3d Qt = Eigen::Quaterniond::FromTwoVectors(u, up_cam).toRotationMatrix();
  return SE3(Eigen::Matrix3d(T.rotation() * Qt.transpose()), Eigen::Vector3d(T.translation()));
}

}  // namespace popslam
