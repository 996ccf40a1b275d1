#include "popslam/odometry/direct_odometry.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "popslam/core/error.h"
#include "popslam/core/order_statistics.h"
#include "popslam/core/timing.h"
#include "popslam/geometry/so3.h"

namespace popslam {

namespace {
constexpr double kDeg = M_PI / 180.0;

// The median of the positive depths of z (1 without any).
double median_positive(const cv::Mat& z) {
  std::vector<double> zs;
  for (int v = 0; v < z.rows; ++v) {
    const float* p = z.ptr<float>(v);
    for (int u = 0; u < z.cols; ++u)
      if (p[u] > 0) zs.push_back(p[u]);
  }
  return zs.empty() ? 1.0 : upper_median(zs);
}
}  // namespace

PhotometricAlignmentOptions DirectOdometryOptions::default_alignment() {
  PhotometricAlignmentOptions a;
  // Five levels: at 640x480 the coarsest is 40x30, whose basin (a few of its
  // pixels) holds a frame-to-frame motion of a fast hand-held camera at 10 Hz.
  a.levels = 5;
  // The keyframe's semi-dense pixels (keyframe_depth.h's min_gradient) are
  // the points; a stricter threshold here would drop those stereo refined.
  a.min_gradient = 6.0;
  return a;
}

void DirectOdometryOptions::check() const {
  alignment.check();
  depth.check();
  if (!(missing_depth_factor >= 0 && missing_depth_factor < 100)) throw Error("direct: missing_depth_factor must be in [0, 100)");
  if (!(missing_relative_sigma > 0 && missing_relative_sigma <= 1)) throw Error("direct: missing_relative_sigma must be in (0, 1]");
  if (occlusion_filter_px < 0 || occlusion_filter_px > 5) throw Error("direct: occlusion_filter_px must be in [0, 5]");
  if (!(popup_relative_sigma > 0 && popup_relative_sigma < 1)) throw Error("direct: popup_relative_sigma must be in (0, 1)");
  if (!(plain_depth > 0 && std::isfinite(plain_depth))) throw Error("direct: plain_depth must be > 0");
  if (!(plain_relative_sigma > 0 && plain_relative_sigma < 1)) throw Error("direct: plain_relative_sigma must be in (0, 1)");
  if (!(keyframe_distance > 0 && std::isfinite(keyframe_distance))) throw Error("direct: keyframe_distance must be > 0");
  if (!(keyframe_angle_deg > 0 && keyframe_angle_deg <= 180)) throw Error("direct: keyframe_angle_deg must be in (0, 180]");
  if (!(keyframe_min_overlap >= 0 && keyframe_min_overlap < 1)) throw Error("direct: keyframe_min_overlap must be in [0, 1)");
  if (!(max_frame_rotation_deg > 0 && max_frame_rotation_deg <= 180))
    throw Error("direct: max_frame_rotation_deg must be in (0, 180]");
}

DirectOdometry::DirectOdometry(const Camera& cam, const DirectOdometryOptions& opt) : cam_(cam), opt_(opt) {
  if (!cam.is_standard()) throw Error("DirectOdometry needs a standard camera (fy > 0, no distortion)");
  opt_.check();
}

void DirectOdometry::start_keyframe(const cv::Mat& gray, const cv::Mat& popup_depth, const cv::Mat& popup_sigma,
                                    const std::optional<SE3>& T_new_old) {
  if (gray.empty() || gray.type() != CV_8UC1 || gray.cols != cam_.width() || gray.rows != cam_.height())
    throw Error("DirectOdometry: an 8-bit grey image of the camera's size needed");
  const bool propagate = T_new_old && has_keyframe_ && T_new_old->all_finite();
  if (propagate) {
    depth_ = depth_.propagate(*T_new_old, gray);
    // The last tracked frame in the new keyframe (usually the new keyframe itself).
    T_last_key_ = T_last_key_ * T_new_old->inverse();
  } else {
    depth_ = KeyframeDepth(cam_, gray, opt_.depth);
    T_last_key_ = SE3();
    velocity_ = SE3();
  }
  const bool with_popup = opt_.popup_depth && !popup_depth.empty();
  if (with_popup) {
    // An image edge at an occluding boundary moves with the front surface,
    // but half of its high-gradient pixels lie on the far side: each pixel
    // takes the nearest depth around it (on the synthetic room this took the
    // alignment's error from 2-20 cm to 4-8 mm; docs/odometry.md).
    cv::Mat z = popup_depth;
    if (opt_.occlusion_filter_px > 0) {
      z = popup_depth.clone();
      z.setTo(std::numeric_limits<float>::max(), ~(popup_depth > 0));
      const int k = 2 * opt_.occlusion_filter_px + 1;
      cv::erode(z, z, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k)));
      z.setTo(0, z == std::numeric_limits<float>::max());
    }
    depth_.fuse_depth(z, popup_sigma, opt_.popup_relative_sigma);
    // The pop-up's depth also where the keyframe has no semi-dense estimate:
    // the alignment's coarse levels need more than the thin edges.
    popup_z_ = z;
    popup_sigma_.create(z.size(), CV_32F);
    for (int v = 0; v < z.rows; ++v) {
      const float* zp = z.ptr<float>(v);
      const float* sp = popup_sigma.empty() ? nullptr : popup_sigma.ptr<float>(v);
      float* o = popup_sigma_.ptr<float>(v);
      for (int u = 0; u < z.cols; ++u)
        o[u] = sp && sp[u] > 0 ? sp[u] : static_cast<float>(opt_.popup_relative_sigma) * zp[u];
    }
  } else {
    popup_z_ = cv::Mat();
    popup_sigma_ = cv::Mat();
  }
  // Plain direct odometry (or a pop-up without depth) starts from a constant
  // depth with a large sigma, as LSD-SLAM from a random one.
  if (!propagate && (!with_popup || depth_.estimates() == 0)) depth_.set_constant(opt_.plain_depth, opt_.plain_relative_sigma);
  // Edges the pop-up does not cover (far walls, the ceiling, clutter) get a
  // vague far depth: through the variance normalisation they constrain the
  // rotation, which near points alone confuse with a translation.
  if (opt_.missing_depth_factor > 0 && depth_.estimates() > 0)
    depth_.set_constant(opt_.missing_depth_factor * median_positive(depth_.depth()), opt_.missing_relative_sigma, true);
  aligner_.set_reference(cam_, gray, opt_.alignment);
  set_reference_depth();
  has_keyframe_ = true;
}

