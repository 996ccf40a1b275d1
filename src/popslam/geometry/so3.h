#pragma once
// SO(3) helpers on Eigen quaternions, templated on the scalar so that Ceres
// Jets pass through. Quaternion coefficient order is Eigen's (x, y, z, w).
//
// Exp/Log are the full-angle maps R = exp([w]x); they are numerically safe
// near zero rotation (Taylor series) and near pi (Log picks the shortest
// rotation with |angle| <= pi).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace popslam {

/// The angle between two directions (any length, not zero) [rad], in
/// [0, pi]; atan2 keeps it accurate near 0 and pi, where acos is not.
inline double angle_between_directions(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

/// The angle of the rotation between A and B (of A^T B) [rad], in [0, pi].
inline double rotation_angle_between(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  return Eigen::AngleAxisd(Eigen::Matrix3d(A.transpose() * B)).angle();
}

template <class S>
Eigen::Matrix<S, 3, 3> hat(const Eigen::Matrix<S, 3, 1>& w) {
  Eigen::Matrix<S, 3, 3> m;
  m << S(0), -w.z(), w.y(), w.z(), S(0), -w.x(), -w.y(), w.x(), S(0);
  return m;
}

template <class S>
Eigen::Matrix<S, 3, 1> vee(const Eigen::Matrix<S, 3, 3>& m) {
  return Eigen::Matrix<S, 3, 1>(m(2, 1), m(0, 2), m(1, 0));
}

/// Unit quaternion exp(w) for rotation vector w (angle |w|).
template <class S>
Eigen::Quaternion<S> so3_exp(const Eigen::Matrix<S, 3, 1>& w) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const S theta2 = w.squaredNorm();
  S real, imag;  // q = (imag * w, real)
  if (theta2 < S(1e-16)) {
    // Taylor: cos(t/2) ~ 1 - t^2/8, sin(t/2)/t ~ 1/2 - t^2/48
    real = S(1) - theta2 / S(8);
    imag = S(0.5) - theta2 / S(48);
  } else {
    const S theta = sqrt(theta2);
    real = cos(theta / S(2));
    imag = sin(theta / S(2)) / theta;
  }
  return Eigen::Quaternion<S>(real, imag * w.x(), imag * w.y(), imag * w.z());
}

/// Rotation vector of a unit quaternion; the result has norm <= pi.
template <class S>
Eigen::Matrix<S, 3, 1> so3_log(const Eigen::Quaternion<S>& q_in) {
  using std::atan2;
  using std::sqrt;
  // q and -q are the same rotation: pick w >= 0 so the angle is <= pi.
  const Eigen::Quaternion<S> q = q_in.w() < S(0) ? Eigen::Quaternion<S>(-q_in.coeffs()) : q_in;
  const Eigen::Matrix<S, 3, 1> v = q.vec();
  const S n2 = v.squaredNorm();
  if (n2 < S(1e-16)) {
    // 2 atan(n/w)/n ~ 2/w (1 - n^2/(3 w^2))
    return (S(2) / q.w() - S(2) / S(3) * n2 / (q.w() * q.w() * q.w())) * v;
  }
  const S n = sqrt(n2);
  return (S(2) * atan2(n, q.w()) / n) * v;
}

/// Left Jacobian of SO(3): J_l(w) = sum_k [w]x^k / (k+1)!.
inline Eigen::Matrix3d so3_left_jacobian(const Eigen::Vector3d& w) {
  const double t2 = w.squaredNorm();
  const Eigen::Matrix3d W = hat(w);
  if (t2 < 1e-10) return Eigen::Matrix3d::Identity() + 0.5 * W + W * W / 6.0;
  const double t = std::sqrt(t2);
  return Eigen::Matrix3d::Identity() + (1 - std::cos(t)) / t2 * W + (t - std::sin(t)) / (t2 * t) * W * W;
}

/// Inverse of the left Jacobian.
inline Eigen::Matrix3d so3_left_jacobian_inv(const Eigen::Vector3d& w) {
  const double t2 = w.squaredNorm();
  const Eigen::Matrix3d W = hat(w);
  if (t2 < 1e-10) return Eigen::Matrix3d::Identity() - 0.5 * W + W * W / 12.0;
  const double t = std::sqrt(t2);
  return Eigen::Matrix3d::Identity() - 0.5 * W +
         (1.0 / t2 - 1.0 / (2 * t * std::tan(t / 2))) * W * W;  // cot(t/2) form stays finite at pi
}

}  // namespace popslam
