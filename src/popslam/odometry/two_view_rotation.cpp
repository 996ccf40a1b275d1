#include "popslam/odometry/two_view_rotation.h"

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "popslam/geometry/so3.h"

namespace popslam {

std::optional<TwoViewRotation> two_view_rotation(const Camera& cam, const FeatureFrame& a, const FeatureFrame& b,
                                                 const std::vector<cv::DMatch>& matches,
                                                 const TwoViewRotationOptions& opt) {
  if (static_cast<int>(matches.size()) < std::max(opt.min_inliers, 5)) return std::nullopt;
  std::vector<cv::Point2f> pa, pb;
  for (const cv::DMatch& m : matches) {
    pa.push_back(a.points.at(static_cast<std::size_t>(m.queryIdx)));
    pb.push_back(b.points.at(static_cast<std::size_t>(m.trainIdx)));
  }
  cv::Mat K;
  cv::eigen2cv(cam.K(), K);
  cv::Mat inl;
  const cv::Mat E = cv::findEssentialMat(pa, pb, K, cv::RANSAC, 0.999, opt.ransac_px, inl);
  if (E.rows != 3 || E.cols != 3) return std::nullopt;  // several solutions stacked: ambiguous
  cv::Mat R, t;
  const int n = cv::recoverPose(E, pa, pb, K, R, t, inl);
  if (n < opt.min_inliers) return std::nullopt;
  TwoViewRotation r;
  cv::cv2eigen(R, r.R_b_a);
  r.inliers = n;
  // Parallax: the angle between a's ray rotated into b and b's ray.
  std::vector<double> ang;
  for (std::size_t i = 0; i < pa.size(); ++i) {
    if (!inl.at<unsigned char>(static_cast<int>(i))) continue;
    const Eigen::Vector3d ra = (r.R_b_a * cam.ray(Eigen::Vector2d(pa[i].x, pa[i].y))).normalized();
    const Eigen::Vector3d rb = cam.ray(Eigen::Vector2d(pb[i].x, pb[i].y)).normalized();
    ang.push_back(angle_between_directions(ra, rb));
  }
  if (ang.empty()) return std::nullopt;
  std::nth_element(ang.begin(), ang.begin() + static_cast<std::ptrdiff_t>(ang.size() / 2), ang.end());
  r.parallax_deg = ang[ang.size() / 2] * 180 / M_PI;
  if (r.parallax_deg < opt.min_parallax_deg) return std::nullopt;
  return r;
}

}  // namespace popslam
