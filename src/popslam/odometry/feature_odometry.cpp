#include "popslam/odometry/feature_odometry.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "popslam/core/error.h"
#include "popslam/odometry/feature_matching.h"
#include "popslam/odometry/pnp_ransac.h"

namespace popslam {

void FeatureOdometryOptions::check() const {
  // 100000 keypoints: a third of a 640x480 image's pixels, far more than it has distinct corners;
  // beyond that only memory and matching time grow (2e9 ends in bad_alloc).
  if (max_features < 10 || max_features > 100000) throw Error("features.max_features must be in [10, 100000]");
  if (pyramid_levels < 1 || pyramid_levels > 12) throw Error("features.pyramid_levels must be in [1, 12]");
  // A grey-level difference of 8-bit images.
  if (fast_threshold < 1 || fast_threshold > 255) throw Error("features.fast_threshold must be in [1, 255]");
  if (!(ratio > 0 && ratio <= 1)) throw Error("features.ratio must be in (0, 1]");
  if (!(search_radius_px >= 0)) throw Error("features.search_radius_px must be >= 0");
  if (max_hamming < 1 || max_hamming > 256) throw Error("features.max_hamming must be in [1, 256]");
  if (!(ransac_reprojection_px > 0)) throw Error("features.ransac_reprojection_px must be > 0");
  // 100000 4-point hypotheses reach 99 % confidence down to 10 % inliers ((1 - 0.1^4)^1e5 < 0.01),
  // well below min_inlier_ratio's useful range.
  if (ransac_iterations < 1 || ransac_iterations > 100000)
    throw Error("features.ransac_iterations must be in [1, 100000]");
  if (min_inliers < 6) throw Error("features.min_inliers must be >= 6 (PnP)");
  if (!(min_inlier_ratio >= 0 && min_inlier_ratio <= 1)) throw Error("features.min_inlier_ratio must be in [0, 1]");
  if (!(max_translation > 0) || !(max_rotation_deg > 0)) throw Error("features: max_translation and max_rotation_deg must be > 0");
  if (max_information_inliers < 0) throw Error("features.max_information_inliers must be >= 0");
  if (!(max_depth > 0) || !(sigma_translation > 0) || !(sigma_rotation_deg > 0) || reference_inliers < 1)
    throw Error("features: max_depth, sigmas and reference_inliers must be > 0");
  if (!(guided_radius_px >= 0 && guided_radius_px <= 100)) throw Error("features.guided_radius_px must be in [0, 100]");
  if (!(guided_ratio > 0 && guided_ratio <= 1)) throw Error("features.guided_ratio must be in (0, 1]");
  if (!(guided_min_inlier_ratio >= 0 && guided_min_inlier_ratio <= 1))
    throw Error("features.guided_min_inlier_ratio must be in [0, 1]");
  if (guided_max_hamming < 1 || guided_max_hamming > 256) throw Error("features.guided_max_hamming must be in [1, 256]");
  if (guided_seed_inliers < 4 || guided_min_inliers < 6)
    throw Error("features: guided_seed_inliers >= 4 and guided_min_inliers >= 6 needed");
  // Each round re-matches by projection from the last pose; the matches settle after a few.
  if (guided_rounds < 1 || guided_rounds > 20) throw Error("features.guided_rounds must be in [1, 20]");
}

namespace {

/// OpenCV's Rodrigues vector and translation as an SE3.
SE3 se3_of(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat Rm;
  cv::Rodrigues(rvec, Rm);
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  cv::cv2eigen(Rm, R);
  cv::cv2eigen(tvec, t);
  return SE3(R, t);
}

/// Where T_cur_prev puts each prev feature with depth in cur (NaN where it
/// has no usable depth or falls behind the camera): the search centres of
/// the search by projection.
std::vector<cv::Point2f> projected_centres(const Camera& cam, const FeatureFrame& prev, const std::vector<double>& depth,
                                           const SE3& T_cur_prev, double max_depth) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<cv::Point2f> at(static_cast<std::size_t>(prev.descriptors.rows), cv::Point2f(nan, nan));
  for (std::size_t i = 0; i < at.size() && i < prev.points.size() && i < depth.size(); ++i) {
    const double z = depth[i];
    if (!(z > 0.1 && z < max_depth)) continue;
    const cv::Point2f& p = prev.points[i];
    const Eigen::Vector3d Y = T_cur_prev * Eigen::Vector3d(z * cam.ray(Eigen::Vector2d(p.x, p.y)));
    if (!(Y.z() > 0.1)) continue;
    const std::optional<Eigen::Vector2d> u = cam.project(Y);
    if (u && u->allFinite()) at[i] = cv::Point2f(static_cast<float>(u->x()), static_cast<float>(u->y()));
  }
  return at;
}

}  // namespace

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
  std::vector<cv::KeyPoint> keypoints;
  orb->detectAndCompute(gray, cv::noArray(), keypoints, f.descriptors);
  // Only the positions are used; a keyframe keeps them for the whole run.
  f.points.reserve(keypoints.size());
  for (const cv::KeyPoint& k : keypoints) f.points.push_back(k.pt);
  f.plane.assign(f.points.size(), -1);
  return f;
}

