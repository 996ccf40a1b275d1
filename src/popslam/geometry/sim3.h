#pragma once
// Similarity transform Sim(3), templated on the scalar (double or ceres::Jet).
// Used for monocular scale drift (loop closure, map alignment).
//
// Conventions (mirroring geometry/se3.h):
//  - Action p' = s R p + t with scale s > 0; S_a_b maps frame b to frame a.
//  - Memory: 8 contiguous scalars [qx qy qz qw tx ty tz s].
//  - Tangent xi = (rho, omega, sigma) in R^7: translation part, rotation
//    vector, log-scale. exp(xi) = [e^sigma exp(omega), W(omega, sigma) rho; 0 1]
//    with W = int_0^1 e^(sigma tau) exp(tau [omega]x) dtau (W = J_l(omega)
//    when sigma = 0, so Sim3 restricted to s = 1 is exactly SE3).
//  - Perturbations are applied on the right: S (+) xi = S * exp(xi).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

#include "popslam/geometry/se3.h"
#include "popslam/geometry/so3.h"

namespace popslam {

template <class S>
class Sim3T {
 public:
  using Vec3 = Eigen::Matrix<S, 3, 1>;
  using Vec7 = Eigen::Matrix<S, 7, 1>;
  using Mat3 = Eigen::Matrix<S, 3, 3>;
  using Mat4 = Eigen::Matrix<S, 4, 4>;
  using Mat7 = Eigen::Matrix<S, 7, 7>;
  using Quat = Eigen::Quaternion<S>;

  Sim3T() { set(Quat::Identity(), Vec3::Zero(), S(1)); }
  /// Rotation q (normalised here), translation t, scale s (> 0, not checked so Jets pass).
  Sim3T(const Quat& q, const Vec3& t, S s) { set(q.normalized(), t, s); }
  Sim3T(const Mat3& R, const Vec3& t, S s) { set(Quat(R).normalized(), t, s); }
  /// From a rigid transform and a scale: p' = s R p + t with (R, t) of T.
  explicit Sim3T(const SE3T<S>& T, S s = S(1)) { set(Quat(T.quaternion()), Vec3(T.translation()), s); }
  /// From [sR t; 0 1]; s is the RMS column norm of sR (exact for a true similarity).
  explicit Sim3T(const Mat4& M) {
    using std::sqrt;
    const Mat3 A = M.template topLeftCorner<3, 3>();
    const S s = sqrt(A.squaredNorm() / S(3));
    set(Quat(Mat3(A / s)).normalized(), M.template topRightCorner<3, 1>(), s);
  }
  /// View of a raw parameter block [qx qy qz qw tx ty tz s].
  static Sim3T from_data(const S* d) {
    Sim3T out;
    for (int i = 0; i < 8; ++i) out.d_[i] = d[i];
    return out;
  }
  static Sim3T identity() { return Sim3T(); }

  Eigen::Map<const Quat> quaternion() const { return Eigen::Map<const Quat>(d_); }
  Eigen::Map<const Vec3> translation() const { return Eigen::Map<const Vec3>(d_ + 4); }
  Eigen::Map<Vec3> translation() { return Eigen::Map<Vec3>(d_ + 4); }
  S scale() const { return d_[7]; }
  void set_scale(S s) { d_[7] = s; }
  void set_quaternion(const Quat& q) {
    Eigen::Map<Quat> m(d_);
    m = q.normalized();
  }
  Mat3 rotation() const { return quaternion().toRotationMatrix(); }
  /// The rigid part (R, t), scale dropped.
  SE3T<S> se3() const { return SE3T<S>(Quat(quaternion()), Vec3(translation())); }
  /// [sR t; 0 1].
  Mat4 matrix() const {
    Mat4 m = Mat4::Identity();
    m.template topLeftCorner<3, 3>() = scale() * rotation();
    m.template topRightCorner<3, 1>() = translation();
    return m;
  }
  Eigen::Matrix<S, 3, 4> matrix3x4() const { return matrix().template topRows<3>(); }

  const S* data() const { return d_; }
  S* data() { return d_; }

  Sim3T inverse() const {
    const Quat qi = quaternion().conjugate();
    const S si = S(1) / scale();
    return Sim3T(qi, Vec3(-si * (qi * translation())), si);
  }
  Sim3T operator*(const Sim3T& o) const {
    return Sim3T(Quat(quaternion() * o.quaternion()),
                 Vec3(scale() * (quaternion() * o.translation()) + translation()), scale() * o.scale());
  }
  Vec3 operator*(const Vec3& p) const { return scale() * (quaternion() * p) + translation(); }

  /// exp: R^7 (rho, omega, sigma) -> Sim(3).
  static Sim3T exp(const Vec7& xi) {
    using std::exp;
    const Vec3 rho = xi.template head<3>(), omega = xi.template segment<3>(3);
    const S sigma = xi(6);
    return Sim3T(so3_exp<S>(omega), Vec3(translation_jacobian(omega, sigma) * rho), exp(sigma));
  }
  /// log: Sim(3) -> R^7 (rho, omega, sigma), |omega| <= pi.
  Vec7 log() const {
    using std::log;
    const Vec3 omega = so3_log<S>(Quat(quaternion()));
    const S sigma = log(scale());
    Vec7 xi;
    // W is invertible for |omega| <= pi: its eigenvalues (e^z - 1)/z, z in
    // {sigma, sigma +- i|omega|}, vanish only at z = 2 pi i k, k != 0.
    xi.template head<3>() = inverse3(translation_jacobian(omega, sigma)) * translation();
    xi.template segment<3>(3) = omega;
    xi(6) = sigma;
    return xi;
  }

