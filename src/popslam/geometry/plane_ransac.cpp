#include "popslam/geometry/plane_ransac.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "popslam/geometry/pixel_rays.h"

namespace popslam {

namespace {

// Least-squares plane (centroid + smallest principal axis).
Plane fit_lsq(const std::vector<Eigen::Vector3d>& P, const std::vector<int>& idx) {
  Eigen::Vector3d mu = Eigen::Vector3d::Zero();
  for (int i : idx) mu += P[i];
  mu /= static_cast<double>(idx.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (int i : idx) {
    const Eigen::Vector3d q = P[i] - mu;
    C += q * q.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  return Plane::from_point_normal(mu, es.eigenvectors().col(0));
}

std::vector<int> inliers_of(const std::vector<Eigen::Vector3d>& P, const std::vector<int>& cand, const Plane& pl,
                            double thr) {
  std::vector<int> out;
  const Eigen::Vector3d n = pl.normal();
  const double d = pl.offset();
  for (int i : cand)
    if (std::abs(n.dot(P[i]) + d) < thr) out.push_back(i);
  return out;
}

std::vector<FittedPlane> fit_points(const std::vector<Eigen::Vector3d>& P, const RansacPlaneOptions& opt) {
  opt.check();
  // rng() % n instead of std::uniform_int_distribution: the latter differs
  // between standard libraries, which would break "same input, same output".
  std::mt19937 rng(static_cast<std::mt19937::result_type>(opt.seed));
  std::vector<int> remaining(P.size());
  std::iota(remaining.begin(), remaining.end(), 0);
  std::vector<FittedPlane> out;
  const double thr = opt.inlier_threshold;
  while (static_cast<int>(out.size()) < opt.max_planes && static_cast<int>(remaining.size()) >= opt.min_inliers) {
    const std::size_t n = remaining.size();
    std::vector<int> score;
    if (static_cast<int>(n) <= opt.max_score_points) {
      score = remaining;
    } else {
      score.reserve(opt.max_score_points);
      for (int k = 0; k < opt.max_score_points; ++k) score.push_back(remaining[rng() % n]);
    }
    int best_count = -1;
    Plane best;
    for (int it = 0; it < opt.iterations; ++it) {
      const Eigen::Vector3d& a = P[remaining[rng() % n]];
      const Eigen::Vector3d& b = P[remaining[rng() % n]];
      const Eigen::Vector3d& c = P[remaining[rng() % n]];
      const Eigen::Vector3d nrm = (b - a).cross(c - a);
      if (nrm.norm() < 1e-9) continue;  // repeated or collinear sample
      const Eigen::Vector3d u = nrm.normalized();
      const double d = -u.dot(a);
      int cnt = 0;
      for (int i : score) cnt += std::abs(u.dot(P[i]) + d) < thr;
      if (cnt > best_count) best_count = cnt, best = Plane(u, d);
    }
    if (best_count < 3) break;
    std::vector<int> inl = inliers_of(P, remaining, best, thr);
    if (static_cast<int>(inl.size()) < opt.min_inliers) break;
    // Two refit rounds: the 3-point hypothesis is noisy, the LS plane is not.
    for (int round = 0; round < 2; ++round) {
      const Plane refined = fit_lsq(P, inl);
      std::vector<int> inl2 = inliers_of(P, remaining, refined, thr);
      if (static_cast<int>(inl2.size()) < opt.min_inliers) break;
      best = refined;
      inl = std::move(inl2);
    }
    FittedPlane fp;
    fp.plane = best.offset() < 0 ? Plane(Eigen::Vector4d(-best.coeffs())) : best;
    double ss = 0;
    for (int i : inl) ss += std::pow(fp.plane.signed_distance(P[i]), 2);
    fp.rms = std::sqrt(ss / inl.size());
    fp.num_inliers = static_cast<int>(inl.size());
    // Remove the inliers (both lists are sorted).
    std::vector<int> rest;
    rest.reserve(remaining.size() - inl.size());
    std::set_difference(remaining.begin(), remaining.end(), inl.begin(), inl.end(), std::back_inserter(rest));
    remaining = std::move(rest);
    fp.inliers = std::move(inl);
    out.push_back(std::move(fp));
  }
  return out;
}

}  // namespace

std::vector<FittedPlane> fit_planes_ransac(const std::vector<Eigen::Vector3d>& points, const RansacPlaneOptions& opt) {
  return fit_points(points, opt);
}

std::vector<FittedPlane> fit_planes_ransac(const cv::Mat& depth, const Camera& cam, const RansacPlaneOptions& opt) {
  require_metric_depth(depth, cam, "fit_planes_ransac");
  opt.check();
  const PixelRays rays(cam);
  std::vector<Eigen::Vector3d> P;
  for (int v = 0; v < depth.rows; v += opt.stride)
    for (int u = 0; u < depth.cols; u += opt.stride) {
      const float z = depth.at<float>(v, u);
      if (z > 0 && std::isfinite(z)) P.push_back(rays.at(u, v, z));
    }
  std::vector<FittedPlane> planes = fit_points(P, opt);
  // Full-resolution masks: a pixel belongs to the first plane within the
  // threshold, the same order in which the fit claimed points.
  for (auto& fp : planes) fp.mask = cv::Mat::zeros(depth.size(), CV_8U), fp.inliers.clear();
  for (int v = 0; v < depth.rows; ++v)
    for (int u = 0; u < depth.cols; ++u) {
      const float z = depth.at<float>(v, u);
      if (!(z > 0) || !std::isfinite(z)) continue;
      const Eigen::Vector3d p = rays.at(u, v, z);
      for (auto& fp : planes)
        if (std::abs(fp.plane.signed_distance(p)) < opt.inlier_threshold) {
          fp.mask.at<uint8_t>(v, u) = 255;
          break;
        }
    }
  return planes;
}

}  // namespace popslam
