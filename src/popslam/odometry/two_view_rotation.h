#pragma once
// The rotation between two views from their feature matches alone (the
// essential matrix, five-point RANSAC, and its decomposition): it needs no
// depth and no attitude, so it can judge an attitude estimate without
// sharing its errors (pipeline/start_confirmation.h). Needs a baseline: a
// pure rotation leaves the essential matrix undetermined and is refused by
// the parallax test.
#include <Eigen/Core>
#include <optional>
#include <vector>

#include <opencv2/core/types.hpp>

#include "popslam/geometry/camera.h"
#include "popslam/odometry/feature_odometry.h"

namespace popslam {

struct TwoViewRotationOptions {
  double ransac_px = 1.0;       // epipolar distance of an inlier [px]
  int min_inliers = 20;         // fewer leave the five-point solution poorly determined
  double min_parallax_deg = 1.0;  // median angle between the inliers' rays after derotation
};

struct TwoViewRotation {
  Eigen::Matrix3d R_b_a = Eigen::Matrix3d::Identity();  // X_b = R_b_a X_a + t
  int inliers = 0;
  double parallax_deg = 0;
};

/// matches: queryIdx into a, trainIdx into b. nullopt when too few inliers
/// or too little parallax.
std::optional<TwoViewRotation> two_view_rotation(const Camera& cam, const FeatureFrame& a, const FeatureFrame& b,
                                                 const std::vector<cv::DMatch>& matches,
                                                 const TwoViewRotationOptions& opt = {});

}  // namespace popslam
