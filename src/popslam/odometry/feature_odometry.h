#pragma once
// Keyframe-to-keyframe visual odometry with pop-up depth (popslam's
// replacement for the paper's constant-velocity motion model in Pop-up Plane
// SLAM; the paper's point-plane fusion uses LSD-SLAM for the same purpose).
//
// ORB features of the previous keyframe that fall on one of its pop-up planes
// get metric depth from that plane (ray-plane intersection, Sec. III-C eq. 3)
// at the previous keyframe's current pose estimate; matched to the current
// keyframe's ORB features, PnP + RANSAC gives T_prev_cur with metric scale.
// Low-texture scenes give few features: the estimate then reports ok = false
// and the caller keeps its motion model.
#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>
#include <opencv2/core/types.hpp>
#include <optional>
#include <string>
#include <vector>

#include "popslam/core/enum_names.h"
#include "popslam/geometry/camera.h"
#include "popslam/geometry/plane.h"
#include "popslam/geometry/se3.h"

namespace popslam {

/// The PnP RANSAC of the feature odometry (FeatureOdometryOptions::pnp).
enum class PnpMethod { kEpnp, kLoP3p, kLoAp3p };
constexpr std::array<EnumName<PnpMethod>, 3> enum_names(PnpMethod) {
  return {{{"epnp", PnpMethod::kEpnp}, {"lo-p3p", PnpMethod::kLoP3p}, {"lo-ap3p", PnpMethod::kLoAp3p}}};
}

struct FeatureOdometryOptions {
  int max_features = 1500;
  int pyramid_levels = 4;
  int fast_threshold = 3;
  double ratio = 0.8;
  int max_hamming = 64;
  double search_radius_px = 160.0;
  double ransac_reprojection_px = 3.0;
  int ransac_iterations = 200;
  PnpMethod pnp = PnpMethod::kLoP3p;
  int min_inliers = 15;
  double min_inlier_ratio = 0.3;
  double max_depth = 10.0;
  double max_translation = 1.0;
  double max_rotation_deg = 30.0;
  double sigma_translation = 0.03;
  double sigma_rotation_deg = 1.0;
  int reference_inliers = 100;
  int max_information_inliers = 200;
  double guided_radius_px = 6.0;
  double guided_ratio = 0.9;
  int guided_seed_inliers = 8;
  int guided_min_inliers = 25;
  double guided_min_inlier_ratio = 0.4;
  int guided_max_hamming = 64;
  int guided_rounds = 1;

