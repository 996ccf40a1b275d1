#include "popslam/core/option_checks.h"
#include "popslam/odometry/photometric_alignment.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "popslam/core/error.h"

namespace popslam {

void PhotometricAlignmentOptions::check() const {
  if (levels < 1 || levels > 8) throw Error("photometric.levels must be in [1, 8]");
  if (finest_level < 0 || finest_level >= levels) throw Error("photometric.finest_level must be in [0, levels)");
  // Levenberg-Marquardt converges in tens of steps; 1000 per level bounds a frame's time.
  if (iterations < 1 || iterations > 1000) throw Error("photometric.iterations must be in [1, 1000]");
  if (!(min_cost_decrease >= 0 && min_cost_decrease < 1)) throw Error("photometric.min_cost_decrease must be in [0, 1)");
  require_each("photometric", {{"min_gradient", min_gradient}, {"gain_prior", gain_prior}},
               [](double x) { return x >= 0; }, ">= 0");  // a negative prior weight rewards gain changes
  require_each("photometric", {{"huber", huber}, {"max_depth", max_depth}}, [](double x) { return x > 0; }, "> 0");
  // 1000000: more than the pixels of a 640x480 image (307200), so "all of them" fits.
  if (max_points < 10 || max_points > 1000000) throw Error("photometric.max_points must be in [10, 1000000]");
  if (!(image_sigma > 0)) throw Error("photometric.image_sigma must be > 0");
  if (!(min_inlier_fraction >= 0 && min_inlier_fraction <= 1))
    throw Error("photometric: min_inlier_fraction must be in [0, 1]");
  if (!(max_rms > 0)) throw Error("photometric: max_rms must be > 0");
}

namespace {

using Level = PhotometricAligner::Level;

// Intensity and gradients at a sub-pixel position of a CV_32FC4 (I, gx, gy,
// 0) image: one set of bilinear weights for the three.
struct Sample {
  double i, gx, gy;
};
Sample bilinear3(const cv::Mat& m, double x, double y) {
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const double ax = x - x0, ay = y - y0;
  const float* a = m.ptr<float>(y0) + 4 * x0;
  const float* c = m.ptr<float>(y0 + 1) + 4 * x0;
  const double w00 = (1 - ax) * (1 - ay), w01 = ax * (1 - ay), w10 = (1 - ax) * ay, w11 = ax * ay;
  const auto at = [&](int k) { return w00 * a[k] + w01 * a[4 + k] + w10 * c[k] + w11 * c[4 + k]; };
  return {at(0), at(1), at(2)};
}

// Depth (and sigma) of the coarser level: per 2x2 block the nearest valid
// depth (a plane boundary keeps the front surface).
void down_depth(const Level& up, Level& lo, bool with_sigma) {
  const cv::Mat& d = up.depth;
  lo.depth.create(d.rows / 2, d.cols / 2, CV_32F);
  if (with_sigma) lo.sigma.create(lo.depth.size(), CV_32F);
  for (int v = 0; v < lo.depth.rows; ++v) {
    const float* r[2] = {d.ptr<float>(2 * v), d.ptr<float>(2 * v + 1)};
    float* o = lo.depth.ptr<float>(v);
    for (int u = 0; u < lo.depth.cols; ++u) {
      float best = 0;
      int bi = -1;
      for (int j = 0; j < 4; ++j) {
        const float z = r[j / 2][2 * u + j % 2];
        if (std::isfinite(z) && z > 0 && (best == 0 || z < best)) best = z, bi = j;
      }
      o[u] = best;
      if (with_sigma) lo.sigma.at<float>(v, u) = bi < 0 ? 0.0f : up.sigma.at<float>(2 * v + bi / 2, 2 * u + bi % 2);
    }
  }
}

using Point = PhotometricAligner::RefPoint;

struct Eval {
  double cost = 0;
  int projected = 0, inliers = 0;
  double inlier_ss = 0;
  Eigen::Matrix<double, 8, 8> H = Eigen::Matrix<double, 8, 8>::Zero();
  Eigen::Matrix<double, 8, 1> g = Eigen::Matrix<double, 8, 1>::Zero();
};

double huber_cost(double r, double k) {
  const double a = std::abs(r);
  return a <= k ? 0.5 * r * r : k * (a - 0.5 * k);
}

// Residuals r = I_cur(pi(T P)) - (exp(a) I_ref + b) over the points; with
// jac, the Gauss-Newton system in (xi [rho, omega] left perturbation, a, b).
// The weighted Jacobian rows (sqrt(w) J) and residuals go to Jw, rw (kept
// by the caller), and H = Jw^T Jw, g = Jw^T rw are one matrix product
// instead of per-point rank-one updates, which is faster
// (docs/experiments/photometric_alignment.md).
Eval evaluate(const Level& L, const std::vector<Point>& pts, const SE3& T, double a, double b, double k, double prior_grey,
              double image_sigma, bool jac, Eigen::Matrix<double, Eigen::Dynamic, 8>& Jw, Eigen::VectorXd& rw) {
  const double two_var_i = 2 * image_sigma * image_sigma;
  Eval e;
  if (jac && Jw.rows() < static_cast<Eigen::Index>(pts.size())) {
    Jw.resize(static_cast<Eigen::Index>(pts.size()), 8);
    rw.resize(static_cast<Eigen::Index>(pts.size()));
  }
  Eigen::Index n_rows = 0;
  const Eigen::Matrix3d R = T.rotation();
  const Eigen::Vector3d t = T.translation();
  const double ga = std::exp(a);
  const double w_max = L.cur.cols - 2, h_max = L.cur.rows - 2;
  // A point leaving the image costs as much as a residual of 3 k: the cost
  // cannot drop by pushing points out.
  const double out_cost = huber_cost(3 * k, k);
  for (const Point& p : pts) {
    const Eigen::Vector3d q = R * p.P + t;
    if (q.z() < 1e-3) {
      e.cost += out_cost;
      continue;
    }
    const double iz = 1 / q.z();
    const double x = L.fx * q.x() * iz + L.cx, y = L.fy * q.y() * iz + L.cy;
    if (!(x >= 1 && y >= 1 && x < w_max && y < h_max)) {
      e.cost += out_cost;
      continue;
    }
    ++e.projected;
    const Sample smp = bilinear3(L.cur_ig, x, y);
    const double dx = smp.gx, dy = smp.gy;
    // dr/dq (the image gradient through the projection), then dq/dxi = [I, -[q]x].
    const double j0 = dx * L.fx * iz, j1 = dy * L.fy * iz;
    const double j2 = -(dx * L.fx * q.x() + dy * L.fy * q.y()) * iz * iz;
    double r = smp.i - (ga * p.intensity + b);
    // Variance normalisation (LSD-SLAM): the depth's sigma moves the warped
    // pixel along the gradient, so the residual's variance is 2 s_I^2 +
    // (dr/dz)^2 s_z^2, dq/dz = R P / z. The residual is scaled back to grey
    // levels of a pixel with an exact depth (the Huber threshold keeps its unit).
    double scale = 1;
    if (p.sigma_z > 0) {
      const Eigen::Vector3d dq = (q - t) / p.P.z();
      const double drdz = j0 * dq.x() + j1 * dq.y() + j2 * dq.z();
      scale = std::sqrt(two_var_i / (two_var_i + drdz * drdz * p.sigma_z * p.sigma_z));
      r *= scale;
    }
    e.cost += huber_cost(r, k);
    if (std::abs(r) <= k) {
      ++e.inliers;
      e.inlier_ss += r * r;
    }
    if (!jac) continue;
    const double w = std::abs(r) <= k ? 1.0 : k / std::abs(r);
    // (j0 j1 j2) * -[q]x, the columns of -[q]x being (0, -qz, qy),
    // (qz, 0, -qx) and (-qy, qx, 0).
    const double sw = std::sqrt(w) * scale;
    const double J[8] = {j0, j1, j2, -j1 * q.z() + j2 * q.y(), j0 * q.z() - j2 * q.x(), -j0 * q.y() + j1 * q.x(),
                         -ga * p.intensity, -1.0};
    for (int c = 0; c < 8; ++c) Jw(n_rows, c) = sw * J[c];
    rw(n_rows++) = std::sqrt(w) * r;  // r is scaled already
  }
  if (jac && n_rows > 0) {
    e.H.noalias() = Jw.topRows(n_rows).transpose() * Jw.topRows(n_rows);
    e.g.noalias() = Jw.topRows(n_rows).transpose() * rw.head(n_rows);
  }
  // Brightness prior: per point, a log-gain change of 1 % costs like a
  // residual of prior_grey grey levels (without it the gain can collapse
  // towards 0 and explain the image by the offset alone).
  const double n = static_cast<double>(pts.size());
  const double s = 100 * prior_grey;
  e.cost += 0.5 * n * s * s * a * a;
  if (jac) {
    e.H(6, 6) += n * s * s;
    e.g(6) += n * s * s * a;
  }
  return e;
}

}  // namespace

PhotometricAlignmentResult align_photometric(const Camera& cam, const cv::Mat& ref_gray, const cv::Mat& ref_depth,
                                             const cv::Mat& cur_gray, const SE3& T_init,
                                             const PhotometricAlignmentOptions& opt) {
  PhotometricAligner aligner;
  return aligner.align(cam, ref_gray, ref_depth, cur_gray, T_init, opt);
}

PhotometricAlignmentResult PhotometricAligner::align(const Camera& cam, const cv::Mat& ref_gray, const cv::Mat& ref_depth,
                                                     const cv::Mat& cur_gray, const SE3& T_init,
                                                     const PhotometricAlignmentOptions& opt) {
  opt.check();
  if (ref_gray.empty() || cur_gray.empty() || ref_depth.empty()) {
    PhotometricAlignmentResult res;
    res.T_cur_ref = T_init;
    return res;
  }
  set_reference(cam, ref_gray, opt);
  set_reference_depth(ref_depth);
  return align_to(cur_gray, T_init);
}

void PhotometricAligner::set_reference(const Camera& cam, const cv::Mat& ref_gray, const PhotometricAlignmentOptions& opt) {
  opt.check();
  if (ref_gray.empty() || ref_gray.type() != CV_8UC1) throw Error("align_photometric: an 8-bit grey reference image needed");
  opt_ = opt;
  // Level l >= 1 from level l - 1; only levels >= finest_level get
  // gradients. The buffers persist in levels_ (no reallocation for a fixed
  // image size).
  if (levels_.size() != static_cast<std::size_t>(opt.levels)) levels_.resize(static_cast<std::size_t>(opt.levels));
  std::vector<Level>& L = levels_;
  ref_gray.convertTo(L[0].ref, CV_32F);
  L[0].fx = cam.fx();
  L[0].fy = cam.fy();
  L[0].cx = cam.cx();
  L[0].cy = cam.cy();
  used_ = 1;
  for (std::size_t l = 1; l < L.size(); ++l) {
    const Level& up = L[l - 1];
    if (up.ref.cols < 40 || up.ref.rows < 30) break;
    const cv::Size half(up.ref.cols / 2, up.ref.rows / 2);
    cv::pyrDown(up.ref, L[l].ref, half);
    // Pixel centres: u_l = (u_{l-1} + 0.5) / 2 - 0.5.
    L[l].fx = up.fx / 2;
    L[l].fy = up.fy / 2;
    L[l].cx = (up.cx + 0.5) / 2 - 0.5;
    L[l].cy = (up.cy + 0.5) / 2 - 0.5;
    used_ = static_cast<int>(l) + 1;
  }
  finest_ = std::min(opt.finest_level, used_ - 1);
  for (int l = finest_; l < used_; ++l) {
    Level& lv = L[static_cast<std::size_t>(l)];
    // Central differences (half the Sobel-1 kernel): grey levels per pixel.
    cv::Sobel(lv.ref, lv.rgx, CV_32F, 1, 0, 1, 0.5);
    cv::Sobel(lv.ref, lv.rgy, CV_32F, 0, 1, 1, 0.5);
  }
  level_points_.assign(static_cast<std::size_t>(used_), {});
}

void PhotometricAligner::set_reference_depth(const cv::Mat& ref_depth, const cv::Mat& ref_depth_sigma) {
  std::vector<Level>& L = levels_;
  if (L.empty() || L[0].ref.empty()) throw Error("align_photometric: set_reference before set_reference_depth");
  if (ref_depth.type() != CV_32F || ref_depth.size() != L[0].ref.size())
    throw Error("align_photometric: a CV_32F depth of the reference's size needed");
  const bool with_sigma = !ref_depth_sigma.empty();
  if (with_sigma && (ref_depth_sigma.type() != CV_32F || ref_depth_sigma.size() != ref_depth.size()))
    throw Error("align_photometric: a CV_32F depth sigma of the depth's size needed");
  ref_depth.copyTo(L[0].depth);
  if (with_sigma) ref_depth_sigma.copyTo(L[0].sigma);
  for (int l = 1; l < used_; ++l)
    down_depth(L[static_cast<std::size_t>(l - 1)], L[static_cast<std::size_t>(l)], with_sigma);
  const PhotometricAlignmentOptions& opt = opt_;
  for (int l = finest_; l < used_; ++l) {
    const Level& lv = L[static_cast<std::size_t>(l)];
    // Candidates (depth in range, gradient above min_gradient) in row-major
    // order, then every stride-th of them; the index buffer persists.
    const float g2 = static_cast<float>(opt.min_gradient * opt.min_gradient);
    const float zmax = static_cast<float>(opt.max_depth);
    candidates_.clear();
    for (int v = 1; v < lv.ref.rows - 1; ++v) {
      const float *z = lv.depth.ptr<float>(v), *gx = lv.rgx.ptr<float>(v), *gy = lv.rgy.ptr<float>(v);
      for (int u = 1; u < lv.ref.cols - 1; ++u)
        if (z[u] > 0.1f && z[u] < zmax && gx[u] * gx[u] + gy[u] * gy[u] >= g2)  // NaN fails the depth test
          candidates_.push_back(v * lv.ref.cols + u);
    }
    const std::size_t stride =
        std::max<std::size_t>(1, (candidates_.size() + static_cast<std::size_t>(opt.max_points) - 1) /
                                     static_cast<std::size_t>(opt.max_points));
    std::vector<RefPoint>& pts = level_points_[static_cast<std::size_t>(l)];
    pts.clear();
    for (std::size_t i = 0; i < candidates_.size(); i += stride) {
      const int u = candidates_[i] % lv.ref.cols, v = candidates_[i] / lv.ref.cols;
      const float z = lv.depth.at<float>(v, u);
      const double sz = with_sigma ? std::max(0.0f, lv.sigma.at<float>(v, u)) : 0.0;
      pts.push_back({Eigen::Vector3d((u - lv.cx) / lv.fx * z, (v - lv.cy) / lv.fy * z, z), lv.ref.at<float>(v, u),
                     std::isfinite(sz) ? sz : 0.0});
    }
  }
}

int PhotometricAligner::reference_points() const {
  return level_points_.empty() ? 0 : static_cast<int>(level_points_[static_cast<std::size_t>(finest_)].size());
}

PhotometricAlignmentResult PhotometricAligner::align_to(const cv::Mat& cur_gray, const SE3& T_init) {
  PhotometricAlignmentResult res;
  res.T_cur_ref = T_init;
  std::vector<Level>& L = levels_;
  if (L.empty() || L[0].depth.empty()) throw Error("align_photometric: set_reference_depth before align_to");
  if (cur_gray.empty()) return res;
  if (cur_gray.type() != CV_8UC1) throw Error("align_photometric: 8-bit grey images and a CV_32F depth needed");
  if (cur_gray.size() != L[0].ref.size()) throw Error("align_photometric: images and depth must have one size");
  const PhotometricAlignmentOptions& opt = opt_;
  cur_gray.convertTo(L[0].cur, CV_32F);
  for (int l = 1; l < used_; ++l) {
    const Level& up = L[static_cast<std::size_t>(l - 1)];
    cv::pyrDown(up.cur, L[static_cast<std::size_t>(l)].cur, L[static_cast<std::size_t>(l)].ref.size());
  }
  for (int l = finest_; l < used_; ++l) {
    Level& lv = L[static_cast<std::size_t>(l)];
    cv::Sobel(lv.cur, lv.gx, CV_32F, 1, 0, 1, 0.5);
    cv::Sobel(lv.cur, lv.gy, CV_32F, 0, 1, 1, 0.5);
    lv.cur_ig.create(lv.cur.size(), CV_32FC4);
    for (int v = 0; v < lv.cur.rows; ++v) {
      const float *i = lv.cur.ptr<float>(v), *gx = lv.gx.ptr<float>(v), *gy = lv.gy.ptr<float>(v);
      float* o = lv.cur_ig.ptr<float>(v);
      for (int u = 0; u < lv.cur.cols; ++u, o += 4) {
        o[0] = i[u];
        o[1] = gx[u];
        o[2] = gy[u];
        o[3] = 0;
      }
    }
  }

  SE3 T = T_init;
  double a = 0, b = 0;
  for (int l = used_ - 1; l >= finest_; --l) {
    const Level& lv = L[static_cast<std::size_t>(l)];
    const std::vector<Point>& pts = level_points_[static_cast<std::size_t>(l)];
    if (pts.size() < 30) continue;  // nothing to align at this level

    double lambda = 1e-3;
    Eval cur = evaluate(lv, pts, T, a, b, opt.huber, opt.gain_prior, opt.image_sigma, true, Jw_, rw_);
    for (int it = 0; it < opt.iterations; ++it) {
      ++res.iterations;
      Eigen::Matrix<double, 8, 8> A = cur.H;
      A.diagonal() += lambda * (cur.H.diagonal().array() + 1e-6).matrix();
      const Eigen::Matrix<double, 8, 1> d = A.ldlt().solve(-cur.g);
      if (!d.allFinite()) break;
      const SE3 Tn = SE3::exp(d.head<6>()) * T;  // left update, xi = [rho, omega] as evaluate()'s Jacobian
      const double an = a + d(6), bn = b + d(7);
      const Eval next = evaluate(lv, pts, Tn, an, bn, opt.huber, opt.gain_prior, opt.image_sigma, true, Jw_, rw_);
      if (next.cost < cur.cost) {
        const bool converged = cur.cost - next.cost < opt.min_cost_decrease * cur.cost || d.head<6>().norm() < 1e-6;
        T = Tn;
        a = an;
        b = bn;
        cur = next;
        lambda = std::max(lambda / 2, 1e-7);
        if (converged) break;
      } else {
        lambda *= 4;
        if (lambda > 1e4) break;
      }
    }
    if (l == finest_) {
      res.points = cur.projected;
      res.inlier_fraction = cur.projected > 0 ? static_cast<double>(cur.inliers) / cur.projected : 0;
      res.rms = cur.inliers > 0 ? std::sqrt(cur.inlier_ss / cur.inliers) : 0;
      // The brightness parameters marginalised out of the Hessian.
      const Eigen::Matrix<double, 6, 2> Hpa = cur.H.topRightCorner<6, 2>();
      const Eigen::Matrix2d Haa = cur.H.bottomRightCorner<2, 2>();
      const Eigen::Matrix<double, 6, 6> S = cur.H.topLeftCorner<6, 6>() - Hpa * Haa.ldlt().solve(Hpa.transpose());
      const double var = std::max(res.rms * res.rms, 1.0);
      if (S.allFinite()) res.information = 0.5 * (S + S.transpose()) / var;
    }
  }
  if (!T.all_finite()) return res;
  res.T_cur_ref = T;
  res.gain = std::exp(a);
  res.offset = b;
  res.ok = res.points >= 100 && res.inlier_fraction >= opt.min_inlier_fraction && res.rms <= opt.max_rms;
  return res;
}

}  // namespace popslam
