#include "popslam/direct/feature_odometry.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "popslam/core/error.h"
#include "popslam/direct/feature_matching.h"
#include "popslam/direct/pnp_ransac.h"

namespace popslam {

void FeatureOdometryOptions::check() const {
  if (max_features < 10) throw Error("features.max_features must be >= 10");
  if (pyramid_levels < 1 || pyramid_levels > 12) throw Error("features.pyramid_levels must be in [1, 12]");
  if (fast_threshold < 1) throw Error("features.fast_threshold must be >= 1");
  if (!(ratio > 0 && ratio <= 1)) throw Error("features.ratio must be in (0, 1]");
  if (!(search_radius_px >= 0)) throw Error("features.search_radius_px must be >= 0");
  if (max_hamming < 1 || max_hamming > 256) throw Error("features.max_hamming must be in [1, 256]");
  if (!(ransac_reprojection_px > 0) || ransac_iterations < 1) throw Error("features: bad RANSAC settings");
  if (pnp != "epnp" && pnp != "lo-p3p" && pnp != "lo-ap3p")
    throw Error("features.pnp must be lo-p3p, lo-ap3p or epnp, got '" + pnp + "'");
  if (min_inliers < 6) throw Error("features.min_inliers must be >= 6 (PnP)");
  if (!(min_inlier_ratio >= 0 && min_inlier_ratio <= 1)) throw Error("features.min_inlier_ratio must be in [0, 1]");
  if (!(max_translation > 0) || !(max_rotation_deg > 0)) throw Error("features: max_translation and max_rotation_deg must be > 0");
  if (!(max_depth > 0) || !(sigma_translation > 0) || !(sigma_rotation_deg > 0) || reference_inliers < 1)
    throw Error("features: max_depth, sigmas and reference_inliers must be > 0");
}

FeatureFrame extract_features(const cv::Mat& image, const FeatureOdometryOptions& opt) {
  FeatureFrame f;
  if (image.empty()) return f;
  cv::Mat gray;
  if (image.channels() == 3)
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  else
    gray = image;
  auto orb = cv::ORB::create(opt.max_features, 1.2f, opt.pyramid_levels, 19, 0, 2, cv::ORB::HARRIS_SCORE, 31,
                             opt.fast_threshold);
  orb->detectAndCompute(gray, cv::noArray(), f.keypoints, f.descriptors);
  f.plane.assign(f.keypoints.size(), -1);
  return f;
}

void assign_planes(FeatureFrame& frame, const cv::Mat& plane_index) {
  frame.plane.assign(frame.keypoints.size(), -1);
  if (plane_index.empty() || plane_index.type() != CV_16S) return;
  for (std::size_t i = 0; i < frame.keypoints.size(); ++i) {
    const int u = static_cast<int>(std::lround(frame.keypoints[i].pt.x));
    const int v = static_cast<int>(std::lround(frame.keypoints[i].pt.y));
    if (u < 0 || v < 0 || u >= plane_index.cols || v >= plane_index.rows) continue;
    frame.plane[i] = plane_index.at<short>(v, u);
  }
}

int epipolar_support(const Camera& cam, const FeatureFrame& prev, const FeatureFrame& cur,
                     const std::vector<cv::DMatch>& matches, const Eigen::Matrix3d& R, const FeatureOdometryOptions& opt) {
  // a_i = (R x_prev) x x_cur: the epipolar constraint is a_i . t = 0.
  std::vector<Eigen::Vector3d> a, xr, xc;
  for (const cv::DMatch& m : matches) {
    const cv::Point2f& p = prev.keypoints[static_cast<std::size_t>(m.queryIdx)].pt;
    const cv::Point2f& q = cur.keypoints[static_cast<std::size_t>(m.trainIdx)].pt;
    xr.push_back(R * cam.ray(Eigen::Vector2d(p.x, p.y)));
    xc.push_back(cam.ray(Eigen::Vector2d(q.x, q.y)));
    a.push_back(xr.back().cross(xc.back()));
  }
  const int n = static_cast<int>(a.size());
  const double thr = opt.ransac_reprojection_px / cam.fx();  // in normalised coordinates
  auto count = [&](const Eigen::Vector3d& t) {
    int c = 0;
    for (int i = 0; i < n; ++i) {
      // Distance of x_cur to the epipolar line l = t x (R x_prev).
      const Eigen::Vector3d l = t.cross(xr[static_cast<std::size_t>(i)]);
      const double den = std::hypot(l.x(), l.y());
      if (den < 1e-12) {
        // x_prev on the epipole's ray: explained only by a pure rotation.
        c += (xr[static_cast<std::size_t>(i)].hnormalized() - xc[static_cast<std::size_t>(i)].hnormalized()).norm() < thr;
        continue;
      }
      c += std::abs(l.dot(xc[static_cast<std::size_t>(i)])) / den < thr;
    }
    return c;
  };
  int best = 0;
  // Every pair of a deterministic sample (all pairs when few).
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> pick(0, std::max(n - 1, 0));
  for (int it = 0; it < opt.ransac_iterations && n >= 2; ++it) {
    const int i = pick(rng), j = pick(rng);
    if (i == j) continue;
    const Eigen::Vector3d t = a[static_cast<std::size_t>(i)].cross(a[static_cast<std::size_t>(j)]);
    if (t.norm() < 1e-12) continue;
    best = std::max(best, count(t.normalized()));
  }
  return best;
}

std::vector<double> plane_depths(const Camera& cam, const FeatureFrame& f, const std::vector<Plane>& planes) {
  std::vector<double> z(f.keypoints.size(), 0.0);
  for (std::size_t i = 0; i < f.keypoints.size() && i < f.plane.size(); ++i) {
    const int pl = f.plane[i];
    if (pl < 0 || pl >= static_cast<int>(planes.size())) continue;
    const Eigen::Vector3d ray = cam.ray(Eigen::Vector2d(f.keypoints[i].pt.x, f.keypoints[i].pt.y));
    const double den = planes[static_cast<std::size_t>(pl)].normal().dot(ray);
    if (std::abs(den) < 1e-9) continue;
    const double d = -planes[static_cast<std::size_t>(pl)].offset() / den;  // camera z (ray has z = 1)
    if (std::isfinite(d) && d > 0) z[i] = d;
  }
  return z;
}

OdometryEstimate estimate_odometry(const Camera& cam, const FeatureFrame& prev, const std::vector<double>& depth,
                                   const FeatureFrame& cur, const FeatureOdometryOptions& opt) {
  return estimate_odometry(cam, prev, depth, cur, match_features(prev, cur, opt), opt);
}

OdometryEstimate estimate_odometry(const Camera& cam, const FeatureFrame& prev, const std::vector<double>& depth,
                                   const FeatureFrame& cur, const std::vector<cv::DMatch>& matches,
                                   const FeatureOdometryOptions& opt) {
  OdometryEstimate est;
  est.matches = static_cast<int>(matches.size());
  // The 3D-2D pairs for OpenCV (epnp, the refinement) and for pnp_ransac.
  std::vector<cv::Point3d> X;
  std::vector<cv::Point2d> x;
  std::vector<Eigen::Vector3d> Xe;
  std::vector<Eigen::Vector2d> xe;
  for (const cv::DMatch& m : matches) {
    const auto qi = static_cast<std::size_t>(m.queryIdx);
    if (qi >= depth.size()) continue;
    const double z = depth[qi];
    if (!(z > 0.1 && z < opt.max_depth)) continue;
    const cv::Point2f& p = prev.keypoints[qi].pt;
    const cv::Point2f& q = cur.keypoints[static_cast<std::size_t>(m.trainIdx)].pt;
    Xe.push_back(z * cam.ray(Eigen::Vector2d(p.x, p.y)));
    xe.emplace_back(q.x, q.y);
    X.emplace_back(Xe.back().x(), Xe.back().y(), Xe.back().z());
    x.emplace_back(q.x, q.y);
  }
  est.with_depth = static_cast<int>(X.size());
  if (est.with_depth < opt.min_inliers) {
    est.failure = "too few matches with depth";
    return est;
  }

  const cv::Matx33d K(cam.fx(), 0, cam.cx(), 0, cam.fy(), cam.cy(), 0, 0, 1);
  cv::Mat rvec, tvec;
  std::vector<int> inl;
  bool ok = false;
  if (opt.pnp == "lo-p3p" || opt.pnp == "lo-ap3p") {
    PnpRansacOptions po;
    po.minimal = opt.pnp == "lo-p3p" ? PnpRansacOptions::MinimalSolver::lambda_twist
                                     : PnpRansacOptions::MinimalSolver::opencv_ap3p;
    po.threshold_px = opt.ransac_reprojection_px;
    po.max_iterations = opt.ransac_iterations;
    const PnpRansacResult pr = pnp_ransac(cam, Xe, xe, po);
    ok = pr.ok;
    if (ok) {
      inl = pr.inliers;
      cv::Mat Rm;
      cv::eigen2cv(Eigen::Matrix3d(pr.T_cam_world.rotation()), Rm);
      cv::Rodrigues(Rm, rvec);
      cv::eigen2cv(Eigen::Vector3d(pr.T_cam_world.translation()), tvec);
    }
  } else {
    // cv::solvePnPRansac seeds its sampler with a fixed state: deterministic.
    ok = cv::solvePnPRansac(X, x, K, cv::noArray(), rvec, tvec, false, opt.ransac_iterations,
                            static_cast<float>(opt.ransac_reprojection_px), 0.999, inl, cv::SOLVEPNP_EPNP);
  }
  est.ransac_inliers = ok ? static_cast<int>(inl.size()) : 0;
  if (!ok || static_cast<int>(inl.size()) < opt.min_inliers ||
      inl.size() < opt.min_inlier_ratio * static_cast<double>(X.size())) {
    est.failure = "too few RANSAC inliers";
    return est;
  }
  // Refine on the inliers (Levenberg-Marquardt on the reprojection error).
  std::vector<cv::Point3d> Xi;
  std::vector<cv::Point2d> xi;
  for (int i : inl) {
    Xi.push_back(X[static_cast<std::size_t>(i)]);
    xi.push_back(x[static_cast<std::size_t>(i)]);
  }
  cv::solvePnPRefineLM(Xi, xi, K, cv::noArray(), rvec, tvec);
  std::vector<cv::Point2d> proj;
  cv::projectPoints(Xi, rvec, tvec, K, cv::noArray(), proj);
  double ss = 0;
  for (std::size_t i = 0; i < proj.size(); ++i) ss += std::pow(cv::norm(proj[i] - xi[i]), 2);
  est.rms_px = std::sqrt(ss / static_cast<double>(proj.size()));
  // The refinement can slide to a wrong minimum on near-degenerate (e.g.
  // coplanar, clustered) inliers: its inliers must still fit.
  if (!(est.rms_px <= opt.ransac_reprojection_px)) {
    est.failure = "refined inliers no longer fit";
    return est;
  }

  cv::Mat Rm;
  cv::Rodrigues(rvec, Rm);
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  cv::cv2eigen(Rm, R);
  cv::cv2eigen(tvec, t);
  const SE3 T_cur_prev(R, t);
  est.T_prev_cur = T_cur_prev.inverse();
  for (int i = 0; i < 7; ++i)
    if (!std::isfinite(est.T_prev_cur.data()[i])) {
      est.failure = "non-finite pose";
      return est;
    }
  const Eigen::Matrix<double, 6, 1> motion = est.T_prev_cur.log();
  if (motion.head<3>().norm() > opt.max_translation || motion.tail<3>().norm() > opt.max_rotation_deg * M_PI / 180.0) {
    est.failure = "motion too large";
    return est;
  }
  est.inliers = static_cast<int>(inl.size());
  const double s = std::sqrt(static_cast<double>(opt.reference_inliers) / est.inliers);
  const double st = opt.sigma_translation * s, sr = opt.sigma_rotation_deg * M_PI / 180.0 * s;
  est.sqrt_info.diagonal() << 1 / st, 1 / st, 1 / st, 1 / sr, 1 / sr, 1 / sr;
  est.ok = true;
  return est;
}

}  // namespace popslam
