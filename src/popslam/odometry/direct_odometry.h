#pragma once
// Semi-dense direct odometry with pop-up depth (Pop-up SLAM Sec. V-A, "Depth
// Enhanced LSD SLAM"; the tracking and keyframe handling of LSD-SLAM, Engel
// et al. ECCV 2014, written here from the papers):
//
//  - every frame is aligned to the current keyframe (photometric_alignment.h)
//    over its semi-dense pixels with a depth, coarse to fine, Huber weights,
//    an affine brightness term, each residual normalised by the variance its
//    pixel's depth sigma gives it; the prediction is constant velocity, and
//    "no motion since the last frame" when that fails;
//  - each tracked frame refines the keyframe's inverse depth by
//    small-baseline stereo (keyframe_depth.h);
//  - a new keyframe is asked for when the camera moved far against the
//    scene depth, turned, or the keyframe's pixels left the view; its depth
//    is the old keyframe's propagated and the new keyframe's pop-up depth
//    fused in by the paper's rules (1)/(2), which gives metric scale;
//  - tracking is lost when neither prediction aligns: the caller starts a
//    new keyframe from its pop-up alone.
#include <optional>
#include <string>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "popslam/geometry/camera.h"
#include "popslam/geometry/se3.h"
#include "popslam/odometry/keyframe_depth.h"
#include "popslam/odometry/photometric_alignment.h"

namespace popslam {

struct DirectOdometryOptions {
  PhotometricAlignmentOptions alignment = default_alignment();
  KeyframeDepthOptions depth;
  bool popup_depth = true;              // Depth Enhanced: the pop-up depth fused into each keyframe
  double popup_relative_sigma = 0.1;    // sigma_z / z of a pop-up depth without its own sigma
  int occlusion_filter_px = 1;          // a pop-up pixel takes the nearest depth within this radius [px]
  bool popup_everywhere = true;         // the alignment also uses pop-up depth where the keyframe has no estimate
  double missing_depth_factor = 0.0;    // semi-dense pixels the pop-up misses: this times the median depth ...
  double missing_relative_sigma = 1.0;  // ... with this relative sigma of the inverse depth (0 factor: left without)
  double plain_depth = 2.0;             // without pop-up depth: the first keyframe's constant depth [m]
  double plain_relative_sigma = 0.5;    // ... and its relative sigma
  bool stereo = true;                   // every tracked frame refines the keyframe's depth
  double keyframe_distance = 0.15;      // new keyframe: translation over the keyframe's median depth above this
  double keyframe_angle_deg = 12.0;     // ... or rotation above this [deg]
  double keyframe_min_overlap = 0.6;    // ... or fewer of the keyframe's points in the image than this fraction
  double max_frame_rotation_deg = 30.0; // a frame-to-frame rotation above this is a failed alignment [deg]

  static PhotometricAlignmentOptions default_alignment();

  template <class V>
  void visit(V& v) {
    v("alignment", alignment, "the frame-to-keyframe alignment (odometry/photometric_alignment.h)");
    v("depth", depth, "the keyframe's semi-dense inverse depth (odometry/keyframe_depth.h)");
    v("popup_depth", popup_depth, "Depth Enhanced (paper Sec. V-A): each keyframe's pop-up depth fused into its semi-dense depth; off: plain direct odometry from plain_depth (an ablation: no metric scale)");
    v("popup_relative_sigma", popup_relative_sigma, "sigma_z / z of a pop-up depth that comes without its own sigma");
    v("occlusion_filter_px", occlusion_filter_px, "each pop-up pixel takes the nearest depth within this radius: an image edge at an occluding boundary moves with the front surface, and half of its high-gradient pixels lie on the far side (0 = off)");
    v("popup_everywhere", popup_everywhere, "the alignment also uses the pop-up depth (and sigma) of pixels without a semi-dense estimate: thin edges alone leave the coarse pyramid levels nearly empty in a white room");
    v("missing_depth_factor", missing_depth_factor, "semi-dense pixels without pop-up depth (far walls, ceiling, clutter) start at this times the keyframe's median depth, with missing_relative_sigma: through the variance normalisation they constrain the rotation, which the near pop-up points alone confuse with a translation (0 = left without depth)");
    v("missing_relative_sigma", missing_relative_sigma, "the relative sigma of that start (of the inverse depth)");
    v("plain_depth", plain_depth, "popup_depth off: the first keyframe's constant depth [m]");
    v("plain_relative_sigma", plain_relative_sigma, "popup_depth off: its relative sigma");
    v("stereo", stereo, "every tracked frame refines the keyframe's depth by small-baseline stereo");
    v("keyframe_distance", keyframe_distance, "a new keyframe when the translation from the keyframe over its median depth exceeds this");
    v("keyframe_angle_deg", keyframe_angle_deg, "a new keyframe when the rotation from the keyframe exceeds this [deg]");
    v("keyframe_min_overlap", keyframe_min_overlap, "a new keyframe when fewer than this fraction of the keyframe's points project into the frame");
    v("max_frame_rotation_deg", max_frame_rotation_deg, "an alignment that turns the camera by more than this from the last frame has failed [deg]");
  }
  void check() const;
};

/// One frame tracked against the keyframe (value out).
struct FrameTrack {
  bool ok = false;             // aligned; else tracking is lost (T_cur_key: the prediction)
  SE3 T_cur_key;
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Zero();  // of T_cur_key (photometric_alignment.h)
  bool keyframe_needed = false;
  std::string reason;          // why a keyframe is needed or tracking failed (logs, stats)
  double overlap = 0;          // keyframe points in the image / the keyframe's points
  double inlier_fraction = 0, rms = 0;
  bool from_still = false;     // the constant-velocity prediction failed; "no motion" aligned
  DepthUpdateStats stereo;     // the keyframe depth's update by this frame
  double ms_align = 0, ms_depth = 0;
};

class DirectOdometry {
 public:
  /// cam must be standard (fy > 0, no distortion).
  DirectOdometry(const Camera& cam, const DirectOdometryOptions& opt);

  /// A new keyframe from gray (CV_8UC1). T_new_old: the old keyframe's pose in
  /// the new one (its tracked T_cur_key) to propagate the old depth; none:
  /// the first keyframe or a restart after loss. popup_depth / popup_sigma:
  /// CV_32F camera z / sigma [m] (0 = none; sigma may be empty), fused when
  /// options.popup_depth.
  void start_keyframe(const cv::Mat& gray, const cv::Mat& popup_depth, const cv::Mat& popup_sigma,
                      const std::optional<SE3>& T_new_old);
  /// Tracks gray against the keyframe (start_keyframe first).
  FrameTrack track(const cv::Mat& gray);

  bool has_keyframe() const { return has_keyframe_; }
  const KeyframeDepth& keyframe_depth() const { return depth_; }
  double median_depth() const { return median_depth_; }
  /// Bytes held for the keyframe (depth map, pyramids).
  std::size_t bytes() const;

 private:
  void set_reference_depth();

  Camera cam_;
  DirectOdometryOptions opt_;
  KeyframeDepth depth_;
  cv::Mat popup_z_, popup_sigma_;  // the keyframe's pop-up depth (occlusion-filtered) and sigma
  PhotometricAligner aligner_;
  bool has_keyframe_ = false;
  double median_depth_ = 1;
  SE3 T_last_key_;  // the last tracked frame
  SE3 velocity_;    // T_last_prev: the last frame-to-frame motion
};

}  // namespace popslam
