#include "popslam/eval/gt_planes.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "popslam/core/order_statistics.h"
#include "popslam/io/image_io.h"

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

void require_depth(const cv::Mat& depth, const Camera& cam, const char* who) {
  if (depth.type() != CV_32FC1) throw Error(std::string(who) + ": depth must be CV_32FC1 metres");
  if (depth.cols != cam.width() || depth.rows != cam.height())
    throw Error(std::string(who) + ": depth size differs from the camera's");
  if (!(cam.fy() > 0)) throw Error(std::string(who) + ": needs the standard camera (fy > 0), see to_standard_convention");
}

// Pixel -> camera point with the per-row/column ray cached (distortion-aware).
struct RayGrid {
  explicit RayGrid(const Camera& cam) : w(cam.width()), rays(static_cast<std::size_t>(cam.width()) * cam.height()) {
    for (int v = 0; v < cam.height(); ++v)
      for (int u = 0; u < w; ++u) rays[static_cast<std::size_t>(v) * w + u] = cam.ray(Eigen::Vector2d(u, v));
  }
  Eigen::Vector3d at(int u, int v, double z) const { return rays[static_cast<std::size_t>(v) * w + u] * z; }
  int w;
  std::vector<Eigen::Vector3d> rays;
};

}  // namespace

std::vector<FittedPlane> fit_planes_ransac(const std::vector<Eigen::Vector3d>& points, const RansacPlaneOptions& opt) {
  return fit_points(points, opt);
}

