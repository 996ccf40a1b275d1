#pragma once
// Camera rotation from a single image (Pop-up SLAM Sec. III-C, eq. 5):
// v_i = K R_world_cam^T e_i for the three Manhattan directions e_i.
//
// Method: each segment s gives its interpretation-plane normal
// l_s = normalize(K^T (p0 x p1)); a camera-frame direction d is a vanishing
// direction of s when l_s . d = 0. RANSAC over minimal samples: two segments
// give d1 = l_i x l_j, a third gives d2 = l_k x d1 (orthogonal to d1 and on
// segment k), d3 = d1 x d2. A hypothesis is scored by the length-weighted
// number of segments whose image direction is within inlier_deg of the line
// from their midpoint to one of the three vanishing points. The best frame is
// refined by Gauss-Newton on sum w (l_s . R e_a)^2 over its inliers.
// The vertical is the direction nearest the camera's -y axis, or an up hint (it must be
// within max_tilt_deg of it), oriented up; the two horizontal axes are then
// only known up to the Manhattan symmetry (yaw modulo 90 degrees).
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "popslam/geometry/camera.h"
#include "popslam/geometry/se3.h"
#include "popslam/lines/line_segment.h"

namespace popslam {

struct VanishingPointOptions {
  int iterations = 1500;        // RANSAC hypotheses
  double inlier_deg = 2.0;      // segment-to-VP angle for an inlier [deg]
  double min_length = 25.0;     // shorter segments are not used [px]
  double max_tilt_deg = 45.0;   // the vertical must be this close to camera -y [deg]
  int refine_iterations = 10;   // Gauss-Newton steps on the inliers
  int seed = 7;                 // RANSAC seed (deterministic)

  template <class V>
  void visit(V& v) {
    v("iterations", iterations, "RANSAC hypotheses (line pair + third line)");
    v("inlier_deg", inlier_deg, "max angle between a segment and the direction to its vanishing point [deg]");
    v("min_length", min_length, "segments shorter than this are ignored [px]");
    v("max_tilt_deg", max_tilt_deg, "prior: the vertical vanishing direction is within this angle of camera -y [deg]");
    v("refine_iterations", refine_iterations, "Gauss-Newton refinement steps");
    v("seed", seed, "random seed of the RANSAC sampling");
  }
  void check() const;
};

struct VanishingPointResult {
  bool ok = false;
  /// Camera-frame unit directions of the world axes x, y, z (z = up):
  /// R_world_cam = [d_x d_y d_z]^T (eq. 5 with K removed).
  Eigen::Matrix3d R_world_cam = Eigen::Matrix3d::Identity();
  std::array<Eigen::Vector3d, 3> vp_homogeneous;  // K d_i (third coordinate may be 0)
  std::vector<int> assignment;                    // per input segment: axis 0..2 or -1
  int inliers = 0;
  double inlier_length = 0;  // summed length of the inlier segments [px]
  std::string message;       // why it failed
};

/// Estimates the Manhattan frame from line segments (see the file comment).
/// Fewer than 3 usable segments or no hypothesis with the vertical within
/// max_tilt_deg gives ok = false with a message (never throws for content).
/// up_hint_cam: where the world's up is expected in the camera frame (a
/// tracker's prediction). The vertical is then the axis nearest it and must
/// lie within max_tilt_deg of it, instead of camera -y: a camera looking
/// down by about 45 deg has its up axis and its forward horizontal axis
/// equally far from -y, and without a hint the forward one wins half the
/// time (TUM cabinet keyframes 47 and 54: 90 deg errors).
VanishingPointResult estimate_manhattan_rotation(const Camera& cam, const LineSegments& segments,
                                                 const VanishingPointOptions& opt = {},
                                                 const std::optional<Eigen::Vector3d>& up_hint_cam = std::nullopt);

/// Pose for the pop-up from a VP rotation and a user camera height: roll and
/// pitch from the vertical, yaw as estimated (up to 90 degrees), t = (0,0,h).
SE3 pose_from_vanishing_points(const VanishingPointResult& vp, double height);

/// Angle between the world-up directions of two rotations (the roll/pitch
/// error, invariant to yaw) [rad].
double gravity_angle_error(const Eigen::Matrix3d& R_world_cam_a, const Eigen::Matrix3d& R_world_cam_b);
/// Rotation angle between a and b minimised over the 4 yaw symmetries of a
/// z-up Manhattan frame (rotations by k * 90 degrees about world z) [rad].
double manhattan_rotation_error(const Eigen::Matrix3d& R_world_cam_est, const Eigen::Matrix3d& R_world_cam_true);

/// Full rotation errors of per-frame Manhattan rotations R_mc (camera to a
/// z-up Manhattan frame, as estimated) against true camera rotations R_wc of
/// a dataset whose world is z-up but not aligned with the room's walls: the
/// one yaw psi of the Manhattan frame in the world (mod 90 deg) is fitted over
/// all frames (circular mean of 4 psi_k), then each frame's error is
/// manhattan_rotation_error(Rz(psi) R_mc, R_wc) [rad]. Empty input: empty.
std::vector<double> manhattan_rotation_errors_fitted_yaw(const std::vector<Eigen::Matrix3d>& R_mc,
                                                         const std::vector<Eigen::Matrix3d>& R_wc);

}  // namespace popslam
