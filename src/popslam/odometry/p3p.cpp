#include "popslam/odometry/p3p.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

namespace popslam {

namespace {

// Real roots of c3 x^3 + c2 x^2 + c1 x + c0, each polished by Newton steps.
int cubic_roots(double c3, double c2, double c1, double c0, double* roots) {
  const double scale = std::max({std::abs(c3), std::abs(c2), std::abs(c1), std::abs(c0)});
  if (!(scale > 0) || !std::isfinite(scale)) return 0;
  int n = 0;
  if (std::abs(c3) < 1e-12 * scale) {  // a quadratic
    if (std::abs(c2) < 1e-12 * scale) {
      if (std::abs(c1) < 1e-12 * scale) return 0;
      roots[n++] = -c0 / c1;
    } else {
      const double disc = c1 * c1 - 4 * c2 * c0;
      if (disc < 0) return 0;
      const double q = -0.5 * (c1 + std::copysign(std::sqrt(disc), c1));
      roots[n++] = q / c2;
      if (q != 0) roots[n++] = c0 / q;
    }
  } else {
    // Depressed cubic x = z - a/3: z^3 + p z + q = 0.
    const double a = c2 / c3, b = c1 / c3, c = c0 / c3;
    const double p = b - a * a / 3, q = 2 * a * a * a / 27 - a * b / 3 + c;
    const double disc = q * q / 4 + p * p * p / 27;
    if (disc > 0) {
      const double s = std::sqrt(disc);
      roots[n++] = std::cbrt(-q / 2 + s) + std::cbrt(-q / 2 - s) - a / 3;
    } else {
      // Three real roots (trigonometric form); p <= 0 here.
      const double r = std::sqrt(std::max(-p / 3, 0.0));
      const double arg = r > 0 ? std::clamp(-q / (2 * r * r * r), -1.0, 1.0) : 0.0;
      const double phi = std::acos(arg);
      for (int k = 0; k < 3; ++k) roots[n++] = 2 * r * std::cos((phi - 2 * M_PI * k) / 3) - a / 3;
    }
  }
  for (int i = 0; i < n; ++i)
    for (int it = 0; it < 3; ++it) {
      const double x = roots[i];
      const double f = ((c3 * x + c2) * x + c1) * x + c0, df = (3 * c3 * x + 2 * c2) * x + c1;
      if (df == 0) break;
      roots[i] = x - f / df;
    }
  return n;
}

Eigen::Matrix3d adjugate(const Eigen::Matrix3d& A) {
  Eigen::Matrix3d C;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const int i1 = (i + 1) % 3, i2 = (i + 2) % 3, j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      C(j, i) = A(i1, j1) * A(i2, j2) - A(i1, j2) * A(i2, j1);  // cofactor (i, j), transposed
    }
  return C;
}

}  // namespace

