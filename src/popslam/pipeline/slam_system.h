#pragma once
// Pop-up Plane SLAM over a sequence of keyframes (Pop-up SLAM Sec. IV):
//
//  per keyframe k (process):
//   1. ground mask (segment/), line segments and ground-wall edges (lines/);
//   2. pose prediction: feature odometry against the previous keyframe (ORB
//      + PnP on its pop-up depth, direct/feature_odometry.h) when it
//      succeeds, else constant velocity on the optimised keyframe poses,
//      T_k = T_{k-1} (T_{k-2}^-1 T_{k-1}) (k = 0: the initial pose, k = 1: T_0),
//      roll and pitch kept at T_{k-1}'s unless motion.attitude_velocity
//      (odometry = file: the relative motion of an external odometry);
//      then the rotation from the Manhattan vanishing points, which also
//      enters the graph as a rotation prior (vp_rotation_sigma_deg; a
//      disagreement with the prediction is arbitrated by the feature
//      matches, direct/feature_odometry.h epipolar_support);
//   3. pop-up (Sec. III-C) at the predicted pose: ground + good walls;
//   4. data association (Sec. IV-C, mapping/plane_association.h);
//   5. factor graph (backend/): pose node, odometry factor (features or
//      constant velocity), ground-edge factors of the walls,
//      plane measurement factors (noise grows with the camera-plane distance),
//      a weak prior holding the camera height at the first keyframe's
//      (motion.height_prior_sigma: the pop-up's scale is the camera height,
//      which nothing else observes once the walls in view are new),
//      new landmarks from pi_w = T^-T pi_c; a prior on the first pose and on
//      the ground landmark (z = 0) fix the gauge;
//   6. optimisation (incremental; a batch solve every batch_every keyframes);
//   7. re-pop-up (Sec. IV-B): every stored measurement is recomputed from its
//      2D ground edge at the optimised pose and replaces its factor's value.
//  finish(): re-pop-up + batch solves to convergence, final map and outputs.
//
// Start (k = 0): the ground-truth pose of the first frame (init = "gt"; gives
// metric scale and the world frame of the ground truth), or roll/pitch from
// the vertical vanishing point plus camera_height (init = "vp"; yaw = 0, x = y
// = 0), falling back to a level camera when there are too few vertical lines.
//
// Bad input: a keyframe without ground or planes is propagated by the motion
// model (its pose still enters the graph through the odometry factor); an
// optimisation that yields non-finite values is rolled back; nothing NaN
// reaches the outputs. Deterministic: same input, same output.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "popslam/backend/plane_graph.h"
#include "popslam/backend/plane_noise.h"
#include "popslam/direct/feature_odometry.h"
#include "popslam/direct/photometric_alignment.h"
#include "popslam/geometry/camera.h"
#include "popslam/io/trajectory.h"
#include "popslam/lines/edge_selection.h"
#include "popslam/lines/line_detector.h"
#include "popslam/mapping/landmark_map.h"
#include "popslam/mapping/plane_association.h"
#include "popslam/pipeline/keyframe_support.h"
#include "popslam/pipeline/outputs.h"
#include "popslam/pipeline/slam_stats.h"
#include "popslam/popup/popup_options.h"
#include "popslam/popup/vanishing_points.h"
#include "popslam/segment/ground_segmenter.h"

namespace popslam {

/// Motion model: the odometry factor between consecutive keyframes carries
/// the constant-velocity prediction with these standard deviations.
struct MotionOptions {
  // The constant-velocity prediction's error against the GT motion on TUM
  // cabinet: 0.11 m RMS (3D) per keyframe, 0.17 m at every 2nd keyframe,
  // i.e. 0.07-0.10 m per axis; 0.3 let one far wall's pop-up move a pose
  // by 0.3 m. slam_figures --wide, 0.3 / 0.15 / 0.1: real mean ATE 13.2 /
  // 12.6 / 12.9 %, synthetic 3.9 / 3.8 / 3.9 %; 0.15 with 0.3 at the second
  // keyframe (no velocity yet): 12.5 / 3.7 %.
  double sigma_translation = 0.15;
  double first_motion_sigma_translation = 0.3;
  double sigma_rotation_deg = 10.0;
  double first_pose_sigma_translation = 0.001;
  double first_pose_sigma_rotation_deg = 0.05;
  double ground_prior_sigma_deg = 0.05;
  double ground_prior_sigma_offset = 0.001;
  double damping = 1.0;
  bool attitude_velocity = false;
  double height_prior_sigma = 0.1;
  bool ground_measurement = true;

