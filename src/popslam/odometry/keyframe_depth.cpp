#include "popslam/core/option_checks.h"
#include "popslam/odometry/keyframe_depth.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "popslam/core/error.h"

namespace popslam {

namespace {

// Bilinear sample of a CV_32F image; false outside [0, w-1) x [0, h-1).
bool sample(const cv::Mat& img, double x, double y, double& out) {
  if (!(x >= 0 && y >= 0 && x < img.cols - 1 && y < img.rows - 1)) return false;
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const double ax = x - x0, ay = y - y0;
  const float* r0 = img.ptr<float>(y0);
  const float* r1 = img.ptr<float>(y0 + 1);
  out = (1 - ay) * ((1 - ax) * r0[x0] + ax * r0[x0 + 1]) + ay * ((1 - ax) * r1[x0] + ax * r1[x0 + 1]);
  return true;
}

}  // namespace

void KeyframeDepthOptions::check() const {
  const auto finite_from = [](double lo) { return [lo](double x) { return std::isfinite(x) && x >= lo; }; };
  require_each("keyframe depth options", {{"min_gradient", min_gradient}, {"prediction_relative_sigma", prediction_relative_sigma}},
               finite_from(0), "finite and >= 0");
  require_each("keyframe depth options",
               {{"photometric_sigma", photometric_sigma},
                {"geometric_sigma_px", geometric_sigma_px},
                {"max_search_px", max_search_px},
                {"max_ssd", max_ssd},
                {"outlier_sigmas", outlier_sigmas},
                {"replace_relative_sigma", replace_relative_sigma}},
               [](double x) { return std::isfinite(x) && x > 0; }, "finite and > 0");
  if (!(min_epipolar_angle_cos >= 0 && min_epipolar_angle_cos < 1))
    throw Error("keyframe depth options: min_epipolar_angle_cos must be in [0, 1)");
  if (!(min_inverse_depth > 0 && max_inverse_depth > min_inverse_depth))
    throw Error("keyframe depth options: need 0 < min_inverse_depth < max_inverse_depth");
  if (!(ambiguity_ratio > 0 && ambiguity_ratio <= 1)) throw Error("keyframe depth options: ambiguity_ratio in (0, 1]");
  if (conflicts_to_reset < 1) throw Error("keyframe depth options: conflicts_to_reset must be >= 1");
}

KeyframeDepth::KeyframeDepth(const Camera& cam, const cv::Mat& gray, const KeyframeDepthOptions& opt)
    : cam_(cam), opt_(opt) {
  opt_.check();
  // The stereo's rays and projections are a pinhole's.
  if (!cam.is_standard()) throw Error("KeyframeDepth: the camera must be an undistorted pinhole with fy > 0");
  if (gray.type() != CV_8UC1 || gray.cols != cam.width() || gray.rows != cam.height())
    throw Error("KeyframeDepth: the image must be 8-bit grey of the camera's size");
  gray.convertTo(gray_, CV_32F);
  gx_ = cv::Mat::zeros(gray_.size(), CV_32F);
  gy_ = cv::Mat::zeros(gray_.size(), CV_32F);
  mask_ = cv::Mat::zeros(gray_.size(), CV_8U);
  idepth_ = cv::Mat::zeros(gray_.size(), CV_32F);
  var_ = cv::Mat::zeros(gray_.size(), CV_32F);
  conflicts_ = cv::Mat::zeros(gray_.size(), CV_8U);
  // Three pixels of margin: the five-sample pattern along any direction.
  for (int y = 3; y < gray_.rows - 3; ++y) {
    const float* r = gray_.ptr<float>(y);
    const float* ru = gray_.ptr<float>(y - 1);
    const float* rd = gray_.ptr<float>(y + 1);
    for (int x = 3; x < gray_.cols - 3; ++x) {
      const float gx = 0.5f * (r[x + 1] - r[x - 1]), gy = 0.5f * (rd[x] - ru[x]);
      gx_.at<float>(y, x) = gx;
      gy_.at<float>(y, x) = gy;
      if (std::sqrt(gx * gx + gy * gy) >= opt_.min_gradient) mask_.at<std::uint8_t>(y, x) = 255;
    }
  }
}

int KeyframeDepth::estimates() const { return idepth_.empty() ? 0 : cv::countNonZero(idepth_ > 0); }

void KeyframeDepth::set_constant(double z, double relative_sigma, bool only_missing) {
  if (!(z > 0) || !(relative_sigma > 0)) throw Error("KeyframeDepth::set_constant: depth and sigma must be > 0");
  const double d = 1.0 / z, s = relative_sigma * d;
  for (int y = 0; y < mask_.rows; ++y)
    for (int x = 0; x < mask_.cols; ++x)
      if (mask_.at<std::uint8_t>(y, x) && !(only_missing && idepth_.at<float>(y, x) > 0)) {
        idepth_.at<float>(y, x) = static_cast<float>(d);
        var_.at<float>(y, x) = static_cast<float>(s * s);
      }
}

void KeyframeDepth::fuse_pixel(int x, int y, double d_obs, double var_obs, DepthUpdateStats& st) {
  float& d = idepth_.at<float>(y, x);
  float& s2 = var_.at<float>(y, x);
  if (!(d > 0)) {
    d = static_cast<float>(d_obs);
    s2 = static_cast<float>(var_obs);
    ++st.fused;
    return;
  }
  const double diff = d_obs - d, comb = s2 + var_obs;
  if (diff * diff > opt_.outlier_sigmas * opt_.outlier_sigmas * comb) {
    ++st.conflicts;
    std::uint8_t& c = conflicts_.at<std::uint8_t>(y, x);
    if (++c >= opt_.conflicts_to_reset) {
      d = static_cast<float>(d_obs);
      s2 = static_cast<float>(var_obs);
      c = 0;
      ++st.replaced;
    }
    return;
  }
  // Product of the two Gaussians in inverse depth.
  d = static_cast<float>((var_obs * d + s2 * d_obs) / comb);
  s2 = static_cast<float>(s2 * var_obs / comb);
  ++st.fused;
}

DepthUpdateStats KeyframeDepth::fuse_depth(const cv::Mat& depth, const cv::Mat& depth_sigma, double relative_sigma) {
  if (depth.type() != CV_32F || depth.size() != gray_.size())
    throw Error("KeyframeDepth::fuse_depth: depth must be CV_32F of the image's size");
  if (!depth_sigma.empty() && (depth_sigma.type() != CV_32F || depth_sigma.size() != gray_.size()))
    throw Error("KeyframeDepth::fuse_depth: depth_sigma must be empty or CV_32F of the image's size");
  DepthUpdateStats st;
  for (int y = 0; y < mask_.rows; ++y)
    for (int x = 0; x < mask_.cols; ++x) {
      if (!mask_.at<std::uint8_t>(y, x)) continue;
      const double z = depth.at<float>(y, x);
      if (!(z > 0) || !std::isfinite(z)) continue;
      ++st.candidates;
      // A sigma of 0 is "none" (the pop-up's when it does not compute them).
      const double s_given = depth_sigma.empty() ? 0.0 : depth_sigma.at<float>(y, x);
      const double sz = s_given > 0 ? s_given : relative_sigma * z;
      if (!(sz > 0) || !std::isfinite(sz)) continue;
      const double d_obs = 1.0 / z, s_obs = sz / (z * z);  // sigma_d = sigma_z / z^2
      float& d = idepth_.at<float>(y, x);
      float& s2 = var_.at<float>(y, x);
      // Rule (1): no depth, or too uncertain: the pop-up's replaces it.
      if (!(d > 0) || std::sqrt(s2) > opt_.replace_relative_sigma * d) {
        d = static_cast<float>(d_obs);
        s2 = static_cast<float>(s_obs * s_obs);
        conflicts_.at<std::uint8_t>(y, x) = 0;
        ++st.replaced;
        continue;
      }
      // Rule (2): fused as Gaussians.
      const double comb = s2 + s_obs * s_obs;
      d = static_cast<float>((s_obs * s_obs * d + s2 * d_obs) / comb);
      s2 = static_cast<float>(s2 * s_obs * s_obs / comb);
      ++st.fused;
    }
  return st;
}

bool KeyframeDepth::match(int x, int y, const cv::Mat& cur, const SE3& T_cur_key, double d_lo, double d_hi,
                          double& d_obs, double& var_obs, DepthUpdateStats& st) const {
  const Eigen::Matrix3d R = T_cur_key.rotation();
  const Eigen::Vector3d t = T_cur_key.translation();
  const Eigen::Vector3d ray((x - cam_.cx()) / cam_.fx(), (y - cam_.cy()) / cam_.fy(), 1.0);
  // A point at inverse depth d seen from the current camera: R ray + d t (up to 1/d).
  const Eigen::Vector3d a = R * ray;
  // Epipolar direction in the keyframe: from the epipole (the current camera
  // centre c = -R^T t projected) through the pixel.
  const Eigen::Vector3d c = -R.transpose() * t;
  Eigen::Vector2d l((x - cam_.cx()) * c.z() - cam_.fx() * c.x(), (y - cam_.cy()) * c.z() - cam_.fy() * c.y());
  if (!(l.norm() > 1e-12)) {
    ++st.no_parallax;
    return false;
  }
  l.normalize();
  const Eigen::Vector2d g(gx_.at<float>(y, x), gy_.at<float>(y, x));
  const double cos_angle = std::abs(g.dot(l)) / std::max(g.norm(), 1e-9);
  if (cos_angle < opt_.min_epipolar_angle_cos) {
    ++st.no_parallax;
    return false;
  }
  std::array<double, 5> ref{};
  for (int j = -2; j <= 2; ++j)
    if (!sample(gray_, x + j * l.x(), y + j * l.y(), ref[static_cast<std::size_t>(j + 2)])) {
      ++st.no_parallax;
      return false;
    }
  // The epipolar segment in the current image, far (d_lo) to near (d_hi).
  Eigen::Vector2d u_far, u_near;
  const auto far = cam_.project(a + d_lo * t), near = cam_.project(a + d_hi * t);
  if (!far || !near) {
    ++st.no_parallax;
    return false;
  }
  u_far = *far;
  u_near = *near;
  Eigen::Vector2d seg = u_near - u_far;
  double len = seg.norm();
  if (!(len >= 1.0) || !std::isfinite(len)) {
    ++st.no_parallax;
    return false;
  }
  const Eigen::Vector2d lc = seg / len;
  if (len > opt_.max_search_px) {  // cut around the middle of the range
    const Eigen::Vector2d mid = 0.5 * (u_far + u_near);
    u_far = mid - 0.5 * opt_.max_search_px * lc;
    len = opt_.max_search_px;
  }
  const int steps = static_cast<int>(std::floor(len)) + 1;
  std::vector<double> ssd(static_cast<std::size_t>(steps), std::numeric_limits<double>::infinity());
  int best = -1;
  for (int s = 0; s < steps; ++s) {
    const Eigen::Vector2d p = u_far + s * lc;
    double e = 0;
    bool inside = true;
    for (int j = -2; j <= 2 && inside; ++j) {
      double v;
      inside = sample(cur, p.x() + j * lc.x(), p.y() + j * lc.y(), v);
      const double r = v - ref[static_cast<std::size_t>(j + 2)];
      e += r * r;
    }
    if (!inside) continue;
    ssd[static_cast<std::size_t>(s)] = e;
    if (best < 0 || e < ssd[static_cast<std::size_t>(best)]) best = s;
  }
  if (best < 0 || ssd[static_cast<std::size_t>(best)] > opt_.max_ssd) {
    ++st.no_match;
    return false;
  }
  double second = std::numeric_limits<double>::infinity();
  for (int s = 0; s < steps; ++s)
    if (std::abs(s - best) >= 2) second = std::min(second, ssd[static_cast<std::size_t>(s)]);
  if (std::isfinite(second) && ssd[static_cast<std::size_t>(best)] > opt_.ambiguity_ratio * second) {
    ++st.no_match;
    return false;
  }
  // Sub-pixel: the parabola through the best SSD and its neighbours.
  double offset = 0;
  if (best > 0 && best + 1 < steps) {
    const double e0 = ssd[static_cast<std::size_t>(best - 1)], e1 = ssd[static_cast<std::size_t>(best)],
                 e2 = ssd[static_cast<std::size_t>(best + 1)];
    const double den = e0 - 2 * e1 + e2;
    if (std::isfinite(den) && den > 0) offset = std::clamp(0.5 * (e0 - e2) / den, -0.5, 0.5);
  }
  const Eigen::Vector2d p = u_far + (best + offset) * lc;
  // Triangulate along the better-conditioned image axis:
  // (u - c) / f = (a_i + d t_i) / (a_z + d t_z).
  const auto inverse_depth_at = [&](const Eigen::Vector2d& q) {
    if (std::abs(lc.x()) >= std::abs(lc.y())) {
      const double u = (q.x() - cam_.cx()) / cam_.fx();
      return (a.x() - u * a.z()) / (u * t.z() - t.x());
    }
    const double v = (q.y() - cam_.cy()) / cam_.fy();
    return (a.y() - v * a.z()) / (v * t.z() - t.y());
  };
  d_obs = inverse_depth_at(p);
  // d per pixel of disparity along the segment.
  const double alpha = std::abs(inverse_depth_at(p + lc) - d_obs);
  if (!(d_obs > 0) || !std::isfinite(d_obs) || !std::isfinite(alpha)) {
    ++st.no_match;
    return false;
  }
  // Disparity error: geometric (the line's misplacement against the gradient
  // direction) and photometric (noise against the gradient along the line).
  double gp = 0;  // gradient along the current line at the match
  {
    double va, vb;
    if (sample(cur, p.x() + lc.x(), p.y() + lc.y(), va) && sample(cur, p.x() - lc.x(), p.y() - lc.y(), vb))
      gp = 0.5 * (va - vb);
  }
  const double geo = opt_.geometric_sigma_px * opt_.geometric_sigma_px / (cos_angle * cos_angle);
  const double photo = 2 * opt_.photometric_sigma * opt_.photometric_sigma / std::max(gp * gp, 1.0);
  var_obs = alpha * alpha * (geo + photo);
  return std::isfinite(var_obs) && var_obs > 0;
}

DepthUpdateStats KeyframeDepth::update(const cv::Mat& cur_gray, const SE3& T_cur_key) {
  if (cur_gray.type() != CV_8UC1 || cur_gray.size() != gray_.size())
    throw Error("KeyframeDepth::update: the frame must be 8-bit grey of the keyframe's size");
  cv::Mat cur;
  cur_gray.convertTo(cur, CV_32F);
  DepthUpdateStats st;
  for (int y = 0; y < mask_.rows; ++y)
    for (int x = 0; x < mask_.cols; ++x) {
      if (!mask_.at<std::uint8_t>(y, x)) continue;
      ++st.candidates;
      const double d = idepth_.at<float>(y, x), s = std::sqrt(var_.at<float>(y, x));
      double lo = opt_.min_inverse_depth, hi = opt_.max_inverse_depth;
      if (d > 0) {
        lo = std::max(d - 2 * s, 1e-3);
        hi = d + 2 * s;
      }
      double d_obs = 0, var_obs = 0;
      if (match(x, y, cur, T_cur_key, lo, hi, d_obs, var_obs, st)) fuse_pixel(x, y, d_obs, var_obs, st);
    }
  return st;
}

KeyframeDepth KeyframeDepth::propagate(const SE3& T_new_key, const cv::Mat& new_gray) const {
  KeyframeDepth out(cam_, new_gray, opt_);
  const Eigen::Matrix3d R = T_new_key.rotation();
  const Eigen::Vector3d t = T_new_key.translation();
  for (int y = 0; y < idepth_.rows; ++y)
    for (int x = 0; x < idepth_.cols; ++x) {
      const double d = idepth_.at<float>(y, x);
      if (!(d > 0)) continue;
      const Eigen::Vector3d P((x - cam_.cx()) / (cam_.fx() * d), (y - cam_.cy()) / (cam_.fy() * d), 1.0 / d);
      const Eigen::Vector3d Q = R * P + t;
      const auto uv = cam_.project(Q);
      if (!uv) continue;
      const int u = static_cast<int>(std::lround(uv->x())), v = static_cast<int>(std::lround(uv->y()));
      if (u < 0 || v < 0 || u >= out.mask_.cols || v >= out.mask_.rows || !out.mask_.at<std::uint8_t>(v, u)) continue;
      const double d_new = 1.0 / Q.z();
      const double ratio = d_new / d;
      const double pred = opt_.prediction_relative_sigma * d_new;
      const double s2 = ratio * ratio * ratio * ratio * var_.at<float>(y, x) + pred * pred;
      float& od = out.idepth_.at<float>(v, u);
      float& os2 = out.var_.at<float>(v, u);
      // Occlusion: the nearer surface is the one seen.
      if (od > 0 && od >= d_new) continue;
      od = static_cast<float>(d_new);
      os2 = static_cast<float>(s2);
    }
  return out;
}

cv::Mat KeyframeDepth::depth() const {
  cv::Mat z = cv::Mat::zeros(idepth_.size(), CV_32F);
  for (int y = 0; y < idepth_.rows; ++y)
    for (int x = 0; x < idepth_.cols; ++x) {
      const float d = idepth_.at<float>(y, x);
      if (d > 0) z.at<float>(y, x) = 1.0f / d;
    }
  return z;
}

cv::Mat KeyframeDepth::depth_sigma() const {
  cv::Mat s = cv::Mat::zeros(idepth_.size(), CV_32F);
  for (int y = 0; y < idepth_.rows; ++y)
    for (int x = 0; x < idepth_.cols; ++x) {
      const float d = idepth_.at<float>(y, x);
      if (d > 0) s.at<float>(y, x) = std::sqrt(var_.at<float>(y, x)) / (d * d);
    }
  return s;
}

}  // namespace popslam
