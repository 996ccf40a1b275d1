#include "popslam/direct/photometric_alignment.h"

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
  if (iterations < 1) throw Error("photometric.iterations must be >= 1");
  if (!(min_gradient >= 0) || max_points < 10 || !(huber > 0) || !(max_depth > 0))
    throw Error("photometric: min_gradient >= 0, max_points >= 10, huber > 0 and max_depth > 0 needed");
  if (!(min_inlier_fraction >= 0 && min_inlier_fraction <= 1) || !(max_rms > 0))
    throw Error("photometric: min_inlier_fraction in [0, 1] and max_rms > 0 needed");
}

namespace {

using Level = PhotometricAligner::Level;

float bilinear(const cv::Mat& m, double x, double y) {
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const double ax = x - x0, ay = y - y0;
  const float* r0 = m.ptr<float>(y0);
  const float* r1 = m.ptr<float>(y0 + 1);
  return static_cast<float>((1 - ay) * ((1 - ax) * r0[x0] + ax * r0[x0 + 1]) + ay * ((1 - ax) * r1[x0] + ax * r1[x0 + 1]));
}

// Depth of the coarser level: per 2x2 block the nearest valid depth (a plane
// boundary keeps the front surface).
void down_depth(const cv::Mat& d, cv::Mat& out) {
  out.create(d.rows / 2, d.cols / 2, CV_32F);
  for (int v = 0; v < out.rows; ++v) {
    const float* r0 = d.ptr<float>(2 * v);
    const float* r1 = d.ptr<float>(2 * v + 1);
    float* o = out.ptr<float>(v);
    for (int u = 0; u < out.cols; ++u) {
      float best = 0;
      for (const float z : {r0[2 * u], r0[2 * u + 1], r1[2 * u], r1[2 * u + 1]})
        if (std::isfinite(z) && z > 0 && (best == 0 || z < best)) best = z;
      o[u] = best;
    }
  }
}

struct Point {
  Eigen::Vector3d P;  // reference camera frame
  double intensity;
};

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
Eval evaluate(const Level& L, const std::vector<Point>& pts, const SE3& T, double a, double b, double k, double prior_grey,
              bool jac) {
  Eval e;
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
    const double r = bilinear(L.cur, x, y) - (ga * p.intensity + b);
    e.cost += huber_cost(r, k);
    if (std::abs(r) <= k) {
      ++e.inliers;
      e.inlier_ss += r * r;
    }
    if (!jac) continue;
    const double w = std::abs(r) <= k ? 1.0 : k / std::abs(r);
    const double dx = bilinear(L.gx, x, y), dy = bilinear(L.gy, x, y);
    // d(pixel)/dq, then dq/dxi = [I, -[q]x].
    const double j0 = dx * L.fx * iz, j1 = dy * L.fy * iz;
    const double j2 = -(dx * L.fx * q.x() + dy * L.fy * q.y()) * iz * iz;
    Eigen::Matrix<double, 8, 1> J;
    J(0) = j0;
    J(1) = j1;
    J(2) = j2;
    // (j0 j1 j2) * -[q]x, the columns of -[q]x being (0, -qz, qy),
    // (qz, 0, -qx) and (-qy, qx, 0).
    J(3) = -j1 * q.z() + j2 * q.y();
    J(4) = j0 * q.z() - j2 * q.x();
    J(5) = -j0 * q.y() + j1 * q.x();
    J(6) = -ga * p.intensity;
    J(7) = -1;
    e.H.noalias() += w * J * J.transpose();
    e.g.noalias() += w * r * J;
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
  PhotometricAlignmentResult res;
  res.T_cur_ref = T_init;
  if (ref_gray.empty() || cur_gray.empty() || ref_depth.empty()) return res;
  if (ref_gray.type() != CV_8UC1 || cur_gray.type() != CV_8UC1 || ref_depth.type() != CV_32F)
    throw Error("align_photometric: 8-bit grey images and a CV_32F depth needed");
  if (ref_gray.size() != cur_gray.size() || ref_gray.size() != ref_depth.size())
    throw Error("align_photometric: images and depth must have one size");

  // Level l >= 1 from level l - 1; only levels >= finest_level get
  // gradients. The buffers persist in levels_ (no reallocation for a fixed
  // image size).
  if (levels_.size() != static_cast<std::size_t>(opt.levels)) levels_.resize(static_cast<std::size_t>(opt.levels));
  std::vector<Level>& L = levels_;
  ref_gray.convertTo(L[0].ref, CV_32F);
  cur_gray.convertTo(L[0].cur, CV_32F);
  ref_depth.copyTo(L[0].depth);
  L[0].fx = cam.fx();
  L[0].fy = cam.fy();
  L[0].cx = cam.cx();
  L[0].cy = cam.cy();
  int used = 1;
  for (std::size_t l = 1; l < L.size(); ++l) {
    const Level& up = L[l - 1];
    if (up.ref.cols < 40 || up.ref.rows < 30) break;
    const cv::Size half(up.ref.cols / 2, up.ref.rows / 2);
    cv::pyrDown(up.ref, L[l].ref, half);
    cv::pyrDown(up.cur, L[l].cur, half);
    down_depth(up.depth, L[l].depth);
    // Pixel centres: u_l = (u_{l-1} + 0.5) / 2 - 0.5.
    L[l].fx = up.fx / 2;
    L[l].fy = up.fy / 2;
    L[l].cx = (up.cx + 0.5) / 2 - 0.5;
    L[l].cy = (up.cy + 0.5) / 2 - 0.5;
    used = static_cast<int>(l) + 1;
  }
  const int finest = std::min(opt.finest_level, used - 1);
  for (int l = finest; l < used; ++l) {
    Level& lv = L[static_cast<std::size_t>(l)];
    // Central differences (half the Sobel-1 kernel): grey levels per pixel.
    cv::Sobel(lv.cur, lv.gx, CV_32F, 1, 0, 1, 0.5);
    cv::Sobel(lv.cur, lv.gy, CV_32F, 0, 1, 1, 0.5);
    cv::Sobel(lv.ref, lv.rgx, CV_32F, 1, 0, 1, 0.5);
    cv::Sobel(lv.ref, lv.rgy, CV_32F, 0, 1, 1, 0.5);
  }

  SE3 T = T_init;
  double a = 0, b = 0;
  for (int l = used - 1; l >= finest; --l) {
    const Level& lv = L[static_cast<std::size_t>(l)];
    const cv::Mat& rgx = lv.rgx;
    const cv::Mat& rgy = lv.rgy;
    // Two passes (count, then every stride-th): no per-level buffer of all
    // candidate pixels.
    auto candidate = [&](int u, int v) {
      const float z = lv.depth.at<float>(v, u);
      if (!(std::isfinite(z) && z > 0.1f && z < opt.max_depth)) return false;
      const float gx = rgx.at<float>(v, u), gy = rgy.at<float>(v, u);
      return gx * gx + gy * gy >= opt.min_gradient * opt.min_gradient;
    };
    std::size_t count = 0;
    for (int v = 1; v < lv.ref.rows - 1; ++v)
      for (int u = 1; u < lv.ref.cols - 1; ++u) count += candidate(u, v);
    const std::size_t stride = std::max<std::size_t>(1, (count + static_cast<std::size_t>(opt.max_points) - 1) /
                                                            static_cast<std::size_t>(opt.max_points));
    std::vector<Point> pts;
    pts.reserve(count / stride + 1);
    std::size_t i = 0;
    for (int v = 1; v < lv.ref.rows - 1; ++v)
      for (int u = 1; u < lv.ref.cols - 1; ++u) {
        if (!candidate(u, v)) continue;
        if (i++ % stride != 0) continue;
        const float z = lv.depth.at<float>(v, u);
        pts.push_back({Eigen::Vector3d((u - lv.cx) / lv.fx * z, (v - lv.cy) / lv.fy * z, z), lv.ref.at<float>(v, u)});
      }
    if (pts.size() < 30) continue;  // nothing to align at this level

    double lambda = 1e-3;
    Eval cur = evaluate(lv, pts, T, a, b, opt.huber, opt.gain_prior, true);
    for (int it = 0; it < opt.iterations; ++it) {
      Eigen::Matrix<double, 8, 8> A = cur.H;
      A.diagonal() += lambda * (cur.H.diagonal().array() + 1e-6).matrix();
      const Eigen::Matrix<double, 8, 1> d = A.ldlt().solve(-cur.g);
      if (!d.allFinite()) break;
      const SE3 Tn = SE3::exp(d.head<6>()) * T;  // left update, xi = [rho, omega] as evaluate()'s Jacobian
      const double an = a + d(6), bn = b + d(7);
      const Eval next = evaluate(lv, pts, Tn, an, bn, opt.huber, opt.gain_prior, true);
      if (next.cost < cur.cost) {
        T = Tn;
        a = an;
        b = bn;
        cur = next;
        lambda = std::max(lambda / 2, 1e-7);
        if (d.head<6>().norm() < 1e-6) break;
      } else {
        lambda *= 4;
        if (lambda > 1e4) break;
      }
    }
    if (l == finest) {
      res.points = cur.projected;
      res.inlier_fraction = cur.projected > 0 ? static_cast<double>(cur.inliers) / cur.projected : 0;
      res.rms = cur.inliers > 0 ? std::sqrt(cur.inlier_ss / cur.inliers) : 0;
    }
  }
  for (int i = 0; i < 7; ++i)
    if (!std::isfinite(T.data()[i])) return res;
  res.T_cur_ref = T;
  res.gain = std::exp(a);
  res.offset = b;
  res.ok = res.points >= 100 && res.inlier_fraction >= opt.min_inlier_fraction && res.rms <= opt.max_rms;
  return res;
}

}  // namespace popslam
