#pragma once
// Ground-truth planes from ground-truth depth, for evaluating the pop-up
// planes of Pop-up SLAM (ground segmentation, plane normals, scale):
//  - fit_planes_ransac: sequential RANSAC (3-point hypotheses, least-squares
//    refit on the inliers, remove, repeat), largest plane first;
//  - estimate_floor: the floor plane of a sequence in its world frame and the
//    transform to a z-up world with the floor at z = 0 (the world convention
//    of docs/architecture.md and Pop-up SLAM Sec. III-C);
//  - gt_floor_mask / gt_plane_labels: per-pixel ground truth for a frame.
// All functions expect the standard camera (fy > 0): call
// to_standard_convention() (io/sequence.h) on ICL-NUIM first.
// Deterministic: the only randomness is a std::mt19937 seeded from options.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "popslam/core/error.h"
#include "popslam/geometry/camera.h"
#include "popslam/geometry/plane.h"
#include "popslam/geometry/se3.h"
#include "popslam/io/sequence.h"

namespace popslam {

struct RansacPlaneOptions {
  int seed = 1;
  double inlier_threshold = 0.03;  // m; ICL noisy depth and Kinect at 2-3 m
  int min_inliers = 800;
  int max_planes = 6;
  int iterations = 300;
  int stride = 2;               // depth input: use every stride-th pixel for fitting
  int max_score_points = 4000;  // hypotheses are scored on this many random points

  template <class V>
  void visit(V& v) {
    v("seed", seed, "random seed of the hypothesis sampler");
    v("inlier_threshold", inlier_threshold, "point-to-plane distance of an inlier [m]");
    v("min_inliers", min_inliers, "stop when the best plane has fewer inliers (among fitted points)");
    v("max_planes", max_planes, "maximum number of planes to extract");
    v("iterations", iterations, "RANSAC hypotheses per plane");
    v("stride", stride, "pixel subsampling of depth images for fitting (labels use every pixel)");
    v("max_score_points", max_score_points, "points sampled to score each hypothesis");
  }
  void check() const {
    if (!(inlier_threshold > 0)) throw Error("RansacPlaneOptions: inlier_threshold must be > 0");
    if (min_inliers < 3) throw Error("RansacPlaneOptions: min_inliers must be >= 3");
    if (max_planes < 1) throw Error("RansacPlaneOptions: max_planes must be >= 1");
    if (iterations < 1) throw Error("RansacPlaneOptions: iterations must be >= 1");
    if (stride < 1) throw Error("RansacPlaneOptions: stride must be >= 1");
    if (max_score_points < 10) throw Error("RansacPlaneOptions: max_score_points must be >= 10");
  }
};

struct FittedPlane {
  Plane plane;               // in the frame of the input points
  std::vector<int> inliers;  // indices into the input points (point input only)
  cv::Mat mask;              // CV_8U, 255 = inlier pixel (depth input only, full resolution)
  int num_inliers = 0;       // inliers among the fitted points
  double rms = 0;            // RMS point-to-plane distance of the inliers [m]
};

/// Sequential RANSAC on a point set; each point belongs to at most one plane
/// (the first that claims it). Planes are oriented with d >= 0, i.e. the
/// normal points towards the origin side (towards the camera for camera-frame
/// points).
std::vector<FittedPlane> fit_planes_ransac(const std::vector<Eigen::Vector3d>& points,
                                           const RansacPlaneOptions& opt = {});
/// The same on a CV_32F depth image (metres, 0 = missing) back-projected with
/// cam; planes in the camera frame, masks at full resolution.
std::vector<FittedPlane> fit_planes_ransac(const cv::Mat& depth, const Camera& cam,
                                           const RansacPlaneOptions& opt = {});

struct FloorOptions {
  // More, smaller planes than the per-frame default: ICL kt3 looks mostly at
  // walls and ceiling and the floor is only the 8th-10th largest plane.
  RansacPlaneOptions ransac{.min_inliers = 500, .max_planes = 12};
  int num_frames = 6;             // frames (evenly spaced, with depth and GT pose) fused
  double max_tilt_deg = 35;       // floor normal vs. the cameras' mean image-up direction
  double min_camera_height = 0.2;  // every camera must be this far above the floor [m]
  double merge_distance = 0.15;   // horizontal planes this close to the lowest one are the same floor [m]
  double min_ceiling_fraction = 0.05;  // of the fused points, for a level plane above the cameras to be the ceiling

  template <class V>
  void visit(V& v) {
    v("ransac", ransac, "plane fitting on the fused world points");
    v("num_frames", num_frames, "frames whose GT depth is fused");
    v("max_tilt_deg", max_tilt_deg, "max angle between floor normal and mean camera up [deg]");
    v("min_camera_height", min_camera_height, "min height of every GT camera above the floor [m]");
    v("merge_distance", merge_distance, "horizontal planes within this of the lowest form the floor [m]");
    v("min_ceiling_fraction", min_ceiling_fraction, "a level plane above every camera is the ceiling when it holds this fraction of the fused points");
  }
  void check() const {
    ransac.check();
    if (num_frames < 1) throw Error("FloorOptions: num_frames must be >= 1");
    if (!(max_tilt_deg > 0 && max_tilt_deg < 90)) throw Error("FloorOptions: max_tilt_deg must be in (0, 90)");
    if (!(min_camera_height >= 0)) throw Error("FloorOptions: min_camera_height must be >= 0");
    if (!(merge_distance >= 0)) throw Error("FloorOptions: merge_distance must be >= 0");
    if (!(min_ceiling_fraction > 0 && min_ceiling_fraction <= 1))
      throw Error("FloorOptions: min_ceiling_fraction must be in (0, 1]");
  }
};

struct FloorAlignment {
  Plane floor_world;      // in the dataset world; normal points up (towards the cameras)
  SE3 T_floor_world;      // dataset world -> z-up world, floor at z = 0 (no yaw change)
  int up_axis = 2;        // dataset world axis closest to up (0 x, 1 y, 2 z) ...
  int up_sign = 1;        // ... and its sign
  double axis_angle_deg = 0;  // angle between the floor normal and that axis
  int support = 0;        // fused points on the floor
  double rms = 0;         // RMS distance of those points [m]
  std::vector<double> camera_heights;  // per GT frame of the sequence, metres above the floor
  /// Height above the floor of the ceiling (a level RANSAC plane above every
  /// camera holding min_ceiling_fraction of the fused points); nullopt when
  /// the views show none.
  std::optional<double> ceiling_height;
};

/// Floor of a sequence: GT depth of num_frames frames is back-projected with
/// the GT poses into the world and fused; among the RANSAC planes, the
/// candidates have a normal within max_tilt_deg of the cameras' mean image-up
/// direction (-y of the standard camera: handheld and robot cameras are
/// roughly upright, which tells floor from ceiling without a world "up") and
/// every camera above them. The floor is the best-supported candidate within
/// merge_distance of the lowest one: noise and small pose errors across
/// frames thicken the fused floor, and sequential RANSAC can leave a thin
/// parallel slab of it just below the main plane; tables are higher.
/// Throws popslam::Error when the sequence has no usable frames or no floor.
FloorAlignment estimate_floor(const Sequence& seq, const Camera& cam, const FloorOptions& opt = {});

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
