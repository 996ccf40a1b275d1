#pragma once
// Infinite plane in the minimal representation of Kaess (ICRA 2015), used by
// Pop-up SLAM Sec. IV-A.
//
// Conventions:
//  - Homogeneous pi = (a, b, c, d), points X on the plane satisfy
//    a x + b y + c z + d = 0, i.e. n . X + d = 0 with n = (a, b, c).
//  - Always stored normalised ||pi||_2 = 1, which makes pi a unit quaternion
//    q(pi) = d + a i + b j + c k. In Eigen coefficient order (x, y, z, w) that
//    is exactly (a, b, c, d), so coeffs() is the quaternion's memory and the
//    Ceres parameter block of a plane landmark (backend/manifolds.h).
//  - pi and -pi are the same plane (quaternion double cover); error() is
//    invariant to either sign.
//  - Retraction (left): pi (+) delta = q(delta) * q(pi), with the HALF-angle
//    exponential q(delta) = [cos(|delta|/2), sin(|delta|/2) delta/|delta|].
//    (Ceres's QuaternionManifold uses the full angle: do not mix them.)
//  - Error: e(a, b) = Log(q(a) * q(b)^-1) in R^3, with Log the inverse of the
//    half-angle exp: boxminus(boxplus(b, d), b) == d.
//  - Transforms (Pop-up SLAM eq. (1)): pi_cam = T_world_cam^T pi_world,
//    pi_world = T_world_cam^-T pi_cam.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

#include "popslam/geometry/se3.h"

namespace popslam {

/// Half-angle quaternion exponential q(delta) of Kaess 2015.
template <class S>
Eigen::Quaternion<S> plane_exp(const Eigen::Matrix<S, 3, 1>& delta) {
  // so3_exp is q = [cos(|w|/2), sin(|w|/2) w/|w|]: the half-angle map itself.
  return so3_exp<S>(delta);
}

/// Inverse of plane_exp on the representative with w >= 0 (q and -q give the
/// same plane), so |delta| <= pi.
template <class S>
Eigen::Matrix<S, 3, 1> plane_log(const Eigen::Quaternion<S>& q) {
  return so3_log<S>(q);
}

template <class S>
class PlaneT {
 public:
  using Vec3 = Eigen::Matrix<S, 3, 1>;
  using Vec4 = Eigen::Matrix<S, 4, 1>;
  using Quat = Eigen::Quaternion<S>;

  PlaneT() : c_(S(0), S(0), S(1), S(0)) {}
  /// From homogeneous coefficients (any non-zero scale).
  explicit PlaneT(const Vec4& coeffs) : c_(coeffs.normalized()) {}
  /// From a normal (any length) and offset d such that n.X + d = 0.
  PlaneT(const Vec3& n, S d) {
    const S len = n.norm();
    c_ << n / len, d / len;
    c_.normalize();
  }
  /// Plane through point p with normal n.
  static PlaneT from_point_normal(const Vec3& p, const Vec3& n) {
    const Vec3 u = n.normalized();
    return PlaneT(u, -u.dot(p));
  }

  const Vec4& coeffs() const { return c_; }
  S* data() { return c_.data(); }
  const S* data() const { return c_.data(); }

  /// Unit normal n / |n|.
  Vec3 normal() const { return c_.template head<3>().normalized(); }
  /// Offset d for the unit normal: normal().dot(X) + offset() == 0.
  S offset() const { return c_(3) / c_.template head<3>().norm(); }
  /// Signed distance of X to the plane (positive on the normal's side).
  S signed_distance(const Vec3& X) const { return normal().dot(X) + offset(); }

  Quat quaternion() const { return Quat(c_(3), c_(0), c_(1), c_(2)); }
  static PlaneT from_quaternion(const Quat& q) { return PlaneT(Vec4(q.x(), q.y(), q.z(), q.w())); }

  /// pi (+) delta = q(delta) * q(pi).
  PlaneT retract(const Vec3& delta) const { return from_quaternion(plane_exp<S>(delta) * quaternion()); }
  /// Log(q(this) * q(other)^-1): zero iff the planes coincide (either sign).
  Vec3 error(const PlaneT& other) const { return plane_log<S>(quaternion() * other.quaternion().conjugate()); }

  /// Given this plane in frame A and T_a_b (maps b -> a), the plane in frame b:
  /// pi_b = T_a_b^T pi_a. E.g. plane_cam = plane_world.transformed_to(T_world_cam).
  PlaneT transformed_to(const SE3T<S>& T_a_b) const {
    const Vec3 n = c_.template head<3>();
    Vec4 out;
    out.template head<3>() = T_a_b.rotation().transpose() * n;
    out(3) = n.dot(T_a_b.translation()) + c_(3);
    return PlaneT(out);
  }
  /// Inverse of transformed_to: given this plane in frame b and T_a_b, the
  /// plane in frame a: pi_a = T_a_b^-T pi_b.
  PlaneT transformed_from(const SE3T<S>& T_a_b) const { return transformed_to(T_a_b.inverse()); }

  /// The sign-flipped representative whose normal has a non-negative dot with dir.
  PlaneT oriented_towards(const Vec3& dir) const { return normal().dot(dir) < S(0) ? PlaneT(Vec4(-c_)) : *this; }

  template <class T>
  PlaneT<T> cast() const { return PlaneT<T>(c_.template cast<T>()); }

 private:
  Vec4 c_;
};

using Plane = PlaneT<double>;

}  // namespace popslam
