#pragma once
// Camera attitude from the vertical vanishing point, for starting SLAM
// without ground truth (Pop-up SLAM Sec. III-C "Camera pose estimation",
// eq. (4): v_i = K R_wc^T e_i). With i = 3 (world up), the images of vertical
// 3D lines meet at v_3 = K R_wc^T e_z, so u_c = R_wc^T e_z is world-up in the
// camera frame: it fixes roll and pitch; yaw stays free (set to 0) and the
// height is a user parameter (it sets the metric scale, Sec. VI-B).
//
// Method: near-vertical segments give interpretation-plane normals
// l_i = normalize(K^-1 p0 x K^-1 p1); a vertical direction d satisfies
// l_i . d = 0. RANSAC over pairs d = l_i x l_j (seeded), inliers
// |l_i . d| < sin(inlier_deg); refined as the null vector of the inliers'
// stacked l_i (SVD); sign chosen so that d points up in the image (-y).
#include <Eigen/Core>
#include <optional>

#include "popslam/geometry/camera.h"
#include "popslam/geometry/se3.h"
#include "popslam/lines/line_segment.h"

namespace popslam {

struct VerticalVpOptions {
  double vertical_tolerance_deg = 20.0;
  double min_length = 20.0;
  double inlier_deg = 1.5;
  int min_inliers = 4;
  int iterations = 200;
  double max_tilt_deg = 45.0;
  int seed = 1;

  template <class V>
  void visit(V& v) {
    v("vertical_tolerance_deg", vertical_tolerance_deg, "use segments within this angle of the image vertical [deg]");
    v("min_length", min_length, "use segments at least this long [px]");
    v("inlier_deg", inlier_deg, "a segment supports a direction when its interpretation plane is within this angle of it [deg]");
    v("min_inliers", min_inliers, "fewer supporting segments means no estimate");
    v("iterations", iterations, "RANSAC iterations (pairs of segments)");
    v("max_tilt_deg", max_tilt_deg, "reject an up direction tilted more than this from the camera -y axis [deg]");
    v("seed", seed, "RANSAC random seed");
  }
  void check() const;
};

struct VerticalVpResult {
  Eigen::Vector3d up_cam;  // unit world-up direction in the camera frame
  int inliers = 0;
};

/// World-up in camera coordinates from near-vertical segments; nullopt when
/// there is not enough support (caller falls back to a level camera).
std::optional<VerticalVpResult> estimate_up_direction(const LineSegments& lines, const Camera& cam,
                                                      const VerticalVpOptions& opt = {});

/// T_world_cam in a z-up world with yaw 0 (world y = camera forward projected
/// onto the floor), camera at (0, 0, height): R_wc^T e_z = up_cam.
SE3 pose_from_up(const Eigen::Vector3d& up_cam, double height);

}  // namespace popslam
