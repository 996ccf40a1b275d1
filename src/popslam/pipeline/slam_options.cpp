#include "popslam/core/option_checks.h"
#include "popslam/pipeline/slam_options.h"

#include <cmath>

#include "popslam/core/error.h"

namespace popslam {

namespace {
bool positive(double x) { return std::isfinite(x) && x > 0; }
}  // namespace

PopupOptions slam_popup_defaults() {
  PopupOptions p;
  // The SLAM does not use the per-pixel depth sigma (5 of the pop-up's 6 ms).
  p.compute_sigma = false;
  // Small walls stay: their ground edges still constrain the poses.
  p.min_wall_image_fraction = 0;
  p.top_line_min_overlap = 0.9;
  // A face's top is one graph variable for all its views, so every view must
  // cut at the same line (the top plate's top, not its lower edge).
  p.top_line_lip_band = 0.08;
  // Feet stay on the detected edge (a skirting's lower line moved the
  // cabinet maps the wrong way) and the edge refinement's reach stays 8 px:
  // docs/experiments/popup_in_slam.md.
  p.contact_drop_px = 0;
  p.refine_edge_px = 8;
  return p;
}

PlaneGraphOptions slam_backend_defaults() {
  PlaneGraphOptions b;
  // Walls popped up at the SLAM's own attitude estimate (0.8 deg median
  // gravity error on TUM cabinet), not a ground-truth one: a pitch sigma /
  // height of 0.02 instead of 0.01 (docs/experiments/back_end_noise.md).
  b.noise.offset_per_m2 = 0.02;
  return b;
}

void StartOptions::check() const {
  if (!positive(camera_height) || camera_height > 100) throw Error("start options: camera_height must be in (0, 100] m");
  if (!(min_floor_fraction >= 0 && min_floor_fraction < 1)) throw Error("start options: min_floor_fraction must be in [0, 1)");
  // More keyframes than this would hold a long prefix of a video in memory for a re-run.
  if (confirm_keyframes < 0 || confirm_keyframes > 50) throw Error("start options: confirm_keyframes must be in [0, 50]");
  if (!(confirm_gate_deg > 0 && confirm_gate_deg <= 90)) throw Error("start options: confirm_gate_deg must be in (0, 90]");
  if (!(restart_deg > 0 && restart_deg <= 90)) throw Error("start options: restart_deg must be in (0, 90]");
  if (max_restarts < 0 || max_restarts > 10) throw Error("start options: max_restarts must be in [0, 10]");
}

void MotionOptions::check() const {
  require_each("motion options",
               {{"sigma_translation", sigma_translation},
                {"first_motion_sigma_translation", first_motion_sigma_translation},
                {"sigma_rotation_deg", sigma_rotation_deg},
                {"first_pose_sigma_translation", first_pose_sigma_translation},
                {"first_pose_sigma_rotation_deg", first_pose_sigma_rotation_deg},
                {"ground_prior_sigma_deg", ground_prior_sigma_deg},
                {"ground_prior_sigma_offset", ground_prior_sigma_offset}},
               positive, "> 0");
  if (!(damping >= 0 && damping <= 1)) throw Error("motion options: damping must be in [0, 1]");
  if (!(height_prior_sigma >= 0 && std::isfinite(height_prior_sigma)))
    throw Error("motion options: height_prior_sigma must be >= 0");
}

void FileOdometryOptions::check() const {
  if (!positive(sigma_translation) || !positive(sigma_rotation_deg))
    throw Error("odometry.file options: the sigmas must be > 0");
}

void PhotometricFallbackOptions::check() const {
  if (!positive(max_rotation_change_deg) || !positive(sigma_translation) || !positive(sigma_rotation_deg))
    throw Error("odometry.photometric options: max_rotation_change_deg and the sigmas must be > 0");
  alignment.check();
}

void DirectSlamOptions::check() const {
  tracking.check();
  if (!positive(information_scale) || !positive(min_sigma_translation) || !positive(min_sigma_rotation_deg))
    throw Error("odometry.direct options: information_scale and the minimum sigmas must be > 0");
  if (!positive(hybrid_max_rotation_deg) || !positive(hybrid_max_translation) || !(hybrid_relative_translation >= 0))
    throw Error("odometry.direct options: the hybrid bounds must be > 0 (hybrid_relative_translation >= 0)");
}

void OdometryTestNoise::check() const {
  if (!(translation_m >= 0 && std::isfinite(translation_m)) || !(rotation_deg >= 0 && rotation_deg < 180))
    throw Error("odometry.test_noise options: translation_m must be >= 0, rotation_deg in [0, 180)");
}

void OdometryOptions::check() const {
  if (skip_keyframes < 0 || skip_keyframes > 5) throw Error("odometry options: skip_keyframes must be in [0, 5]");
  if (backward_rotation_min_inliers < 0)
    throw Error("odometry options: backward_rotation_min_inliers must be >= 0");
  file.check();
  photometric.check();
  features.check();
  direct.check();
  test_noise.check();
}

void ManhattanOptions::check() const {
  if (!(attitude_sigma_deg >= 0)) throw Error("manhattan options: attitude_sigma_deg must be >= 0");
  if (!(attitude_gate_deg > 0)) throw Error("manhattan options: attitude_gate_deg must be > 0");
  if (!(rotation_sigma_deg >= 0)) throw Error("manhattan options: rotation_sigma_deg must be >= 0");
  if (!(rotation_agree_deg > 0 && rotation_agree_deg < 45))
    throw Error("manhattan options: rotation_agree_deg must be in (0, 45)");
  if (!(rotation_gate_deg > 0 && rotation_gate_deg < 45))
    throw Error("manhattan options: rotation_gate_deg must be in (0, 45)");
  if (rotation_min_horizontal < 0) throw Error("manhattan options: rotation_min_horizontal must be >= 0");
  if (rotation_far_min_segments < 0) throw Error("manhattan options: rotation_far_min_segments must be >= 0");
  vanishing_points.check();
}

void LoopClosureOptions::check() const {
  if (min_inliers < 1) throw Error("loop_closure options: min_inliers must be >= 1");
  // Each candidate is a full match + PnP per keyframe; more than 100 nearby places is no loop.
  if (candidates < 1 || candidates > 100) throw Error("loop_closure options: candidates must be in [1, 100]");
  if (!(ratio > 0 && ratio <= 1)) throw Error("loop_closure options: ratio must be in (0, 1]");
  if (!positive(max_distance) || !positive(max_correction) || !(min_path >= 0 && std::isfinite(min_path)) ||
      !(max_angle_deg > 0 && max_angle_deg <= 180))
    throw Error(
        "loop_closure options: max_distance and max_correction must be > 0, min_path >= 0, max_angle_deg in (0, "
        "180]");
  if (!(min_score > 0 && std::isfinite(min_score)))
    throw Error("loop_closure options: min_score must be > 0 (normalised scores may exceed 1)");
  if (min_gap_keyframes < 1) throw Error("loop_closure options: min_gap_keyframes must be >= 1");
  // The streak is counted over consecutive keyframes; beyond 100 no loop would ever be verified.
  if (consistency < 1 || consistency > 100) throw Error("loop_closure options: consistency must be in [1, 100]");
  if (appearance_min_inliers < 1) throw Error("loop_closure options: appearance_min_inliers must be >= 1");
  if (!positive(appearance_max_rms_px)) throw Error("loop_closure options: appearance_max_rms_px must be > 0");
  if (!(appearance_max_rotation_deg > 0 && appearance_max_rotation_deg <= 180))
    throw Error("loop_closure options: appearance_max_rotation_deg must be in (0, 180]");
  merge.check();
}

void PlaneMergeOptions::check() const {
  if (keyframes < 0) throw Error("loop_closure.merge options: keyframes must be >= 0");
  if (!(max_angle_deg > 0 && max_angle_deg < 90)) throw Error("loop_closure.merge options: max_angle_deg must be in (0, 90)");
  if (!positive(max_offset)) throw Error("loop_closure.merge options: max_offset must be > 0");
  if (!(min_overlap >= 0 && std::isfinite(min_overlap))) throw Error("loop_closure.merge options: min_overlap must be >= 0");
}

void WallOptions::check() const {
  if (!(edge_sigma_px > 0) || !(vertical_sigma_deg > 0))
    throw Error("walls options: edge_sigma_px and vertical_sigma_deg must be > 0");
  if (!(min_view_angle_deg >= 0 && min_view_angle_deg < 90))
    throw Error("walls options: min_view_angle_deg must be in [0, 90)");
}

void TopEdgeOptions::check() const {
  if (!positive(agree)) throw Error("top_edges options: agree must be > 0");
}

void OptimisationOptions::check() const {
  if (batch_every < 1) throw Error("optimisation options: batch_every must be >= 1");
  // Each round is a re-pop-up of every keyframe and a batch solve; the map settles in a few, and
  // 1000 bounds finish() (2e9 would run for ever).
  if (final_iterations < 1 || final_iterations > 1000)
    throw Error("optimisation options: final_iterations must be in [1, 1000]");
}

void SlamOptions::check() const {
  start.check();
  odometry.check();
  manhattan.check();
  loop_closure.check();
  walls.check();
  top_edges.check();
  optimisation.check();
  motion.check();
  segment.check();
  lines.check();
  edges.check();
  popup.check();
  association.check();
  backend.check();
}

}  // namespace popslam
