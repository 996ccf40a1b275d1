#pragma once
// Metrics of a predicted (pop-up) depth map against ground-truth depth, as in
// Pop-up SLAM Table I: mean absolute depth error and the fraction of pixels
// within 0.1 m over the labelled plane pixels, the coverage of the image, and
// the normal error of predicted planes against planes fitted to GT depth.
#include <Eigen/Core>
#include <cstddef>
#include <opencv2/core.hpp>
#include <vector>

namespace popslam {

struct DepthErrorStats {
  std::size_t image_pixels = 0;  // pixels of the images seen
  std::size_t labelled = 0;      // pixels with a label in the evaluated set (coverage numerator)
  std::size_t compared = 0;      // labelled pixels with a predicted and a valid GT depth
  double sum_abs_error = 0;      // sum |z_pred - z_gt| over compared [m]
  std::size_t within = 0;        // compared pixels with |error| <= within_m

  double mean_abs_error() const { return compared ? sum_abs_error / compared : 0.0; }
  double fraction_within() const { return compared ? double(within) / compared : 0.0; }
  double coverage() const { return image_pixels ? double(labelled) / image_pixels : 0.0; }
  /// Pixel-weighted accumulation over frames.
  void add(const DepthErrorStats& o);
};

/// Compares depth_pred (CV_32F m, 0 = none) with depth_gt (CV_32F m, 0 =
/// missing) over the pixels whose label (CV_8U) is in eval_labels (e.g. {1, 2}
/// = ground and wall of geometry/plane_label.h). Sizes must match (throws
/// popslam::Error otherwise). Non-finite values count as missing.
DepthErrorStats depth_error_stats(const cv::Mat& depth_pred, const cv::Mat& labels, const cv::Mat& depth_gt,
                                  const std::vector<int>& eval_labels, double within_m = 0.1);

struct PlaneNormalMatch {
  int pred_index = -1;  // index into the predicted planes
  int gt_index = -1;    // index into the GT planes
  int overlap = 0;      // pixels where the predicted plane and the GT plane coincide
  int pred_pixels = 0;  // pixels of the predicted plane
  double angle_deg = 0; // angle between the normals (sign-invariant)
};

/// Matches each predicted plane (pixels where pred_index == k, CV_16S or
/// CV_32S, -1 = none) to the GT plane covering most of its pixels (gt_index,
/// same types) and measures the normal angle. Normals in the same frame.
/// The one matching rule of popup-eval and eval-planes: the best GT plane
/// must overlap at least min_overlap pixels and cover at least min_coverage
/// of the predicted plane's pixels (else it is not "its" plane: a popped
/// wall half over the floor says nothing about the wall's normal). Planes
/// failing only the coverage test are counted in *low_coverage (optional).
std::vector<PlaneNormalMatch> match_plane_normals(const cv::Mat& pred_index,
                                                  const std::vector<Eigen::Vector3d>& pred_normals,
                                                  const cv::Mat& gt_index,
                                                  const std::vector<Eigen::Vector3d>& gt_normals,
                                                  int min_overlap = 500, double min_coverage = 0.5,
                                                  int* low_coverage = nullptr);

}  // namespace popslam