void DirectOdometry::set_reference_depth() {
  cv::Mat z = depth_.depth(), sigma = depth_.depth_sigma();
  if (opt_.popup_everywhere && !popup_z_.empty()) {
    const cv::Mat fill = (z <= 0) & (popup_z_ > 0);
    popup_z_.copyTo(z, fill);
    popup_sigma_.copyTo(sigma, fill);
  }
  aligner_.set_reference_depth(z, sigma);
  median_depth_ = median_positive(depth_.depth());
}

FrameTrack DirectOdometry::track(const cv::Mat& gray) {
  if (!has_keyframe_) throw Error("DirectOdometry::track before start_keyframe");
  FrameTrack ft;
  auto t0 = std::chrono::steady_clock::now();
  const SE3 T_pred = velocity_ * T_last_key_;
  PhotometricAlignmentResult res = aligner_.align_to(gray, T_pred);
  const auto turned_too_far = [&](const PhotometricAlignmentResult& r) {
    return rotation_angle_between(r.T_cur_ref.rotation(), T_last_key_.rotation()) > opt_.max_frame_rotation_deg * kDeg;
  };
  if (!res.ok || turned_too_far(res)) {
    // A sudden change of speed: from the last frame's pose.
    PhotometricAlignmentResult still = aligner_.align_to(gray, T_last_key_);
    if (still.ok && !turned_too_far(still)) {
      res = still;
      ft.from_still = true;
    }
  }
  ft.ms_align = ms_since(t0);
  ft.inlier_fraction = res.inlier_fraction;
  ft.rms = res.rms;
  // Of the points the keyframe has now (stereo adds some as frames come).
  const int ref_points = aligner_.reference_points();
  ft.overlap = ref_points > 0 ? static_cast<double>(res.points) / ref_points : 0;
  if (!res.ok || turned_too_far(res) || !res.T_cur_ref.all_finite()) {
    ft.T_cur_key = T_pred.all_finite() ? T_pred : T_last_key_;
    ft.reason = res.points < 100 ? "too few points in view" : "alignment failed";
    return ft;
  }
  ft.ok = true;
  ft.T_cur_key = res.T_cur_ref;
  ft.information = res.information;
  velocity_ = ft.T_cur_key * T_last_key_.inverse();
  T_last_key_ = ft.T_cur_key;

  if (opt_.stereo) {
    t0 = std::chrono::steady_clock::now();
    ft.stereo = depth_.update(gray, ft.T_cur_key);
    if (ft.stereo.fused + ft.stereo.replaced > 0) set_reference_depth();
    ft.ms_depth = ms_since(t0);
  }
  const SE3 T_key_cur = ft.T_cur_key.inverse();
  const double dist = T_key_cur.translation().norm() / median_depth_;
  const double angle = rotation_angle_between(ft.T_cur_key.rotation(), Eigen::Matrix3d::Identity());
  if (dist > opt_.keyframe_distance) {
    ft.keyframe_needed = true;
    ft.reason = "distance";
  } else if (angle > opt_.keyframe_angle_deg * kDeg) {
    ft.keyframe_needed = true;
    ft.reason = "rotation";
  } else if (ft.overlap < opt_.keyframe_min_overlap) {
    ft.keyframe_needed = true;
    ft.reason = "overlap";
  }
  return ft;
}

std::size_t DirectOdometry::bytes() const {
  // Inverse depth, variance, grey and two gradients (float), mask and
  // conflicts (byte); the aligner's pyramids: ~(4/3) x 9 float images.
  const std::size_t px = static_cast<std::size_t>(cam_.width()) * static_cast<std::size_t>(cam_.height());
  return px * (5 * sizeof(float) + 2) + px * 4 / 3 * 9 * sizeof(float);
}

}  // namespace popslam
