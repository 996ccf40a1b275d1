#include "popslam/popup/vanishing_points.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>

#include "popslam/core/error.h"
#include "popslam/geometry/so3.h"

namespace popslam {

void VanishingPointOptions::check() const {
  // 100000 2-segment hypotheses reach 99 % confidence down to 0.7 % inliers ((1 - 0.007^2)^1e5 < 0.01).
  if (iterations < 1 || iterations > 100000) throw Error("vanishing point option 'iterations' must be in [1, 100000]");
  if (!(inlier_deg > 0 && inlier_deg < 45)) throw Error("vanishing point option 'inlier_deg' must be in (0, 45)");
  if (!(min_length >= 0)) throw Error("vanishing point option 'min_length' must be >= 0");
  if (!(max_tilt_deg > 0 && max_tilt_deg <= 90)) throw Error("vanishing point option 'max_tilt_deg' must be in (0, 90]");
  // Gauss-Newton on a 3-parameter rotation converges in a few steps.
  if (refine_iterations < 0 || refine_iterations > 1000)
    throw Error("vanishing point option 'refine_iterations' must be in [0, 1000]");
}

namespace {

struct Seg {
  Eigen::Vector3d l;  // unit interpretation-plane normal (camera frame)
  Eigen::Vector2d m;  // midpoint [px]
  Eigen::Vector2d t;  // unit image direction
  double w;           // length [px]
};

// sin of the angle between segment s and the line from its midpoint to the
// vanishing point K d (works for VPs at infinity); 1 when undefined.
double vp_sin(const Seg& s, const Eigen::Vector3d& vp) {
  const Eigen::Vector2d dir(vp.x() - s.m.x() * vp.z(), vp.y() - s.m.y() * vp.z());
  const double n = dir.norm();
  if (n < 1e-12) return 1.0;
  return std::abs(s.t.x() * dir.y() - s.t.y() * dir.x()) / n;
}

// Best axis of s under frame M (columns = directions) and its sin error.
std::pair<int, double> best_axis(const Seg& s, const std::array<Eigen::Vector3d, 3>& vps) {
  int a = -1;
  double best = 2;
  for (int k = 0; k < 3; ++k) {
    const double e = vp_sin(s, vps[k]);
    if (e < best) best = e, a = k;
  }
  return {a, best};
}

std::array<Eigen::Vector3d, 3> vps_of(const Eigen::Matrix3d& K, const Eigen::Matrix3d& M) {
  return {K * M.col(0), K * M.col(1), K * M.col(2)};
}

double angle_of(const Eigen::Matrix3d& R) {
  return std::acos(std::clamp((R.trace() - 1.0) / 2.0, -1.0, 1.0));
}

}  // namespace

VanishingPointResult estimate_manhattan_rotation(const Camera& cam, const LineSegments& segments,
                                                 const VanishingPointOptions& opt,
                                                 const std::optional<Eigen::Vector3d>& up_hint_cam) {
  opt.check();
  if (up_hint_cam && !(up_hint_cam->allFinite() && up_hint_cam->norm() > 0))
    throw Error("estimate_manhattan_rotation: the up hint must be a finite non-zero vector");
  VanishingPointResult res;
  res.assignment.assign(segments.size(), -1);
  const Eigen::Matrix3d K = cam.K();
  const Eigen::Matrix3d Kt = K.transpose();
  std::vector<Seg> segs;
  std::vector<int> seg_index;
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const auto& s = segments[i];
    if (!s.p0.allFinite() || !s.p1.allFinite() || !(s.length() >= std::max(opt.min_length, 1e-6))) continue;
    const Eigen::Vector3d l = Kt * Eigen::Vector3d(s.p0.x(), s.p0.y(), 1).cross(Eigen::Vector3d(s.p1.x(), s.p1.y(), 1));
    if (!(l.norm() > 0)) continue;
    segs.push_back({l.normalized(), 0.5 * (s.p0 + s.p1), (s.p1 - s.p0).normalized(), s.length()});
    seg_index.push_back(static_cast<int>(i));
  }
  if (segs.size() < 3) {
    res.message = "fewer than 3 usable line segments";
    return res;
  }
  const double sin_thr = std::sin(opt.inlier_deg * M_PI / 180.0);
  const double cos_tilt = std::cos(opt.max_tilt_deg * M_PI / 180.0);
  const Eigen::Vector3d cam_up = up_hint_cam ? Eigen::Vector3d(up_hint_cam->normalized()) : Eigen::Vector3d(0, -1, 0);
  auto score_of = [&](const Eigen::Matrix3d& M) {
    const auto vps = vps_of(K, M);
    double sc = 0;
    for (const auto& s : segs) {
      const double e = best_axis(s, vps).second;
      if (e < sin_thr) sc += s.w * (1.0 - (e * e) / (sin_thr * sin_thr));
    }
    return sc;
  };
  auto vertical_ok = [&](const Eigen::Matrix3d& M) {
    for (int k = 0; k < 3; ++k)
      if (std::abs(M.col(k).dot(cam_up)) >= cos_tilt) return true;
    return false;
  };

