#pragma once
// Per-pixel ground truth from ground-truth depth, for evaluating the pop-up
// planes of Pop-up SLAM (ground segmentation, plane normals, scale):
// gt_floor_mask* (with the floor of io/floor_alignment.h estimate_floor) and
// gt_plane_labels (RANSAC planes of geometry/plane_ransac.h).
// All functions expect the standard camera (fy > 0): call
// to_standard_convention() (io/sequence.h) on ICL-NUIM first.
#include <opencv2/core.hpp>
#include <vector>

#include "popslam/geometry/camera.h"
#include "popslam/geometry/plane.h"
#include "popslam/geometry/plane_ransac.h"
#include "popslam/geometry/se3.h"

namespace popslam {

/// CV_8U mask, 255 where the GT 3D point of the pixel lies within tol of the
/// floor plane (world frame); 0 elsewhere and where depth is missing.
cv::Mat gt_floor_mask(const cv::Mat& depth, const Camera& cam, const SE3& T_world_cam, const Plane& floor_world,
                      double tol = 0.03);

/// As gt_floor_mask, but with the floor re-fitted in this frame first:
/// RANSAC (opt) on the pixels within search_tol of the predicted floor whose
/// plane is within 10 deg of it, then tol around the re-fitted plane. Absorbs
/// per-frame GT pose and depth bias: on TUM cabinet single frames' floors
/// deviate from the fused one by up to 2 deg / 3 cm (keyframe 0: 10 cm), so
/// the plain mask loses the far floor. Falls back to the predicted plane
/// when the re-fit finds no plane. floor_cam (optional) receives the plane used.
cv::Mat gt_floor_mask_refined(const cv::Mat& depth, const Camera& cam, const SE3& T_world_cam,
                              const Plane& floor_world, double tol = 0.03, double search_tol = 0.15,
                              Plane* floor_cam = nullptr, const RansacPlaneOptions& opt = {});

/// Kinect axial depth noise at depth z [m] (Nguyen et al. 2012):
/// 0.0012 + 0.0019 (z - 0.4)^2.
inline double kinect_axial_sigma(double z) { return 0.0012 + 0.0019 * (z - 0.4) * (z - 0.4); }

/// Takes off a floor mask (gt_floor_mask*) the band an occluder standing on
/// the floor adds at its foot: its first tol of height (3 cm: 4 px of wall
/// at 4 m) lies within tol of the floor. Per column, at the top of each
/// floor run, the occluder seen in the `above_px` rows above it (GT depth,
/// median height below max_foot_height: a wall's or object's foot, not a
/// table edge with floor seen under it) sets how far the floor can reach;
/// run pixels whose ray meets the floor beyond the occluder's horizontal
/// distance, and whose own GT point is not nearer than it (by twice the
/// Kinect axial noise), see the occluder and are cleared. floor_cam:
/// the floor in the camera frame, normal towards the camera.
void trim_floor_mask_at_feet(cv::Mat& mask, const cv::Mat& depth, const Camera& cam, const Plane& floor_cam,
                             int above_px = 5, double max_foot_height = 0.3);

struct PlaneLabels {
  cv::Mat labels;                // CV_32S, -1 = no plane, k = planes_cam[k]
  std::vector<Plane> planes_cam;  // camera frame, normals towards the camera
};

/// Per-pixel plane labels of a GT depth image (sequential RANSAC), for the
/// plane normal error of pop-up planes: compare a predicted normal at pixel
/// (u, v) with planes_cam[labels(v, u)].normal().
PlaneLabels gt_plane_labels(const cv::Mat& depth, const Camera& cam, const RansacPlaneOptions& opt = {});

}  // namespace popslam
