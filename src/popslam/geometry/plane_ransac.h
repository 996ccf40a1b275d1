#pragma once
// Sequential RANSAC plane fitting (3-point hypotheses, least-squares refit on
// the inliers, remove, repeat), largest plane first, on a point set or a
// depth image. Depth input expects the standard camera (fy > 0): call
// to_standard_convention() (io/sequence.h) on ICL-NUIM first.
// Deterministic: the only randomness is a std::mt19937 seeded from options.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "popslam/core/error.h"
#include "popslam/geometry/camera.h"
#include "popslam/geometry/plane.h"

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
    // A room has a handful of planes; each extra one costs a full RANSAC run.
    if (max_planes < 1 || max_planes > 100) throw Error("RansacPlaneOptions: max_planes must be in [1, 100]");
    // 100000 3-point hypotheses find a plane holding 3.6 % of the points with 99 % confidence
    // ((1 - 0.036^3)^100000 = 0.01); smaller planes are not worth the time.
    if (iterations < 1 || iterations > 100000) throw Error("RansacPlaneOptions: iterations must be in [1, 100000]");
    if (stride < 1) throw Error("RansacPlaneOptions: stride must be >= 1");
    // More than a 640x480 depth image's 307200 pixels: a sample, not the whole cloud.
    if (max_score_points < 10 || max_score_points > 1000000)
      throw Error("RansacPlaneOptions: max_score_points must be in [10, 1000000]");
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

}  // namespace popslam