  template <class V>
  void visit(V& v) {
    v("max_features", max_features, "ORB features per keyframe");
    v("pyramid_levels", pyramid_levels, "ORB pyramid levels (scale 1.2)");
    v("fast_threshold", fast_threshold, "FAST corner threshold of ORB (low: low-texture scenes)");
    v("ratio", ratio, "Lowe ratio test of the best to the second-best Hamming distance");
    v("max_hamming", max_hamming, "largest Hamming distance of a match [bits of 256]");
    v("search_radius_px", search_radius_px, "a feature is matched only to features within this image distance (0 = anywhere) [px]");
    v("ransac_reprojection_px", ransac_reprojection_px, "PnP RANSAC inlier threshold [px]");
    v("ransac_iterations", ransac_iterations, "PnP RANSAC iterations");
    v("pnp", pnp, "PnP RANSAC: lo-p3p (3-point Lambda Twist samples refit on their inliers, odometry/pnp_ransac.h) | lo-ap3p (the same with OpenCV's AP3P for the samples; slower) | epnp (OpenCV solvePnPRansac, 5-point EPnP samples; slower still)");
    v("min_inliers", min_inliers, "fewer PnP inliers: no estimate (the motion model is kept)");
    v("min_inlier_ratio", min_inlier_ratio, "fewer inliers than this fraction of the 3D-2D matches: no estimate");
    v("max_depth", max_depth, "features whose plane depth exceeds this are not used [m]");
    v("max_translation", max_translation, "a keyframe-to-keyframe motion larger than this is rejected as a wrong PnP solution [m]");
    v("max_rotation_deg", max_rotation_deg, "a keyframe-to-keyframe rotation larger than this is rejected [deg]");
    v("sigma_translation", sigma_translation, "odometry factor std, translation, at reference_inliers inliers [m]");
    v("sigma_rotation_deg", sigma_rotation_deg, "odometry factor std, rotation, at reference_inliers inliers [deg]");
    v("reference_inliers", reference_inliers, "the sigmas scale with sqrt(reference_inliers / inliers)");
    v("max_information_inliers", max_information_inliers, "... counting at most this many inliers: beyond it the error is the pop-up depth's and the previous pose's, not the matches' (0 = no limit)");
    v("guided_radius_px", guided_radius_px, "search by projection: from the PnP's pose (also a rejected consensus), every previous feature with depth is projected and matched to the current features within this radius; the pose is refit on those (0 = off) [px]");
    v("guided_ratio", guided_ratio, "... ratio test among the candidates within the radius");
    v("guided_seed_inliers", guided_seed_inliers, "... a RANSAC consensus needs this many inliers to seed the search");
    v("guided_min_inliers", guided_min_inliers, "... and the refit pose this many guided inliers to be taken");
    v("guided_min_inlier_ratio", guided_min_inlier_ratio, "... and at least this fraction of the matches by projection as inliers (a wrong pose finds matches spread over the radius)");
    v("guided_max_hamming", guided_max_hamming, "... largest Hamming distance of a match by projection [bits of 256]");
    v("guided_rounds", guided_rounds, "... match-and-refit rounds");
  }
  void check() const;
};

/// ORB keypoints and descriptors of one image, and per keypoint the index of
/// the plane it lies on (-1 = none), filled by the caller from the pop-up.
struct FeatureFrame {
  std::vector<cv::Point2f> points;  // keypoint positions (8 B; a cv::KeyPoint's size, angle, octave go unused)
  cv::Mat descriptors;              // CV_8U, one row per keypoint
  std::vector<int> plane;           // per keypoint
};

/// Detects ORB features (deterministic for the same image and options).
FeatureFrame extract_features(const cv::Mat& image, const FeatureOdometryOptions& opt);

/// Sets frame.plane from a pop-up plane index image (CV_16S, -1 = none).
void assign_planes(FeatureFrame& frame, const cv::Mat& plane_index);

struct OdometryEstimate {
  bool ok = false;
  SE3 T_prev_cur;     // relative pose, metric
  int matches = 0;    // descriptor matches that passed the ratio test
  int with_depth = 0; // of which the previous keypoint had a plane depth
  int inliers = 0;
  double rms_px = 0;  // reprojection RMS of the inliers
  int ransac_inliers = 0;  // consensus size found, also when rejected
  int guided_matches = 0;  // search by projection: matches found at the final round (0 = not run)
  bool guided = false;     // the pose is the guided refit
  std::string failure;     // why ok is false (empty when ok), for logs
  Eigen::Matrix<double, 6, 6> sqrt_info = Eigen::Matrix<double, 6, 6>::Zero();  // for Log(Z^-1 T_a^-1 T_b)
};

/// prev_depth: camera-z depth [m] per keypoint of prev (<= 0: unknown).
OdometryEstimate estimate_odometry(const Camera& cam, const FeatureFrame& prev, const std::vector<double>& prev_depth,
                                   const FeatureFrame& cur, const FeatureOdometryOptions& opt);
/// Same, on matches the caller already has (match_features, feature_matching.h).
OdometryEstimate estimate_odometry(const Camera& cam, const FeatureFrame& prev, const std::vector<double>& prev_depth,
                                   const FeatureFrame& cur, const std::vector<cv::DMatch>& matches,
                                   const FeatureOdometryOptions& opt);

/// How many matches a candidate rotation R_cur_prev explains: the largest
/// number within ransac_reprojection_px of their epipolar lines over
/// translation directions t from 2-match samples, given R (x_cur^T [t]x R
/// x_prev = 0 is linear in t). Needs no depth, so it can arbitrate between
/// rotation estimates (vanishing points vs motion model) where the pop-up
/// depth is missing or wrong. The signal is weak on low-texture images: on
/// TUM cabinet a rotation 20 deg off still keeps about 2/3 of the true
/// rotation's support (a yaw error is partly absorbed by a sideways
/// translation, the matches cluster on one object), so it only catches
/// gross errors.
int epipolar_support(const Camera& cam, const FeatureFrame& prev, const FeatureFrame& cur,
                     const std::vector<cv::DMatch>& matches, const Eigen::Matrix3d& R_cur_prev,
                     const FeatureOdometryOptions& opt);

/// Depth per keypoint from the plane it lies on: prev_planes_cam are the
/// previous keyframe's planes in its camera frame (at its current pose
/// estimate), indexed by FeatureFrame::plane.
std::vector<double> plane_depths(const Camera& cam, const FeatureFrame& frame, const std::vector<Plane>& planes_cam);

}  // namespace popslam
