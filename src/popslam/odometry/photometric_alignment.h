#pragma once
// Direct (photometric) alignment of a reference keyframe to the current
// image: the reference pixels with a strong gradient and a depth (from the
// pop-up planes) are warped into the current image by T_cur_ref, and the pose
// minimises the robust intensity difference, coarse to fine over an image
// pyramid, with an affine brightness model (gain, offset) for auto-exposure.
// This is the tracking step of LSD-SLAM / DSO on pop-up depth instead of a
// stereo-estimated semi-dense depth; it needs no feature matches, so it can
// hold where ORB matching fails in low texture, but only within the basin of
// convergence of the initial pose (a few pixels at the coarsest level).
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "popslam/geometry/camera.h"
#include "popslam/geometry/se3.h"

namespace popslam {

struct PhotometricAlignmentOptions {
  int levels = 4;                // pyramid levels (each halves the image)
  int finest_level = 0;          // the last level aligned (0 = full resolution)
  int iterations = 30;           // Levenberg-Marquardt iterations per level (at most)
  double min_cost_decrease = 1e-4;  // a level stops after a step that lowers the cost by less than this fraction
  double min_gradient = 10.0;    // reference pixels: gradient magnitude at least this [grey levels / px]
  int max_points = 4000;         // per level, evenly subsampled
  double huber = 8.0;            // Huber threshold of the intensity residual [grey levels]
  double gain_prior = 1.0;       // per point, a 1 % gain change costs like this many grey levels
  double max_depth = 10.0;       // reference depths beyond this are not used [m]
  double min_inlier_fraction = 0.3;  // at the finest level, of the points that project into the image
  double max_rms = 12.0;         // at the finest level, of the inlier residuals [grey levels]
  double image_sigma = 4.0;      // with a reference depth sigma: image noise of one sample [grey levels]

  template <class V>
  void visit(V& v) {
    v("levels", levels, "pyramid levels (each halves the image)");
    v("finest_level", finest_level, "the last level aligned (0 = full resolution; 1 = half: 4x fewer pixels)");
    v("iterations", iterations, "Levenberg-Marquardt iterations per level (at most)");
    v("min_cost_decrease", min_cost_decrease, "a level stops after an accepted step that lowers the robust cost by less than this fraction (0 = only at iterations)");
    v("min_gradient", min_gradient, "reference pixels used: gradient magnitude at least this [grey levels / px]");
    v("max_points", max_points, "reference pixels per level, evenly subsampled");
    v("huber", huber, "Huber threshold of the intensity residual [grey levels]");
    v("gain_prior", gain_prior, "brightness gain prior: per point, a 1 % change of the gain costs like this many grey levels of residual");
    v("max_depth", max_depth, "reference depths beyond this are not used [m]");
    v("min_inlier_fraction", min_inlier_fraction, "the result is rejected when fewer of the projected points are within the Huber threshold");
    v("max_rms", max_rms, "the result is rejected when the inliers' RMS residual exceeds this [grey levels]");
    v("image_sigma", image_sigma, "with a reference depth sigma (direct odometry): image noise of one sample; a residual's variance is 2 image_sigma^2 + (dr/dz)^2 sigma_z^2 [grey levels]");
  }
  void check() const;
};

struct PhotometricAlignmentResult {
  bool ok = false;
  SE3 T_cur_ref;
  double gain = 1, offset = 0;  // I_cur ~ gain * I_ref + offset
  int points = 0;               // finest level aligned: points projecting into the image
  double inlier_fraction = 0;   // finest level: residual within the Huber threshold
  double rms = 0;               // finest level: RMS of the inlier residuals [grey levels]
  int iterations = 0;           // Levenberg-Marquardt iterations over all levels
  /// Information of T_cur_ref for a left perturbation exp(xi) T_cur_ref, xi =
  /// (rho, omega): the finest level's Gauss-Newton Hessian (Huber weights) at
  /// the estimate, gain and offset marginalised (Schur complement), over the
  /// inliers' residual variance (rms^2, at least 1 grey level^2).
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Zero();
};

/// The alignment with its image pyramids kept between calls: a caller that
/// aligns every keyframe reuses the buffers instead of allocating (and, on
/// Linux, page-faulting in) ~10 MB per call, which cost more than the
/// alignment itself (docs/experiments/photometric_alignment.md).
class PhotometricAligner {
 public:
  /// ref_gray, cur_gray: CV_8UC1 of the camera's size; ref_depth: CV_32F
  /// camera z of the reference pixels [m] (<= 0 or not finite: no depth).
  /// cam is used as a pinhole (undistorted images).
  PhotometricAlignmentResult align(const Camera& cam, const cv::Mat& ref_gray, const cv::Mat& ref_depth,
                                   const cv::Mat& cur_gray, const SE3& T_cur_ref_initial,
                                   const PhotometricAlignmentOptions& opt);

  /// Frame-to-keyframe tracking: the reference's pyramid (set_reference)
  /// and its points (set_reference_depth) are kept for many align_to calls.
  void set_reference(const Camera& cam, const cv::Mat& ref_gray, const PhotometricAlignmentOptions& opt);
  /// ref_depth_sigma (CV_32F camera-z sigma [m], empty: none) normalises each
  /// residual by its variance (PhotometricAlignmentOptions::image_sigma).
  void set_reference_depth(const cv::Mat& ref_depth, const cv::Mat& ref_depth_sigma = cv::Mat());
  PhotometricAlignmentResult align_to(const cv::Mat& cur_gray, const SE3& T_cur_ref_initial);
  /// Points of the finest level aligned (after set_reference_depth).
  int reference_points() const;

  struct Level {
    cv::Mat ref, cur, gx, gy, rgx, rgy, depth, sigma;  // CV_32F
    cv::Mat cur_ig;  // CV_32FC4: cur, gx, gy, 0 (one bilinear lookup for the three)
    double fx = 0, fy = 0, cx = 0, cy = 0;
  };
  struct RefPoint {
    Eigen::Vector3d P;  // reference camera frame
    double intensity;
    double sigma_z;     // of P.z() [m], 0 = exact
  };

 private:
  PhotometricAlignmentOptions opt_;
  std::vector<Level> levels_;
  int used_ = 0, finest_ = 0;    // levels built; the finest aligned
  std::vector<int> candidates_;  // reference pixels usable as points (one level at a time)
  std::vector<std::vector<RefPoint>> level_points_;
  Eigen::Matrix<double, Eigen::Dynamic, 8> Jw_;  // weighted Jacobian rows of one evaluation
  Eigen::VectorXd rw_;
};

/// One-off alignment (PhotometricAligner::align with fresh buffers).
PhotometricAlignmentResult align_photometric(const Camera& cam, const cv::Mat& ref_gray, const cv::Mat& ref_depth,
                                             const cv::Mat& cur_gray, const SE3& T_cur_ref_initial,
                                             const PhotometricAlignmentOptions& opt);

}  // namespace popslam
