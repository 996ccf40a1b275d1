#pragma once
// Absolute pose from 3D-2D correspondences, robust to outliers: RANSAC over
// minimal 3-point samples (p3p.h) with local optimisation (LO-RANSAC). Every
// sample pose that reaches lo_candidate_ratio of the best consensus so far
// is refit by Gauss-Newton on its points within lo_factor * threshold_px and
// its inliers recounted at the refit pose, so the consensus set comes from a
// least-squares pose, not from three noisy points (a noisy minimal pose of
// a right sample can count fewer inliers than the best so far, so refining
// only new bests missed the consensus). A minimal sample costs a closed-form
// solve (EPnP on 5 points needs an SVD), and 3-point samples need fewer
// draws for the same confidence.
#include <Eigen/Core>
#include <vector>

#include "popslam/geometry/camera.h"
#include "popslam/geometry/se3.h"

namespace popslam {

struct PnpRansacOptions {
  double threshold_px = 3.0;  // inlier reprojection error
  int max_iterations = 200;
  double confidence = 0.999;  // stop when an all-inlier sample was drawn with this probability
  int local_refinements = 4;  // LM refit + recount rounds per new best model
  double lo_factor = 1.5;     // the refit uses the points within lo_factor * threshold_px
  double lo_candidate_ratio = 0.7;  // samples with this fraction of the best's inliers are refined too
  unsigned seed = 1;          // fixed: same input, same output
  // Minimal solver: Lambda Twist (p3p.h) or OpenCV's AP3P (cv::solveP3P,
  // 10x the cost per sample; kept to compare against).
  enum class MinimalSolver { lambda_twist, opencv_ap3p } minimal = MinimalSolver::lambda_twist;
};

struct PnpRansacResult {
  bool ok = false;
  SE3 T_cam_world;            // maps the 3D points into the camera
  std::vector<int> inliers;   // indices into the correspondences, ascending
  int iterations = 0;
};

/// X: points in the world (or a reference camera) frame; x: their pixels in
/// the camera (undistorted, cam's pinhole model).
PnpRansacResult pnp_ransac(const Camera& cam, const std::vector<Eigen::Vector3d>& X,
                           const std::vector<Eigen::Vector2d>& x, const PnpRansacOptions& opt);

}  // namespace popslam
