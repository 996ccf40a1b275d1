#include "popslam/io/floor_alignment.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "popslam/geometry/pixel_rays.h"
#include "popslam/io/image_io.h"

namespace popslam {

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
  const PixelRays rays(cam);
  std::vector<Eigen::Vector3d> P;
  for (int k = 0; k < nf; ++k) {
    const std::size_t i = usable[nf == 1 ? 0 : static_cast<std::size_t>(std::lround(k * (usable.size() - 1.0) / (nf - 1)))];
    const cv::Mat depth = load_depth(seq.frames[i].depth_path, seq.depth_scale);
    require_metric_depth(depth, cam, "estimate_floor");
    const SE3& T = *seq.frames[i].T_world_cam_gt;
    for (int v = 0; v < depth.rows; v += opt.ransac.stride)
      for (int u = 0; u < depth.cols; u += opt.ransac.stride) {
        const float z = depth.at<float>(v, u);
        if (z > 0 && std::isfinite(z)) P.push_back(T * rays.at(u, v, z));
      }
  }
  const std::vector<FittedPlane> planes = fit_planes_ransac(P, opt.ransac);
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

}  // namespace popslam
