#pragma once
// The keyframes the SLAM keeps: each one's pose node, its plane
// measurements and their landmarks and factors, its features (for the
// odometry and loop closure), its pop-up support and dense samples.
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "popslam/backend/plane_graph.h"
#include "popslam/io/keyframe_edges.h"
#include "popslam/geometry/se3.h"
#include "popslam/mapping/landmark_map.h"
#include "popslam/odometry/feature_odometry.h"
#include "popslam/pipeline/keyframe_support.h"
#include "popslam/popup/popup_model.h"

namespace popslam {

/// A sampled pop-up pixel of a keyframe, kept for the dense model.
struct PixelSample {
  std::uint16_t u, v;
  std::int32_t landmark;
  std::uint8_t b, g, r;
};

struct Keyframe {
  PoseId pose = -1;
  double stamp = 0;
  std::string stem;
  std::vector<PoppedPlane> planes;  // measurements sent to the graph
  std::vector<int> landmark;        // per plane
  std::vector<FactorId> factor;     // per plane, -1 = no plane factor (wall by edge only)
  std::vector<PixelSample> pixels;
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

using KeyframeStore = std::vector<Keyframe>;

/// A relative motion T_from_to (an odometry or loop factor) against the GT's
/// between the two frames: translation [m] and rotation [deg] errors;
/// nullopt without both GT poses. Judges a motion apart from the graph.
std::optional<std::pair<double, double>> motion_error_vs_gt(const SE3& T_from_to, const std::optional<SE3>& T_from_gt,
                                                            const std::optional<SE3>& T_to_gt);

/// Stores a keyframe's pop-up: its support (landmark id per pixel), every
/// step-th pixel of a kept plane as a dense sample (colour from bgr), and its
/// features with the kept plane each lies on. plane_of_model maps the model's
/// plane indices to kf.planes (-1: not kept); kf.landmark must be filled.
void store_popup(Keyframe& kf, const PopupModel& model, const std::vector<int>& plane_of_model, const cv::Mat& bgr,
                 int step, FeatureFrame&& features);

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