void assign_planes(FeatureFrame& frame, const cv::Mat& plane_index) {
  frame.plane.assign(frame.points.size(), -1);
  if (plane_index.empty() || plane_index.type() != CV_16S) return;
  for (std::size_t i = 0; i < frame.points.size(); ++i) {
    const int u = static_cast<int>(std::lround(frame.points[i].x));
    const int v = static_cast<int>(std::lround(frame.points[i].y));
    if (u < 0 || v < 0 || u >= plane_index.cols || v >= plane_index.rows) continue;
    frame.plane[i] = plane_index.at<short>(v, u);
  }
}

int epipolar_support(const Camera& cam, const FeatureFrame& prev, const FeatureFrame& cur,
                     const std::vector<cv::DMatch>& matches, const Eigen::Matrix3d& R, const FeatureOdometryOptions& opt) {
  // a_i = (R x_prev) x x_cur: the epipolar constraint is a_i . t = 0.
  std::vector<Eigen::Vector3d> a, xr, xc;
  for (const cv::DMatch& m : matches) {
    const cv::Point2f& p = prev.points[static_cast<std::size_t>(m.queryIdx)];
    const cv::Point2f& q = cur.points[static_cast<std::size_t>(m.trainIdx)];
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
  std::vector<double> z(f.points.size(), 0.0);
  for (std::size_t i = 0; i < f.points.size() && i < f.plane.size(); ++i) {
    const int pl = f.plane[i];
    if (pl < 0 || pl >= static_cast<int>(planes.size())) continue;
    const Eigen::Vector3d ray = cam.ray(Eigen::Vector2d(f.points[i].x, f.points[i].y));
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
    const cv::Point2f& p = prev.points[qi];
    const cv::Point2f& q = cur.points[static_cast<std::size_t>(m.trainIdx)];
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
  if (opt.pnp == PnpMethod::kLoP3p || opt.pnp == PnpMethod::kLoAp3p) {
    PnpRansacOptions po;
    po.minimal = opt.pnp == PnpMethod::kLoP3p ? PnpRansacOptions::MinimalSolver::lambda_twist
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
  const bool consensus = ok && static_cast<int>(inl.size()) >= opt.min_inliers &&
                         inl.size() >= opt.min_inlier_ratio * static_cast<double>(X.size());
  // A consensus too small to be taken alone may still seed the search by
  // projection, which then has to find many more matches at its pose.
  const bool guided = opt.guided_radius_px > 0;
  if (!consensus && !(guided && ok && static_cast<int>(inl.size()) >= opt.guided_seed_inliers)) {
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
  const cv::Mat rvec_ransac = rvec.clone(), tvec_ransac = tvec.clone();
  cv::solvePnPRefineLM(Xi, xi, K, cv::noArray(), rvec, tvec);
  auto rms_of = [&](const std::vector<cv::Point3d>& P3, const std::vector<cv::Point2d>& p2) {
    std::vector<cv::Point2d> proj;
    cv::projectPoints(P3, rvec, tvec, K, cv::noArray(), proj);
    double ss = 0;
    for (std::size_t i = 0; i < proj.size(); ++i) ss += std::pow(cv::norm(proj[i] - p2[i]), 2);
    return std::sqrt(ss / static_cast<double>(std::max<std::size_t>(proj.size(), 1)));
  };
  est.rms_px = rms_of(Xi, xi);
  int n_inliers = static_cast<int>(inl.size());
  // The refinement can slide to a wrong minimum on near-degenerate (e.g.
  // coplanar, clustered) inliers: its inliers must still fit.
  const bool refined_fit = est.rms_px <= opt.ransac_reprojection_px;
  if (!refined_fit) {
    if (!guided) {
      est.failure = "refined inliers no longer fit";
      return est;
    }
    rvec_ransac.copyTo(rvec);  // the search starts from the consensus pose instead
    tvec_ransac.copyTo(tvec);
  }
  if (guided) {
    // Search by projection (as trackers do against their local map): the
    // descriptor matching above keeps only ~10 % of the right pairs on
    // low-texture floors (TUM cabinet: 1.8k of 15.5k GT-consistent pairs),
    // since the ratio test fails among many similar corners. At a pose near
    // the truth the right pairs are within a few pixels, while a wrong
    // pose finds few, so the count also verifies the seed.
    const cv::Mat rvec0 = rvec.clone(), tvec0 = tvec.clone();
    std::vector<cv::Point3d> Xg_in;
    std::vector<cv::Point2d> xg_in;
    int n_matches = 0;
    for (int round = 0; round < opt.guided_rounds; ++round) {
      const std::vector<cv::DMatch> G =
          match_features_at(prev, projected_centres(cam, prev, depth, se3_of(rvec, tvec), opt.max_depth), cur,
                            opt.guided_radius_px, opt.guided_max_hamming, opt.guided_ratio, /*mutual=*/false);
      n_matches = static_cast<int>(G.size());
      std::vector<cv::Point3d> Xg;
      std::vector<cv::Point2d> xg;
      for (const cv::DMatch& g : G) {
        const cv::Point2f& p = prev.points[static_cast<std::size_t>(g.queryIdx)];
        const cv::Point2f& q = cur.points[static_cast<std::size_t>(g.trainIdx)];
        const Eigen::Vector3d P = depth[static_cast<std::size_t>(g.queryIdx)] * cam.ray(Eigen::Vector2d(p.x, p.y));
        Xg.emplace_back(P.x(), P.y(), P.z());
        xg.emplace_back(q.x, q.y);
      }
      if (Xg.empty()) break;
      std::vector<cv::Point2d> proj;
      cv::projectPoints(Xg, rvec, tvec, K, cv::noArray(), proj);
      Xg_in.clear();
      xg_in.clear();
      for (std::size_t k = 0; k < proj.size(); ++k)
        if (cv::norm(proj[k] - xg[k]) < opt.ransac_reprojection_px) Xg_in.push_back(Xg[k]), xg_in.push_back(xg[k]);
      if (static_cast<int>(Xg_in.size()) < opt.guided_min_inliers) break;
      cv::solvePnPRefineLM(Xg_in, xg_in, K, cv::noArray(), rvec, tvec);
    }
    est.guided_matches = n_matches;
    const double rms_g = Xg_in.empty() ? 1e9 : rms_of(Xg_in, xg_in);
    const int n_g = static_cast<int>(Xg_in.size());
    if (n_g >= opt.guided_min_inliers && n_g >= opt.guided_min_inlier_ratio * n_matches &&
        rms_g <= opt.ransac_reprojection_px) {
      est.guided = true;
      est.rms_px = rms_g;
      n_inliers = n_g;
    } else if (consensus && refined_fit) {
      rvec0.copyTo(rvec);  // the plain PnP, as without the search
      tvec0.copyTo(tvec);
    } else {
      est.failure = consensus ? "refined inliers no longer fit (and too few by projection)"
                              : "too few RANSAC inliers (and too few by projection)";
      return est;
    }
  }

  est.T_prev_cur = se3_of(rvec, tvec).inverse();
  if (!est.T_prev_cur.all_finite()) {
    est.failure = "non-finite pose";
    return est;
  }
  const Eigen::Matrix<double, 6, 1> motion = est.T_prev_cur.log();
  if (motion.head<3>().norm() > opt.max_translation || motion.tail<3>().norm() > opt.max_rotation_deg * M_PI / 180.0) {
    est.failure = "motion too large";
    return est;
  }
  est.inliers = n_inliers;
  // More inliers average the matches' noise, not the pop-up depth's bias or
  // the previous pose's error, which they all share: the sigma stops
  // shrinking at max_information_inliers (docs/experiments/odometry_factors.md).
  const int counted = opt.max_information_inliers > 0 ? std::min(est.inliers, opt.max_information_inliers) : est.inliers;
  const double s = std::sqrt(static_cast<double>(opt.reference_inliers) / counted);
  const double st = opt.sigma_translation * s, sr = opt.sigma_rotation_deg * M_PI / 180.0 * s;
  est.sqrt_info.diagonal() << 1 / st, 1 / st, 1 / st, 1 / sr, 1 / sr, 1 / sr;
  est.ok = true;
  return est;
}

}  // namespace popslam
