#pragma once
// Semi-dense inverse-depth map of a keyframe with a per-pixel variance
// (Pop-up SLAM Sec. V-A, "Depth Enhanced LSD SLAM"; LSD-SLAM's depth map
// estimation, Engel et al. ICCV 2013, written here from the papers):
//
//  - pixels with enough image gradient carry an inverse depth d and its
//    variance s2 (in 1/m and 1/m^2);
//  - small-baseline stereo on a later frame: the reference pattern (five
//    samples along the keyframe's epipolar line) is searched along the
//    epipolar segment of d +- 2 sigma in the new image; the match is
//    triangulated, its variance is the disparity error (geometric: the
//    epipolar line's misplacement against the gradient direction;
//    photometric: image noise against the gradient along the line) mapped
//    through d(disparity), and it is fused as a Gaussian;
//  - the pop-up depth and its variance (the paper's rules): (1) where a pixel
//    has no depth or its relative sigma exceeds replace_relative_sigma, the
//    pop-up's replaces it; (2) otherwise the two are fused as Gaussians;
//  - propagation to the next keyframe: each pixel moved with the relative
//    pose, its variance scaled by (d'/d)^4 plus a prediction noise, the
//    nearer of two pixels landing on one kept.
#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "popslam/geometry/camera.h"
#include "popslam/geometry/se3.h"

namespace popslam {

struct KeyframeDepthOptions {
  double min_gradient = 6.0;            // semi-dense: pixels with |grad I| at least this [grey levels / px]
  double photometric_sigma = 4.0;       // image noise of one sample, interpolation included [grey levels]
  double geometric_sigma_px = 0.5;      // misplacement of the epipolar line (pose error) [px]
  double min_epipolar_angle_cos = 0.3;  // |cos| of the angle between gradient and epipolar line, at least
  double min_inverse_depth = 0.05;      // search range without a prior: 20 m ...
  double max_inverse_depth = 4.0;       // ... to 0.25 m [1/m]
  double max_search_px = 64.0;          // longer epipolar segments are cut around the prior
  double max_ssd = 5 * 12.0 * 12.0;     // of the five samples, best match at most [grey levels^2]
  double ambiguity_ratio = 0.8;         // best SSD must be below this times the second best (2+ px away)
  double outlier_sigmas = 3.0;          // an observation farther from the prior than this (combined sigma) conflicts
  int conflicts_to_reset = 3;           // after this many conflicts the pixel restarts from the observation
  double replace_relative_sigma = 0.2;  // fusion rule (1): sigma_d / d above this takes the pop-up's depth
  double prediction_relative_sigma = 0.01;  // propagation adds this sigma_d / d [per keyframe]

  template <class V>
  void visit(V& v) {
    v("min_gradient", min_gradient, "semi-dense pixels: image gradient magnitude at least this [grey levels / px]");
    v("photometric_sigma", photometric_sigma, "image noise of one intensity sample [grey levels]");
    v("geometric_sigma_px", geometric_sigma_px, "misplacement of an epipolar line by the pose error [px]");
    v("min_epipolar_angle_cos", min_epipolar_angle_cos, "stereo only where |cos(gradient, epipolar line)| is at least this");
    v("min_inverse_depth", min_inverse_depth, "stereo search range without a prior, far end [1/m]");
    v("max_inverse_depth", max_inverse_depth, "stereo search range without a prior, near end [1/m]");
    v("max_search_px", max_search_px, "longer epipolar segments are cut around the prior [px]");
    v("max_ssd", max_ssd, "sum of squared differences of the five samples of an accepted match, at most [grey levels^2]");
    v("ambiguity_ratio", ambiguity_ratio, "the best match's SSD must be below this times the second best's (2+ px away)");
    v("outlier_sigmas", outlier_sigmas, "an observation farther from the estimate than this many combined sigmas conflicts with it");
    v("conflicts_to_reset", conflicts_to_reset, "after this many conflicts a pixel restarts from the observation");
    v("replace_relative_sigma", replace_relative_sigma, "fusion rule (1): a pixel without depth or with sigma_d / d above this takes the pop-up depth and its variance; otherwise rule (2) fuses them");
    v("prediction_relative_sigma", prediction_relative_sigma, "propagation to the next keyframe adds this sigma_d / d");
  }
  void check() const;
};

/// What one update did (pixel counts).
struct DepthUpdateStats {
  int candidates = 0;  // semi-dense pixels tried
  int fused = 0;       // observation fused with the estimate (or first estimate)
  int replaced = 0;    // fusion rule (1) or a reset after conflicts
  int conflicts = 0;   // observation far from the estimate
  int no_parallax = 0; // epipolar segment shorter than a pixel, or degenerate geometry
  int no_match = 0;    // no acceptable or unambiguous match
};

class KeyframeDepth {
 public:
  KeyframeDepth() = default;
  /// The semi-dense pixels of gray (CV_8UC1) without depth; cam must be
  /// standard (fy > 0, no distortion).
  KeyframeDepth(const Camera& cam, const cv::Mat& gray, const KeyframeDepthOptions& opt);

  /// Sets every semi-dense pixel (only_missing: those without an estimate)
  /// to depth z with relative sigma (the plain direct start: LSD-SLAM starts
  /// from random depth with a large variance).
  void set_constant(double z, double relative_sigma, bool only_missing = false);
  /// The pop-up depth (CV_32F camera z [m], 0 = none) and its sigma (CV_32F
  /// [m]; empty or 0: relative_sigma of the depth) by the paper's rules (1)/(2).
  DepthUpdateStats fuse_depth(const cv::Mat& depth, const cv::Mat& depth_sigma, double relative_sigma = 0.1);
  /// Small-baseline stereo with a later frame cur_gray at T_cur_key.
  DepthUpdateStats update(const cv::Mat& cur_gray, const SE3& T_cur_key);
  /// This map moved into a new keyframe at T_new_key (gray: the new
  /// keyframe's image, which decides its semi-dense pixels).
  KeyframeDepth propagate(const SE3& T_new_key, const cv::Mat& new_gray) const;

  /// Camera z [m] (CV_32F, 0 = no estimate).
  cv::Mat depth() const;
  /// Camera-z sigma [m] (CV_32F, 0 = no estimate), sigma_z = sigma_d / d^2.
  cv::Mat depth_sigma() const;
  const cv::Mat& inverse_depth() const { return idepth_; }  // CV_32F [1/m], 0 = none
  const cv::Mat& variance() const { return var_; }          // CV_32F [1/m^2], 0 = none
  const cv::Mat& semi_dense() const { return mask_; }        // CV_8U 255 = enough gradient
  int estimates() const;  // pixels with an inverse depth

 private:
  bool match(int x, int y, const cv::Mat& cur, const SE3& T_cur_key, double d_lo, double d_hi, double& d_obs,
             double& var_obs, DepthUpdateStats& st) const;
  void fuse_pixel(int x, int y, double d_obs, double var_obs, DepthUpdateStats& st);

  Camera cam_;
  KeyframeDepthOptions opt_;
  cv::Mat gray_;       // CV_32F
  cv::Mat gx_, gy_;    // CV_32F central differences
  cv::Mat mask_;       // CV_8U
  cv::Mat idepth_, var_;  // CV_32F
  cv::Mat conflicts_;  // CV_8U
};

}  // namespace popslam