  template <class V>
  void visit(V& v) {
    v("sigma_translation", sigma_translation, "std of the constant-velocity odometry factor, translation [m per keyframe]");
    v("first_motion_sigma_translation", first_motion_sigma_translation, "the same at the second keyframe, where no velocity is known yet (the factor says: no motion) [m]");
    v("sigma_rotation_deg", sigma_rotation_deg, "std of the constant-velocity odometry factor, rotation [deg per keyframe]");
    v("first_pose_sigma_translation", first_pose_sigma_translation, "std of the prior on the first pose, translation [m]");
    v("first_pose_sigma_rotation_deg", first_pose_sigma_rotation_deg, "std of the prior on the first pose, rotation [deg]");
    v("ground_prior_sigma_deg", ground_prior_sigma_deg, "std of the prior tying the ground landmark normal to world up [deg]");
    v("ground_prior_sigma_offset", ground_prior_sigma_offset, "std of the prior tying the ground landmark to z = 0 [m]");
    v("attitude_velocity", attitude_velocity, "extrapolate the roll/pitch rate too (false: the prediction keeps the last keyframe's roll and pitch, with the constant-velocity heading and translation)");
    v("height_prior_sigma", height_prior_sigma, "std of a prior holding every keyframe's camera height at the first keyframe's (a camera carried or driven at a roughly constant height) [m] (0 = off)");
    v("ground_measurement", ground_measurement, "add the pop-up ground plane as a measurement of every keyframe (the paper; it is popped up at the pose estimate itself, so it holds roll, pitch and height where they are)");
    v("damping", damping, "fraction of the last keyframe motion predicted for the next (1 = constant velocity, 0 = constant pose)");
  }
  void check() const;
};

struct SlamOptions {
  std::string init = "vp";
  int keyframe_every = 10;
  double camera_height = 1.0;
  int batch_every = 5;
  int final_iterations = 3;
  int cloud_step = 4;
  double vp_attitude_sigma_deg = 0.0;
  double vp_gate_deg = 5.0;
  double vp_rotation_sigma_deg = 1.0;
  double vp_rotation_gate_deg = 30.0;
  double vp_rotation_agree_deg = 5.0;
  int vp_rotation_far_min_segments = 2;
  bool vp_up_from_prediction = true;
  bool manhattan_vertical_is_world_up = true;
  int vp_rotation_min_horizontal = 4;
  double min_wall_view_angle_deg = 10.0;
  std::string odometry = "features";
  std::string wall_factor = "both";
  double odometry_file_sigma_translation = 0.02;
  double odometry_file_sigma_rotation_deg = 0.5;
  bool odometry_file_height_prior = false;
  std::string odometry_depth = "keyframe";
  bool odometry_map_depth_fallback = true;
  int odometry_skip_keyframes = 1;
  bool loop_closure = true;
  double loop_min_path = 2.0;
  double loop_max_distance = 1.0;
  double loop_max_angle_deg = 30.0;
  int loop_candidates = 2;
  int loop_min_inliers = 25;
  double loop_ratio = 0.9;
  double loop_max_correction = 0.15;
  int backward_rotation_min_inliers = 100;
  bool backward_rotation_drops_vp = true;
  bool photometric_fallback = false;
  double photometric_max_rotation_change_deg = 1.5;
  double photometric_sigma_translation = 0.03;
  double photometric_sigma_rotation_deg = 1.0;
  double edge_sigma_px = 20.0;
  bool top_edge_factors = true;
  double top_edge_agree = 0.25;
  bool top_edge_confirm = true;
  bool top_edge_shared = true;
  double wall_vertical_sigma_deg = 1.0;
  VanishingPointOptions manhattan;
  std::string cloud_color = "label";
  std::string depth_output = "keyframe";
  bool object_tops = true;
  bool odometry_object_tops = true;
  bool use_masks_when_given = true;
  SegmentOptions segment;
  LineDetectorOptions lines;
  EdgeSelectionOptions edges;
  // The SLAM does not use the per-pixel depth sigma (5 of the pop-up's 6 ms).
  PopupOptions popup = [] {
    PopupOptions p;
    p.compute_sigma = false;
    // Small walls stay: their ground edges still constrain the poses
    // (with the single-image default of 0.008, cabinet every frame went
    // 4.0 -> 12.0 % of the path, every 2nd 2.5 -> 9.2 %).
    p.min_wall_image_fraction = 0;
    // The single-image 0.8 moved the real runs' ATE (cabinet every frame
    // 4.0 -> 5.6 %, mean of the ten 15.2 -> 15.8 %) and their map depth
    // (cabinet 12.0 -> 12.4 cm); synthetic map depth improved (office 8.0
    // -> 6.5 cm).
    p.top_line_min_overlap = 0.9;
    // A face's top is one graph variable for all its views, so every view
    // must cut at the same line: frontal views of the TUM cabinet cut at its
    // top plate's lower edge (0.485 m at the GT pose, keyframes 15-17)
    // where the others cut at its top (0.557 m), and those top factors
    // lifted the camera 0.1 m (map depth every frame 8.3 -> 7.5 cm).
    p.top_line_lip_band = 0.08;
    // Feet moved onto a skirting's lower line (the single-image default of
    // 10 px): ICL every frame 13.0 -> 12.7 %, map 0.89 -> 0.83 m, held-out
    // synthetic 5.37 -> 4.82 %, but TUM cabinet every frame from frames 0-3
    // ATE 0.9 / 0.8 / 0.8 / 0.9 -> 1.1 / 1.0 / 1.0 / 1.0 % and maps 6.3 /
    // 6.1 / 6.2 / 6.4 -> 6.6 / 6.6 / 7.2 / 7.6 cm (session 18).
    p.contact_drop_px = 0;
    // The edge refinement's reach stays at 8 px in the SLAM (the
    // single-image default became 12 in session 19; measured in the SLAM:
    // docs/backend.md "Tried in session 19").
    p.refine_edge_px = 8;
    return p;
  }();
  AssociationOptions association;
  PlaneGraphOptions backend;
  // The SLAM pops walls up at its own attitude estimate, held by the
  // vanishing points (gravity error 0.8 deg median on TUM cabinet,
  // popup-eval), not at a ground-truth one: a pitch sigma / height of
  // 0.02 (1.1 deg at 1 m) instead of the back end's 0.01. Measured with
  // slam_figures --wide, 0.01 / 0.015 / 0.02 / 0.03: real mean ATE 14.7 /
  // 14.1 / 13.2 / 13.6 %, synthetic 4.0 / 3.9 / 3.9 / 4.1 %.
  PlaneNoiseOptions plane_noise = [] {
    PlaneNoiseOptions n;
    n.offset_per_m2 = 0.02;
    return n;
  }();
  MotionOptions motion;
  FeatureOdometryOptions features;
  PhotometricAlignmentOptions photometric;