  std::mt19937 rng(static_cast<std::uint32_t>(opt.seed));
  std::uniform_int_distribution<int> pick(0, static_cast<int>(segs.size()) - 1);
  double best_score = -1;
  Eigen::Matrix3d best = Eigen::Matrix3d::Identity();
  for (int it = 0; it < opt.iterations; ++it) {
    const int i = pick(rng), j = pick(rng), k = pick(rng);
    if (i == j || j == k || i == k) continue;
    Eigen::Vector3d d1 = segs[i].l.cross(segs[j].l);
    if (d1.norm() < 1e-9) continue;
    d1.normalize();
    Eigen::Vector3d d2 = segs[k].l.cross(d1);
    if (d2.norm() < 1e-9) continue;
    d2.normalize();
    Eigen::Matrix3d M;
    M << d1, d2, d1.cross(d2);
    if (!vertical_ok(M)) continue;
    const double sc = score_of(M);
    if (sc > best_score) best_score = sc, best = M;
  }
  if (best_score <= 0) {
    res.message = up_hint_cam ? "no Manhattan frame with a vertical within max_tilt_deg of the expected up"
                              : "no Manhattan frame with a vertical within max_tilt_deg of the image vertical";
    return res;
  }

  // Gauss-Newton on sum w (l . M e_a)^2 with right perturbations M exp(w).
  Eigen::Matrix3d M = best;
  for (int it = 0; it < opt.refine_iterations; ++it) {
    const auto vps = vps_of(K, M);
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    for (const auto& s : segs) {
      const auto [a, e] = best_axis(s, vps);
      if (e >= sin_thr) continue;
      const Eigen::Vector3d ea = Eigen::Vector3d::Unit(a);
      const double r = s.l.dot(M.col(a));
      const Eigen::RowVector3d J = -s.l.transpose() * M * hat<double>(ea);
      H += s.w * J.transpose() * J;
      g += s.w * J.transpose() * r;
    }
    // A rank-deficient H (one direction without lines) keeps that part fixed.
    H += 1e-9 * H.trace() * Eigen::Matrix3d::Identity() + 1e-12 * Eigen::Matrix3d::Identity();
    const Eigen::Vector3d w = -H.ldlt().solve(g);
    if (!w.allFinite()) break;
    M = M * Eigen::AngleAxisd(w.norm(), w.norm() > 0 ? Eigen::Vector3d(w.normalized()) : Eigen::Vector3d::UnitX())
                .toRotationMatrix();
    if (w.norm() < 1e-10) break;
  }

  // Axes: vertical = nearest camera -y (or the hint), oriented up; x = the horizontal
  // direction nearest camera x, oriented right; y = z x x.
  int av = 0;
  for (int k = 1; k < 3; ++k)
    if (std::abs(M.col(k).dot(cam_up)) > std::abs(M.col(av).dot(cam_up))) av = k;
  Eigen::Vector3d dz = M.col(av);
  if (dz.dot(cam_up) < 0) dz = -dz;
  int ax = -1;
  for (int k = 0; k < 3; ++k) {
    if (k == av) continue;
    if (ax < 0 || std::abs(M.col(k).x()) > std::abs(M.col(ax).x())) ax = k;
  }
  Eigen::Vector3d dx = M.col(ax);
  if (dx.x() < 0) dx = -dx;
  dx = (dx - dx.dot(dz) * dz).normalized();
  const Eigen::Vector3d dy = dz.cross(dx);
  Eigen::Matrix3d Mc;
  Mc << dx, dy, dz;
  res.R_world_cam = Mc.transpose();
  res.vp_homogeneous = vps_of(K, Mc);
  for (std::size_t s = 0; s < segs.size(); ++s) {
    const auto [a, e] = best_axis(segs[s], res.vp_homogeneous);
    if (e >= sin_thr) continue;
    res.assignment[seg_index[s]] = a;
    ++res.inliers;
    res.inlier_length += segs[s].w;
  }
  res.ok = true;
  return res;
}

SE3 pose_from_vanishing_points(const VanishingPointResult& vp, double height) {
  return SE3(Eigen::Matrix3d(vp.R_world_cam), Eigen::Vector3d(0, 0, height));
}

double gravity_angle_error(const Eigen::Matrix3d& Ra, const Eigen::Matrix3d& Rb) {
  const Eigen::Vector3d ua = Ra.transpose() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d ub = Rb.transpose() * Eigen::Vector3d::UnitZ();
  return angle_between_directions(ua, ub);
}

double manhattan_rotation_error(const Eigen::Matrix3d& R_est, const Eigen::Matrix3d& R_true) {
  double best = M_PI;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Matrix3d Rz = Eigen::AngleAxisd(k * M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    best = std::min(best, angle_of(R_est.transpose() * Rz * R_true));
  }
  return best;
}

std::vector<double> manhattan_rotation_errors_fitted_yaw(const std::vector<Eigen::Matrix3d>& R_mc,
                                                         const std::vector<Eigen::Matrix3d>& R_wc) {
  if (R_mc.size() != R_wc.size()) throw Error("manhattan_rotation_errors_fitted_yaw: as many estimates as true rotations needed");
  std::vector<double> out;
  if (R_mc.empty()) return out;
  // Each frame's sample R_wc R_mc^T of the world-from-Manhattan rotation is
  // nearly a yaw (both frames z-up); 4 psi folds the 90 deg symmetry.
  double c = 0, s = 0;
  for (std::size_t i = 0; i < R_mc.size(); ++i) {
    const Eigen::Matrix3d S = R_wc[i] * R_mc[i].transpose();
    const double psi = std::atan2(S(1, 0), S(0, 0));
    c += std::cos(4 * psi);
    s += std::sin(4 * psi);
  }
  const double psi0 = std::atan2(s, c) / 4;
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(psi0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (std::size_t i = 0; i < R_mc.size(); ++i) out.push_back(manhattan_rotation_error(Rz * R_mc[i], R_wc[i]));
  return out;
}

}  // namespace popslam