std::vector<FittedPlane> fit_planes_ransac(const cv::Mat& depth, const Camera& cam, const RansacPlaneOptions& opt) {
  require_depth(depth, cam, "fit_planes_ransac");
  opt.check();
  const RayGrid rays(cam);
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

FloorAlignment estimate_floor(const Sequence& seq, const Camera& cam, const FloorOptions& opt) {
  opt.check();
  if (!(cam.fy() > 0)) throw Error("estimate_floor: needs the standard camera (fy > 0), see to_standard_convention");
  std::vector<std::size_t> usable;
  std::vector<Eigen::Vector3d> centres;
  Eigen::Vector3d up_hint = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < seq.frames.size(); ++i) {
    const auto& f = seq.frames[i];
    if (!f.T_world_cam_gt) continue;
    centres.push_back(f.T_world_cam_gt->translation());
    up_hint += f.T_world_cam_gt->rotation() * Eigen::Vector3d(0, -1, 0);  // image up = -y of the camera
    if (!f.depth_path.empty()) usable.push_back(i);
  }
  if (usable.empty()) throw Error("estimate_floor: sequence '" + seq.name + "' has no frame with depth and GT pose");
  if (up_hint.norm() < 0.3 * centres.size())
    throw Error("estimate_floor: cameras are not consistently upright; cannot tell up from down");
  up_hint.normalize();

  const int nf = std::min<int>(opt.num_frames, static_cast<int>(usable.size()));
  const RayGrid rays(cam);
  std::vector<Eigen::Vector3d> P;
  for (int k = 0; k < nf; ++k) {
    const std::size_t i = usable[nf == 1 ? 0 : static_cast<std::size_t>(std::lround(k * (usable.size() - 1.0) / (nf - 1)))];
    const cv::Mat depth = load_depth(seq.frames[i].depth_path, seq.depth_scale);
    require_depth(depth, cam, "estimate_floor");
    const SE3& T = *seq.frames[i].T_world_cam_gt;
    for (int v = 0; v < depth.rows; v += opt.ransac.stride)
      for (int u = 0; u < depth.cols; u += opt.ransac.stride) {
        const float z = depth.at<float>(v, u);
        if (z > 0 && std::isfinite(z)) P.push_back(T * rays.at(u, v, z));
      }
  }
  const std::vector<FittedPlane> planes = fit_points(P, opt.ransac);
  const double cos_tilt = std::cos(opt.max_tilt_deg * M_PI / 180.0);
  struct Candidate {
    std::size_t k;
    Plane plane;
    double level;  // height of the plane along up: -offset
  };
  std::vector<Candidate> cand;
  for (std::size_t k = 0; k < planes.size(); ++k) {
    const Plane pl = planes[k].plane.oriented_towards(up_hint);
    if (pl.normal().dot(up_hint) < cos_tilt) continue;
    double min_h = 1e300;
    for (const auto& c : centres) min_h = std::min(min_h, pl.signed_distance(c));
    if (min_h < opt.min_camera_height) continue;
    cand.push_back({k, pl, -pl.offset()});
  }
  if (cand.empty()) throw Error("estimate_floor: no floor plane found in sequence '" + seq.name + "'");
  double lowest = 1e300;
  for (const auto& c : cand) lowest = std::min(lowest, c.level);
  const Candidate* chosen = nullptr;
  for (const auto& c : cand)
    if (c.level < lowest + opt.merge_distance && (!chosen || planes[c.k].num_inliers > planes[chosen->k].num_inliers))
      chosen = &c;
  const int best = static_cast<int>(chosen->k);
  const Plane best_plane = chosen->plane;

  FloorAlignment fa;
  fa.floor_world = best_plane;
  fa.support = planes[best].num_inliers;
  fa.rms = planes[best].rms;
  const Eigen::Vector3d n = best_plane.normal();
  // Minimal rotation taking the floor normal to +z, then shift by the offset:
  // z' = (R p)_z + d = n.p + d, the height above the floor.
  const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(n, Eigen::Vector3d::UnitZ());
  fa.T_floor_world = SE3(q, Eigen::Vector3d(0, 0, best_plane.offset()));
  n.cwiseAbs().maxCoeff(&fa.up_axis);
  fa.up_sign = n(fa.up_axis) >= 0 ? 1 : -1;
  fa.axis_angle_deg = std::acos(std::min(1.0, std::abs(n(fa.up_axis)))) * 180.0 / M_PI;
  for (const auto& c : centres) fa.camera_heights.push_back(best_plane.signed_distance(c));
  // The ceiling: the best-supported level plane above every camera, when it
  // is a large part of the view (a shelf top above the cameras is not).
  int ceiling = -1;
  double ceiling_level = 0;
  for (std::size_t k = 0; k < planes.size(); ++k) {
    const Plane pl = planes[k].plane.oriented_towards(up_hint);
    if (pl.normal().dot(up_hint) < cos_tilt || planes[k].num_inliers < opt.min_ceiling_fraction * P.size()) continue;
    double min_gap = 1e300;
    for (const auto& c : centres) min_gap = std::min(min_gap, -pl.signed_distance(c));
    if (min_gap < opt.min_camera_height) continue;
    if (ceiling < 0 || planes[k].num_inliers > planes[ceiling].num_inliers) {
      ceiling = static_cast<int>(k);
      ceiling_level = -pl.offset();
    }
  }
  if (ceiling >= 0) fa.ceiling_height = ceiling_level - chosen->level;
  return fa;
}

cv::Mat gt_floor_mask(const cv::Mat& depth, const Camera& cam, const SE3& T_world_cam, const Plane& floor_world,
                      double tol) {
  require_depth(depth, cam, "gt_floor_mask");
  if (!(tol > 0)) throw Error("gt_floor_mask: tol must be > 0");
  const Plane floor_cam = floor_world.transformed_to(T_world_cam);
  const RayGrid rays(cam);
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
  require_depth(depth, cam, "trim_floor_mask_at_feet");
  if (mask.size() != depth.size() || mask.type() != CV_8U)
    throw Error("trim_floor_mask_at_feet: mask must be CV_8U of the depth's size");
  const Plane floor_cam = floor_cam_in.offset() < 0 ? Plane(Eigen::Vector4d(-floor_cam_in.coeffs())) : floor_cam_in;
  const Eigen::Vector3d n = floor_cam.normal();
  const double h = floor_cam.offset();  // camera height: signed distance of the origin
  if (!(h > 0)) return;
  const RayGrid rays(cam);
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
  require_depth(depth, cam, "gt_floor_mask_refined");
  opt.check();
  if (!(tol > 0) || !(search_tol >= tol)) throw Error("gt_floor_mask_refined: need 0 < tol <= search_tol");
  const Plane predicted = floor_world.transformed_to(T_world_cam);
  const RayGrid rays(cam);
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
  const std::vector<FittedPlane> fit = fit_points(P, o);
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