int solve_p3p(const std::array<Eigen::Vector3d, 3>& X, const std::array<Eigen::Vector3d, 3>& y_in,
              std::array<P3pSolution, 4>& out) {
  std::array<Eigen::Vector3d, 3> y;
  for (int i = 0; i < 3; ++i) {
    const double n = y_in[static_cast<std::size_t>(i)].norm();
    if (!(n > 0) || !std::isfinite(n)) return 0;
    y[static_cast<std::size_t>(i)] = y_in[static_cast<std::size_t>(i)] / n;
  }
  const Eigen::Vector3d &X1 = X[0], &X2 = X[1], &X3 = X[2];
  const double d12 = (X1 - X2).squaredNorm(), d13 = (X1 - X3).squaredNorm(), d23 = (X2 - X3).squaredNorm();
  const double dmax = std::max({d12, d13, d23});
  if (!(dmax > 0) || !std::isfinite(dmax)) return 0;
  if ((X2 - X1).cross(X3 - X1).norm() < 1e-10 * dmax) return 0;  // collinear
  const double c12 = y[0].dot(y[1]), c13 = y[0].dot(y[2]), c23 = y[1].dot(y[2]);
  if (std::max({c12, c13, c23}) > 1 - 1e-12) return 0;  // parallel rays

  // lambda^T M_ij lambda = d_ij: the three distance equations.
  Eigen::Matrix3d M12, M13, M23;
  M12 << 1, -c12, 0, -c12, 1, 0, 0, 0, 0;
  M13 << 1, 0, -c13, 0, 0, 0, -c13, 0, 1;
  M23 << 0, 0, 0, 0, 1, -c23, 0, -c23, 1;
  // Homogeneous members of the pencil (every solution has lambda^T D lambda = 0).
  const Eigen::Matrix3d D1 = M12 * d23 - M23 * d12, D2 = M13 * d23 - M23 * d13;
  // det(D1 + g D2) = det D1 + g tr(adj(D1) D2) + g^2 tr(D1 adj(D2)) + g^3 det D2.
  double g_roots[3];
  const int ng = cubic_roots(D2.determinant(), (D1 * adjugate(D2)).trace(), (adjugate(D1) * D2).trace(),
                             D1.determinant(), g_roots);
  // The degenerate member that is a real pair of planes (one eigenvalue of
  // each sign besides the null one); the roots give the same solutions, the
  // largest |g| is taken first for the conditioning of D1 below.
  std::sort(g_roots, g_roots + ng, [](double a, double b) { return std::abs(a) > std::abs(b); });
  Eigen::Vector3d planes[2];
  int n_planes = 0;
  double gamma = 0;
  for (int r = 0; r < ng && n_planes == 0; ++r) {
    const Eigen::Matrix3d D0 = D1 + g_roots[r] * D2;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(D0);
    const Eigen::Vector3d ev = es.eigenvalues();  // ascending
    const double big = std::max(std::abs(ev(0)), std::abs(ev(2)));
    if (!(big > 0)) continue;
    if (ev(0) < 0 && ev(2) > 0) {
      // The null eigenvalue is the one of smallest magnitude.
      int z = 0;
      for (int k = 1; k < 3; ++k)
        if (std::abs(ev(k)) < std::abs(ev(z))) z = k;
      if (z == 1) {
        const Eigen::Vector3d a = std::sqrt(ev(2)) * es.eigenvectors().col(2);
        const Eigen::Vector3d b = std::sqrt(-ev(0)) * es.eigenvectors().col(0);
        planes[0] = a + b;
        planes[1] = a - b;
        n_planes = 2;
        gamma = g_roots[r];
      }
    }
  }
  if (n_planes == 0) return 0;
  // A second pencil member to intersect the planes with: not D0's near copy.
  const Eigen::Matrix3d E = std::abs(gamma) >= 1 ? D1 : D2;

  int n = 0;
  for (int pl = 0; pl < n_planes; ++pl) {
    const Eigen::Vector3d& p = planes[pl];
    int k = 0;
    for (int c = 1; c < 3; ++c)
      if (std::abs(p(c)) > std::abs(p(k))) k = c;
    if (!(std::abs(p(k)) > 0)) continue;
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    // lambda = lambda_j (a tau + b), tau = lambda_i / lambda_j, on the plane.
    Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
    a(i) = 1;
    a(k) = -p(i) / p(k);
    b(j) = 1;
    b(k) = -p(j) / p(k);
    const double qa = a.dot(E * a), qb = 2 * a.dot(E * b), qc = b.dot(E * b);
    double taus[2];
    int nt = 0;
    const double qs = std::max({std::abs(qa), std::abs(qb), std::abs(qc)});
    if (!(qs > 0)) continue;
    if (std::abs(qa) < 1e-14 * qs) {
      if (std::abs(qb) > 1e-14 * qs) taus[nt++] = -qc / qb;
    } else {
      double disc = qb * qb - 4 * qa * qc;
      // A double root (two solutions merging) may come out slightly negative.
      if (disc < 0 && disc > -1e-10 * qb * qb) disc = 0;
      if (disc < 0) continue;
      const double q = -0.5 * (qb + std::copysign(std::sqrt(disc), qb));
      taus[nt++] = q / qa;
      if (q != 0) taus[nt++] = qc / q;
    }
    for (int ti = 0; ti < nt && n < 4; ++ti) {
      Eigen::Vector3d v = a * taus[ti] + b;
      // Scale from the longest side (the best conditioned equation).
      const Eigen::Matrix3d& M = d12 >= d13 && d12 >= d23 ? M12 : d13 >= d23 ? M13 : M23;
      const double dm = d12 >= d13 && d12 >= d23 ? d12 : d13 >= d23 ? d13 : d23;
      const double vmv = v.dot(M * v);
      if (!(vmv > 0)) continue;
      v *= std::sqrt(dm / vmv);
      if (v(0) < 0 && v(1) < 0 && v(2) < 0) v = -v;  // -lambda solves the equations too
      if (!(v(0) > 0 && v(1) > 0 && v(2) > 0)) continue;
      // Gauss-Newton on the three distance equations.
      for (int it = 0; it < 5; ++it) {
        const double l1 = v(0), l2 = v(1), l3 = v(2);
        const Eigen::Vector3d f(l1 * l1 + l2 * l2 - 2 * c12 * l1 * l2 - d12, l1 * l1 + l3 * l3 - 2 * c13 * l1 * l3 - d13,
                                l2 * l2 + l3 * l3 - 2 * c23 * l2 * l3 - d23);
        Eigen::Matrix3d J;
        J << 2 * l1 - 2 * c12 * l2, 2 * l2 - 2 * c12 * l1, 0, 2 * l1 - 2 * c13 * l3, 0, 2 * l3 - 2 * c13 * l1, 0,
            2 * l2 - 2 * c23 * l3, 2 * l3 - 2 * c23 * l2;
        if (J.determinant() == 0) break;  // NaN depths are caught by the residual test
        const Eigen::Vector3d dv = J.inverse() * f;
        v -= dv;
        if (dv.norm() < 1e-15 * v.norm()) break;
      }
      const double res = std::abs(v(0) * v(0) + v(1) * v(1) - 2 * c12 * v(0) * v(1) - d12) +
                         std::abs(v(0) * v(0) + v(2) * v(2) - 2 * c13 * v(0) * v(2) - d13) +
                         std::abs(v(1) * v(1) + v(2) * v(2) - 2 * c23 * v(1) * v(2) - d23);
      if (!(res < 1e-6 * dmax) || !(v.minCoeff() > 0)) continue;
      // Pose from the three camera-frame points P_i = lambda_i y_i.
      const Eigen::Vector3d P1 = v(0) * y[0], P2 = v(1) * y[1], P3 = v(2) * y[2];
      Eigen::Matrix3d MX, MP;
      MX.col(0) = X1 - X2;
      MX.col(1) = X1 - X3;
      MX.col(2) = MX.col(0).cross(MX.col(1));
      MP.col(0) = P1 - P2;
      MP.col(1) = P1 - P3;
      MP.col(2) = MP.col(0).cross(MP.col(1));
      Eigen::Matrix3d R = MP * MX.inverse();
      // A rotation up to the depths' rounding; else the nearest rotation.
      if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-9) {
        const Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
        R = svd.matrixU() * svd.matrixV().transpose();
      }
      if (R.determinant() < 0) continue;
      if (!R.allFinite()) continue;
      // Two planes can give the same solution (a double root): keep one.
      const Eigen::Vector3d t = P1 - R * X1;
      bool dup = false;
      for (int s = 0; s < n; ++s)
        dup = dup || ((out[static_cast<std::size_t>(s)].R - R).norm() < 1e-9 &&
                      (out[static_cast<std::size_t>(s)].t - t).norm() < 1e-9 * (1 + t.norm()));
      if (dup) continue;
      out[static_cast<std::size_t>(n)] = {R, t};
      ++n;
    }
  }
  return n;
}

}  // namespace popslam