  template <class V>
  void visit(V& v) {
    v("init", init, "first pose: gt (first ground-truth pose, metric) | vp (vertical vanishing point + camera_height)");
    v("keyframe_every", keyframe_every, "process every N-th input frame as a keyframe (paper: 10 at 30 Hz)");
    v("camera_height", camera_height, "camera height above the floor for init = vp [m] (sets the map scale)");
    v("batch_every", batch_every, "batch optimisation every this many keyframes (incremental otherwise)");
    v("final_iterations", final_iterations, "re-pop-up + batch solve rounds in finish()");
    v("cloud_step", cloud_step, "cloud.ply keeps every cloud_step-th pixel in x and y");
    v("vp_attitude_sigma_deg", vp_attitude_sigma_deg, "roll/pitch from vanishing points at every keyframe: corrects the prediction and adds a prior with this std [deg] (0 = off, as the paper)");
    v("manhattan", manhattan, "Manhattan vanishing points (popup/): world up for init = vp and the attitude prior");
    v("vp_rotation_sigma_deg", vp_rotation_sigma_deg, "full camera rotation from the Manhattan vanishing points at every keyframe (yaw up to the 90 deg symmetry, resolved by the prediction): corrects the prediction and adds a rotation prior with this std [deg] (0 = off, as the paper); assumes a Manhattan scene");
    v("vp_rotation_gate_deg", vp_rotation_gate_deg, "ignore a vanishing-point rotation farther than this from the prediction [deg] (< 45: the 90 deg symmetry stays resolved)");
    v("vp_up_from_prediction", vp_up_from_prediction, "after the first keyframe the Manhattan vertical is the axis nearest the predicted up (within manhattan.max_tilt_deg of it) rather than nearest the image's -y: a camera looking down by ~45 deg otherwise swaps up and forward");
    v("manhattan_vertical_is_world_up", manhattan_vertical_is_world_up, "the Manhattan frame's vertical is the world's z (the floor normal): only its yaw is estimated, so one image's vanishing-point tilt does not tilt every later keyframe's rotation prior");
    v("vp_rotation_far_min_segments", vp_rotation_far_min_segments, "a vanishing-point rotation farther than vp_rotation_agree_deg from the prediction needs this many segments on each of its three axes (0 = off)");
    v("vp_rotation_agree_deg", vp_rotation_agree_deg, "a vanishing-point rotation this close to the prediction is taken; a farther one (up to vp_rotation_gate_deg) only if it explains at least half as many feature matches as the prediction (epipolar support, direct/feature_odometry.h) [deg]");
    v("vp_rotation_min_horizontal", vp_rotation_min_horizontal, "segments needed on the horizontal vanishing points for the yaw to count");
    v("vp_gate_deg", vp_gate_deg, "ignore a vanishing-point attitude farther than this from the prediction [deg]");
    v("min_wall_view_angle_deg", min_wall_view_angle_deg, "drop a wall seen at a smaller angle than this between the line of sight to its centre and the wall [deg] (edge-on pop-ups are ill-conditioned; 0 = keep all)");
    v("odometry", odometry, "keyframe-to-keyframe motion: features (ORB + PnP on the previous keyframe's pop-up depth, direct/; falls back to the motion model), constant_velocity (the paper's Pop-up Plane SLAM) or file (relative motions of a metric external odometry, `popslam run --odometry FILE`; the motion model where it has no pose)");
    v("odometry_file_sigma_translation", odometry_file_sigma_translation, "odometry = file: std of a keyframe-to-keyframe translation [m]");
    v("odometry_file_sigma_rotation_deg", odometry_file_sigma_rotation_deg, "odometry = file: std of a keyframe-to-keyframe rotation [deg]");
    v("odometry_file_height_prior", odometry_file_height_prior, "odometry = file: keep motion.height_prior_sigma (off: a metric external odometry carries the camera height, and the prior to the first keyframe's height fights a hand-held camera's real height changes)");
    v("odometry_map_depth_fallback", odometry_map_depth_fallback, "odometry = features: where too few matches have depth on the previous keyframe's own pop-up planes (fewer than features.min_inliers), its other features get depth from the map's landmarks at its pose and the odometry is tried again");
    v("backward_rotation_min_inliers", backward_rotation_min_inliers, "odometry = features: where the previous keyframe's motion came from the motion model, its features PnP-ed on this keyframe's pop-up (the same matches, after the solve); with this many inliers and the previous keyframe's rotation farther than vp_rotation_agree_deg from its estimate, a rotation-only factor between the two (the previous pose was popped up at a wrong attitude) (0 = off)");
    v("backward_rotation_drops_vp", backward_rotation_drops_vp, "where such a rotation factor is added and the previous keyframe's own vanishing-point rotation prior is farther than vp_rotation_agree_deg from the backward PnP's rotation, that prior is taken out of the graph (it held the wrong attitude)");
    v("odometry_skip_keyframes", odometry_skip_keyframes, "odometry = features: also the feature odometry from this many keyframes before the previous one, each a further factor where it succeeds and its rotation agrees with the prediction within vp_rotation_agree_deg (0 = off)");
    v("loop_closure", loop_closure, "odometry = features: loop closure by proximity: a keyframe whose predicted pose is near an older keyframe's estimate (loop_*) runs the feature odometry against that keyframe's features and pop-up depth; where it agrees with the prediction it is one more odometry factor, and the graph is solved in batch (keeps every keyframe's features)");
    v("loop_min_path", loop_min_path, "loop candidates lie at least this far back along the estimated path (a camera hovering over one spot, as ICL kt3's 0.3 m, revisits without closing a loop) [m]");
    v("loop_max_distance", loop_max_distance, "... their camera centre within this distance of the predicted one [m]");
    v("loop_max_angle_deg", loop_max_angle_deg, "... and their optical axis within this angle of the predicted one [deg]");
    v("loop_candidates", loop_candidates, "the nearest this many candidates are tried per keyframe");
    v("loop_ratio", loop_ratio, "the ratio test of a loop's descriptor matches (features.ratio between consecutive keyframes): across a loop's change of viewpoint the second-best match is close more often");
    v("loop_min_inliers", loop_min_inliers, "a loop odometry needs this many PnP inliers (and features.min_inliers)");
    v("loop_max_correction", loop_max_correction, "... and must put the camera within this fraction of the path since the candidate from the prediction (the drift grows with the path; rotation within vp_rotation_agree_deg)");
    v("odometry_depth", odometry_depth, "odometry = features: the previous keyframe's features get depth from its own re-popped planes (keyframe) or from the landmarks those planes were associated with (landmarks)");
    v("photometric_fallback", photometric_fallback, "odometry = features: where the feature odometry fails, align the previous keyframe's image and pop-up depth to this image directly (direct/photometric_alignment.h), from the prediction");
    v("photometric_max_rotation_change_deg", photometric_max_rotation_change_deg, "the direct alignment is used only if its rotation stays this close to the predicted one (the vanishing points' when they gave it) [deg]");
    v("photometric_sigma_translation", photometric_sigma_translation, "odometry factor std of a direct alignment, translation [m]");
    v("photometric_sigma_rotation_deg", photometric_sigma_rotation_deg, "odometry factor std of a direct alignment, rotation [deg]");
    v("photometric", photometric, "direct alignment of photometric_fallback (direct/)");
    v("wall_factor", wall_factor, "how a wall measurement enters the graph: plane (the pop-up plane, as the paper), edge (its ground edge reprojected, backend/ground_edge_factor.h, with a vertical prior) or both");
    v("edge_sigma_px", edge_sigma_px, "std of a ground-edge endpoint's distance to the projected wall-floor line [px]");
    v("top_edge_factors", top_edge_factors, "a wall cut at an object's top also measures the top line (PlaneGraph::add_top_edge, sigma edge_sigma_px): the landmark's top height is estimated with the poses, and foot and top together hold the camera height relative to the object");
    v("top_edge_agree", top_edge_agree, "a top measured more than this fraction away from the landmark's estimate is another line (a drawer, the far top edge): no factor");
    v("top_edge_confirm", top_edge_confirm, "a landmark's first top edge waits until another keyframe measures a top within top_edge_agree of it; both then enter the graph (one wrong first top, e.g. where the floor reappears behind the object, otherwise set the landmark's top and the right ones were refused)");
    v("top_edge_shared", top_edge_shared, "faces of one object in an image (the pop-up's top group: a convex corner, tops within popup.top_line_group_tol) share one top height variable in the graph");
    v("wall_vertical_sigma_deg", wall_vertical_sigma_deg, "std of the prior that a wall landmark measured by edges is vertical [deg]");
    v("cloud_color", cloud_color, "cloud.ply colour: label | plane | image");
    v("object_tops", object_tops, "outputs: a floor pixel whose ray meets the top of a mapped object (faces of two directions sharing one top height) before the floor is put on that top, still labelled ground (depth, labels, cloud; with depth_output map the tops are rendered): a cabinet's top seen from above passes the floor's colour test");
    v("odometry_object_tops", odometry_object_tops, "odometry = features: a floor feature whose ray meets the top of a mapped object (mapping/object_top.h, at the current estimate) before the floor takes the top's depth (off: the floor's, twice too far on a cabinet top seen from above)");
    v("depth_output", depth_output, "OUT/depth and OUT/labels: keyframe (each keyframe's own pop-up pixels on the optimised landmark planes at the final pose) or map (every landmark's extent rendered at the final pose)");
    v("use_masks_when_given", use_masks_when_given, "a frame that comes with a ground mask uses it instead of the segmenter");
    v("segment", segment, "ground segmentation (segment/)");
    v("lines", lines, "line segment detection (lines/)");
    v("edges", edges, "ground-wall edge selection (lines/, Sec. III-B)");
    v("popup", popup, "single-image pop-up (popup/, Sec. III-C)");
    v("association", association, "plane data association (mapping/, Sec. IV-C)");
    v("backend", backend, "factor graph and solver (backend/)");
    v("plane_noise", plane_noise, "plane measurement noise vs camera-plane distance (backend/)");
    v("motion", motion, "constant-velocity motion model and gauge priors");
    v("features", features, "feature odometry (odometry = features)");
  }
  void check() const;
};

/// One keyframe handed to the system (value in).
struct FrameInput {
  double timestamp = 0;
  std::string stem;          // rgb file name without extension (output names)
  cv::Mat rgb;               // 8-bit BGR
  cv::Mat ground_mask;       // optional CV_8U 255 = ground (masks backend)
  std::optional<SE3> T_world_cam_gt;  // init = gt on the first keyframe; SlamStats::motion_error_vs_gt; debug logs
  std::optional<SE3> T_odom_cam;      // odometry = file: this frame's pose in the odometry's own world frame
};

/// What happened at one keyframe (value out).
struct KeyframeResult {
  int keyframe = -1;
  double timestamp = 0;
  SE3 T_world_cam_predicted;
  SE3 T_world_cam;          // after this keyframe's optimisation
  int planes_measured = 0;  // good planes sent to the graph
  int planes_associated = 0;
  int planes_new = 0;
  int planes_oblique = 0;   // walls dropped as seen nearly edge-on
  bool odometry_ok = false; // the feature odometry gave the motion (else the motion model)
  int odometry_inliers = 0;
  bool has_ground = false;
  bool under_constrained = false;
  double ms_odometry = 0;
  double ms_segmentation = 0, ms_lines_edges = 0, ms_popup = 0, ms_association = 0, ms_optimisation = 0,
         ms_total = 0;
};

struct SlamOutput {
  Trajectory trajectory;               // keyframes, final poses, input timestamps
  std::vector<std::string> stems;      // rgb stem per keyframe
  std::vector<Landmark> landmarks;     // final map
  std::vector<CloudPoint> cloud;       // dense semantic model
  std::vector<KeyframeSupport> support;  // per keyframe: landmark id per pixel (its pop-up)
  SlamStats stats;
};

/// T_world_cam in a z-up world with yaw 0 (world y = camera forward projected
/// onto the floor), camera at (0, 0, height): R_wc^T e_z = up_cam (the start
/// for init = vp; up_cam from the vertical vanishing point, Sec. III-C eq. (4)).
SE3 pose_from_up(const Eigen::Vector3d& up_cam, double height);

/// Range [m] from the camera centre to the centre of a wall of full_height
/// standing on its ground edge (polygon_world[0..1]; at least the
/// perpendicular distance), whatever the height its polygon was cut at;
/// other planes: their distance_to_camera. The plane measurement noise grows
/// with it (Sec. IV-B).
double measurement_range(const PoppedPlane& p, const SE3& T_world_cam, double full_height);
/// True for a wall whose sine of the viewing angle, distance_to_camera over
/// the range to the nearest point of its ground edge, is below
/// sin(min_view_angle_deg): seen nearly edge-on all along, its pop-up normal
/// is ill-conditioned. (The nearest point, not the polygon centre: a corridor
/// side wall starts beside the camera and is well conditioned although its
/// centre is far down the corridor.)
bool wall_too_oblique(const Camera& cam, const PoppedPlane& p, const SE3& T_world_cam, double min_view_angle_deg);

class SlamSystem {
 public:
  /// cam must be standard (fy > 0, no distortion): see io's to_standard_convention.
  SlamSystem(const Camera& cam, SlamOptions opt);
  ~SlamSystem();
  SlamSystem(const SlamSystem&) = delete;
  SlamSystem& operator=(const SlamSystem&) = delete;

  /// Processes the next keyframe (synchronous, deterministic).
  KeyframeResult process(const FrameInput& frame);
  /// Final batch optimisation and map; the system is finished afterwards.
  SlamOutput finish();

  /// The current estimate of keyframe k's pose.
  SE3 pose(int k) const;
  const LandmarkMap& map() const;
  /// Planes of the current map as renderable PoppedPlanes (plane_world,
  /// polygon_world, label), e.g. for plane_render's depth_from_planes.
  std::vector<PoppedPlane> map_planes() const;
  const Camera& camera() const;
  int keyframes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace popslam