  /// Adjoint: exp(Ad * xi) = S exp(xi) S^-1, Ad = [sR, [t]x R, -t; 0, R, 0; 0, 0, 1].
  Mat7 adjoint() const {
    Mat7 A = Mat7::Zero();
    const Mat3 R = rotation();
    const Vec3 t = translation();
    A.template block<3, 3>(0, 0) = scale() * R;
    A.template block<3, 3>(0, 3) = hat<S>(t) * R;
    A.template block<3, 1>(0, 6) = -t;
    A.template block<3, 3>(3, 3) = R;
    A(6, 6) = S(1);
    return A;
  }

  /// W(omega, sigma) = int_0^1 e^(sigma tau) exp(tau [omega]x) dtau
  ///                 = C0 I + C1 [omega]x + C2 [omega]x^2.
  /// With z = sigma + i|omega| and phi(z) = (e^z - 1)/z: C0 = phi(sigma),
  /// C1 = Im phi(z)/|omega|, C2 = (phi(sigma) - Re phi(z))/|omega|^2. Power
  /// series for |z| < 1 (no cancellation), closed forms rearranged to stay
  /// finite as |omega| -> 0 or sigma -> 0 otherwise; never sqrt(0) (Jets).
  static Mat3 translation_jacobian(const Vec3& omega, S sigma) {
    using std::abs;
    using std::cos;
    using std::exp;
    using std::sin;
    using std::sqrt;
    const S th2 = omega.squaredNorm();
    S c0, c1, c2;
    if (sigma * sigma + th2 < S(1)) {
      // z^k = P_k + i |omega| Q_k, R_k = (sigma^k - P_k)/|omega|^2; terms fall
      // like |z|^k/(k+1)!, so 20 terms reach double precision.
      S P(1), Q(0), R(0), sk(1);
      c0 = S(0), c1 = S(0), c2 = S(0);
      double inv_fact = 1.0;  // 1/(k+1)!
      for (int k = 0; k < 20; ++k) {
        c0 += sk * inv_fact;
        c1 += Q * inv_fact;
        c2 += R * inv_fact;
        const S Pn = sigma * P - th2 * Q, Qn = P + sigma * Q, Rn = sigma * R + Q;
        P = Pn, Q = Qn, R = Rn, sk *= sigma;
        inv_fact /= double(k + 2);
      }
    } else {
      const S a = exp(sigma);
      if (abs(sigma) < S(1)) {
        c0 = S(0);
        S sk(1);
        double inv_fact = 1.0;
        for (int k = 0; k < 20; ++k) {
          c0 += sk * inv_fact;
          sk *= sigma;
          inv_fact /= double(k + 2);
        }
      } else {
        c0 = (a - S(1)) / sigma;
      }
      S sinc, versc, cos_th;  // sin(t)/t, (1 - cos t)/t^2, cos t
      if (th2 < S(1e-8)) {
        sinc = S(1) - th2 / S(6) + th2 * th2 / S(120);
        versc = S(0.5) - th2 / S(24) + th2 * th2 / S(720);
        cos_th = S(1) - th2 * versc;
      } else {
        const S th = sqrt(th2);
        sinc = sin(th) / th;
        const S sh = sin(th / S(2)) / th;
        versc = S(2) * sh * sh;
        cos_th = cos(th);
      }
      const S den = sigma * sigma + th2;  // >= 1 here
      c1 = (a * sigma * sinc + S(1) - a * cos_th) / den;
      c2 = (a * sigma * versc + c0 - a * sinc) / den;
    }
    const Mat3 W = hat<S>(omega);
    return c0 * Mat3::Identity() + c1 * W + c2 * (W * W);
  }

  template <class T>
  Sim3T<T> cast() const {
    Sim3T<T> o;
    for (int i = 0; i < 8; ++i) o.data()[i] = T(d_[i]);
    return o;
  }

 private:
  void set(const Quat& q, const Vec3& t, S s) {
    Eigen::Map<Quat> mq(d_);
    Eigen::Map<Vec3> mt(d_ + 4);
    mq = q;
    mt = t;
    d_[7] = s;
  }
  // Cofactor inverse (no Eigen/LU include; Jet-friendly).
  static Mat3 inverse3(const Mat3& m) {
    const Vec3 a = m.col(0), b = m.col(1), c = m.col(2);
    const Vec3 r0 = b.cross(c), r1 = c.cross(a), r2 = a.cross(b);
    const S det = a.dot(r0);
    Mat3 inv;
    inv.row(0) = r0.transpose() / det;
    inv.row(1) = r1.transpose() / det;
    inv.row(2) = r2.transpose() / det;
    return inv;
  }

  S d_[8];
};

using Sim3 = Sim3T<double>;

}  // namespace popslam
