#pragma once
// The keyframes the SLAM keeps: each one's pose node, its plane
// measurements and their landmarks and factors, its features (for the
// odometry and loop closure), its pop-up support and dense samples (compact:
// a long run keeps thousands, keyframe_samples.h).
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "popslam/backend/plane_graph.h"
#include "popslam/geometry/se3.h"
#include "popslam/io/keyframe_edges.h"
#include "popslam/mapping/landmark_map.h"
#include "popslam/odometry/feature_odometry.h"
#include "popslam/pipeline/keyframe_samples.h"
#include "popslam/pipeline/keyframe_support.h"
#include "popslam/popup/popup_model.h"

namespace popslam {

struct Keyframe {
  Keyframe() = default;
  Keyframe(const Keyframe&) = default;
  Keyframe& operator=(const Keyframe&) = default;
  // cv::Mat's moves are not declared noexcept, so without these the store
  // (a std::vector) copied every keyframe's samples and features each time it
  // grew: both copies live at once, 90 of 159 MB of heap at 400 keyframes.
  Keyframe(Keyframe&&) noexcept = default;
  Keyframe& operator=(Keyframe&&) noexcept = default;

  PoseId pose = -1;
  double stamp = 0;
  std::string stem;
  std::vector<PoppedPlane> planes;  // measurements sent to the graph
  std::vector<int> landmark;        // per plane
  std::vector<FactorId> factor;     // per plane, -1 = no plane factor (wall by edge only)
  KeyframeSamples samples;          // the dense model's pixels of support (colours where cloud.ply takes them)
  FeatureFrame features;            // plane = index into planes (odometry.source = features)
  cv::Mat gray;                     // odometry.photometric: the image (newest keyframe only)
  std::optional<SE3> T_odom_cam;    // odometry.source = file
  KeyframeSupport support;          // landmark id per pixel of its pop-up
  std::vector<KeyframeEdge> edges;  // its selected ground-wall edges; plane = index into planes (-1: no kept wall)
  std::optional<SE3> T_world_cam_gt;  // for SlamStats::motion_error_vs_gt
  bool odometry = false;            // its motion from the previous keyframe came from an odometry (not the motion model)
  FactorId vp_prior = -1;           // its vanishing-point rotation prior (-1: none)
  Eigen::Matrix3d vp_R = Eigen::Matrix3d::Identity();  // that prior's R_world_cam
};

static_assert(std::is_nothrow_move_constructible_v<Keyframe>, "the store must move keyframes when it grows, not copy them");

using KeyframeStore = std::vector<Keyframe>;

/// A relative motion T_from_to (an odometry or loop factor) against the GT's
/// between the two frames: translation [m] and rotation [deg] errors;
/// nullopt without both GT poses. Judges a motion apart from the graph.
std::optional<std::pair<double, double>> motion_error_vs_gt(const SE3& T_from_to, const std::optional<SE3>& T_from_gt,
                                                            const std::optional<SE3>& T_to_gt);

/// Stores a keyframe's pop-up: its support (landmark id per pixel), every
/// step-th pixel of a kept plane as a dense sample (its colour from bgr when
/// keep_colour), and its features with the kept plane each lies on.
/// plane_of_model maps the model's plane indices to kf.planes (-1: not
/// kept); kf.landmark must be filled.
void store_popup(Keyframe& kf, const PopupModel& model, const std::vector<int>& plane_of_model, const cv::Mat& bgr,
                 int step, bool keep_colour, FeatureFrame&& features);

/// The selected edges of a pop-up (FrontEndResult::edges.edges, the
/// ground_edges pop_up was given), each with the kept plane popped from it:
/// plane_of_model maps the model's plane indices to kf.planes (-1: not kept).
std::vector<KeyframeEdge> selected_edges(const LineSegments& edges, const PopupModel& model,
                                         const std::vector<int>& plane_of_model);

/// The landmark map with its extents rebuilt from the keyframes' re-popped
/// polygons at the current poses (the first observations used predicted
/// poses), for the landmarks want[id] (all when want is null; the others keep
/// no polygon). Same ids and normal signs as map.
LandmarkMap rebuilt_extents(const LandmarkMap& map, const KeyframeStore& kfs, const std::vector<char>* want);

}  // namespace popslam
