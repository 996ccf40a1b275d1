#include "popslam/eval/gt_planes.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "popslam/core/error.h"
#include "popslam/core/order_statistics.h"
#include "popslam/geometry/pixel_rays.h"

namespace popslam {

cv::Mat gt_floor_mask(const cv::Mat& depth, const Camera& cam, const SE3& T_world_cam, const Plane& floor_world,
                      double tol) {
  require_metric_depth(depth, cam, "gt_floor_mask");
  if (!(tol > 0)) throw Error("gt_floor_mask: tol must be > 0");
  const Plane floor_cam = floor_world.transformed_to(T_world_cam);
  const PixelRays rays(cam);
  cv::Mat mask = cv::Mat::zeros(depth.size(), CV_8U);
  for (int v = 0; v < depth.rows; ++v)
    for (int u = 0; u < depth.cols; ++u) {
      const float z = depth.at<float>(v, u);
      if (z > 0 && std::isfinite(z) && std::abs(floor_cam.signed_distance(rays.at(u, v, z))) < tol)
        mask.at<uint8_t>(v, u) = 255;
    }
  return mask;
}

void trim_floor_mask_at_feet(cv::Mat& mask, const cv::Mat& depth, const Camera& cam, const Plane& floor_cam_in,
                             int above_px, double max_foot_height) {
  require_metric_depth(depth, cam, "trim_floor_mask_at_feet");
  if (mask.size() != depth.size() || mask.type() != CV_8U)
    throw Error("trim_floor_mask_at_feet: mask must be CV_8U of the depth's size");
  const Plane floor_cam = floor_cam_in.offset() < 0 ? Plane(Eigen::Vector4d(-floor_cam_in.coeffs())) : floor_cam_in;
  const Eigen::Vector3d n = floor_cam.normal();
  const double h = floor_cam.offset();  // camera height: signed distance of the origin
  if (!(h > 0)) return;
  const PixelRays rays(cam);
  const auto horizontal = [&](const Eigen::Vector3d& p) { return (p - n.dot(p) * n).norm(); };
  std::vector<double> dist, height;
  for (int u = 0; u < mask.cols; ++u)
    for (int v = 1; v < mask.rows; ++v) {
      if (!mask.at<std::uint8_t>(v, u) || mask.at<std::uint8_t>(v - 1, u)) continue;
      dist.clear();
      height.clear();
      for (int k = v - 1; k >= std::max(0, v - above_px); --k) {
        const float z = depth.at<float>(k, u);
        if (!(z > 0) || !std::isfinite(z)) continue;
        const Eigen::Vector3d q = rays.at(u, k, z);
        dist.push_back(horizontal(q));
        height.push_back(floor_cam.signed_distance(q));
      }
      if (dist.empty()) continue;
      if (!(upper_median(height) < max_foot_height)) continue;
      const double reach = upper_median(dist);
      // A run pixel is the occluder's when its ray meets the floor plane
      // beyond the reach and its own GT point is not nearer than the reach
      // (by twice the Kinect axial noise): with the plane alone, a floor plane
      // a degree off the depth (TUM's poses) cleared long runs of real floor.
      for (int w = v; w < mask.rows && mask.at<std::uint8_t>(w, u); ++w) {
        const Eigen::Vector3d r = rays.at(u, w, 1.0);
        const double s = n.dot(r);
        if (!(s < 0)) break;  // the ray does not descend to the floor
        if (horizontal(r * (-h / s)) <= reach) break;
        const float z = depth.at<float>(w, u);
        if (!(z > 0) || !std::isfinite(z)) break;
        if (horizontal(r * z) < reach - 2 * kinect_axial_sigma(z)) break;
        mask.at<std::uint8_t>(w, u) = 0;
      }
    }
}

cv::Mat gt_floor_mask_refined(const cv::Mat& depth, const Camera& cam, const SE3& T_world_cam,
                              const Plane& floor_world, double tol, double search_tol, Plane* floor_cam_out,
                              const RansacPlaneOptions& opt) {
  require_metric_depth(depth, cam, "gt_floor_mask_refined");
  opt.check();
  if (!(tol > 0) || !(search_tol >= tol)) throw Error("gt_floor_mask_refined: need 0 < tol <= search_tol");
  const Plane predicted = floor_world.transformed_to(T_world_cam);
  const PixelRays rays(cam);
  std::vector<Eigen::Vector3d> P;
  for (int v = 0; v < depth.rows; v += opt.stride)
    for (int u = 0; u < depth.cols; u += opt.stride) {
      const float z = depth.at<float>(v, u);
      if (!(z > 0) || !std::isfinite(z)) continue;
      const Eigen::Vector3d p = rays.at(u, v, z);
      if (std::abs(predicted.signed_distance(p)) < search_tol) P.push_back(p);
    }
  RansacPlaneOptions o = opt;
  o.max_planes = 1;
  o.inlier_threshold = tol;
  Plane used = predicted;
  const std::vector<FittedPlane> fit = fit_planes_ransac(P, o);
  if (!fit.empty() && std::abs(fit[0].plane.normal().dot(predicted.normal())) > std::cos(10 * M_PI / 180))
    used = fit[0].plane;
  if (floor_cam_out) *floor_cam_out = used.oriented_towards(predicted.normal());
  cv::Mat mask = cv::Mat::zeros(depth.size(), CV_8U);
  for (int v = 0; v < depth.rows; ++v)
    for (int u = 0; u < depth.cols; ++u) {
      const float z = depth.at<float>(v, u);
      if (z > 0 && std::isfinite(z) && std::abs(used.signed_distance(rays.at(u, v, z))) < tol)
        mask.at<uint8_t>(v, u) = 255;
    }
  return mask;
}

PlaneLabels gt_plane_labels(const cv::Mat& depth, const Camera& cam, const RansacPlaneOptions& opt) {
  const std::vector<FittedPlane> planes = fit_planes_ransac(depth, cam, opt);
  PlaneLabels out;
  out.labels = cv::Mat(depth.size(), CV_32S, cv::Scalar(-1));
  for (std::size_t k = 0; k < planes.size(); ++k) {
    out.planes_cam.push_back(planes[k].plane);  // d >= 0: normal towards the camera
    out.labels.setTo(static_cast<int>(k), planes[k].mask);
  }
  return out;
}

}  // namespace popslam
