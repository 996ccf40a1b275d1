#pragma once
// Options of the Pop-up Plane SLAM (pipeline/slam_system.h), nested by
// concern: start, motion tracking (odometry), Manhattan attitude, loop
// closure, walls and object tops in the graph, and each stage's own options.
// Modes are enums read from YAML names. Keys that moved give an error naming
// their new place (v.renamed). The SLAM's own defaults for the pop-up and the
// back end, where they differ from the single-image ones, are in
// slam_popup_defaults() and slam_backend_defaults().
#include <array>
#include <string>

#include "popslam/backend/plane_graph.h"
#include "popslam/core/yaml_config.h"
#include "popslam/lines/edge_selection.h"
#include "popslam/lines/line_detector.h"
#include "popslam/mapping/plane_association.h"
#include "popslam/odometry/direct_odometry.h"
#include "popslam/odometry/feature_odometry.h"
#include "popslam/odometry/photometric_alignment.h"
#include "popslam/popup/popup_options.h"
#include "popslam/popup/vanishing_points.h"
#include "popslam/segment/ground_segmenter.h"

namespace popslam {

/// Where the first pose comes from.
enum class StartMode { kGroundTruth, kVanishingPoints };
constexpr std::array<EnumName<StartMode>, 2> enum_names(StartMode) {
  return {{{"gt", StartMode::kGroundTruth}, {"vp", StartMode::kVanishingPoints}}};
}

/// Where the keyframe-to-keyframe motion comes from.
enum class OdometrySource { kFeatures, kConstantVelocity, kFile, kDirect, kHybrid };
constexpr std::array<EnumName<OdometrySource>, 5> enum_names(OdometrySource) {
  return {{{"features", OdometrySource::kFeatures},
           {"constant_velocity", OdometrySource::kConstantVelocity},
           {"file", OdometrySource::kFile},
           {"direct", OdometrySource::kDirect},
           {"hybrid", OdometrySource::kHybrid}}};
}
/// Sources that track every frame (SlamSystem::add_frame) and choose keyframes by motion.
constexpr bool tracks_every_frame(OdometrySource s) { return s == OdometrySource::kDirect || s == OdometrySource::kHybrid; }

/// Which planes give a keyframe's features their depth.
enum class OdometryDepth { kKeyframe, kLandmarks };
constexpr std::array<EnumName<OdometryDepth>, 2> enum_names(OdometryDepth) {
  return {{{"keyframe", OdometryDepth::kKeyframe}, {"landmarks", OdometryDepth::kLandmarks}}};
}

/// How a wall measurement enters the graph.
enum class WallFactor { kPlane, kEdge, kBoth };
constexpr std::array<EnumName<WallFactor>, 3> enum_names(WallFactor) {
  return {{{"plane", WallFactor::kPlane}, {"edge", WallFactor::kEdge}, {"both", WallFactor::kBoth}}};
}

/// The first pose (Pop-up SLAM Sec. III-C: gravity and scale from one image).
struct StartOptions {
  StartMode from = StartMode::kVanishingPoints;
  double camera_height = 1.0;
  // from = vp: the start waits for a frame that shows the floor and has a
  // vertical vanishing point, then checks its gravity against the first
  // keyframes' own vanishing points carried to it by the SLAM's rotations
  // (pipeline/start_confirmation.h, docs/start.md).
  double min_floor_fraction = 0.03;
  int confirm_keyframes = 6;
  double confirm_gate_deg = 5.0;
  double restart_deg = 5.0;
  int max_restarts = 2;

  template <class V>
  void visit(V& v) {
    v("from", from, "first pose: gt (first ground-truth pose, metric) | vp (vertical vanishing point + camera_height, checked over the first keyframes)");
    v("camera_height", camera_height, "camera height above the floor for from = vp [m] (sets the map scale)");
    v("min_floor_fraction", min_floor_fraction, "from = vp: the first keyframe is the first frame whose segmented floor covers at least this fraction of the image (the scale comes from the floor) and that has a vertical vanishing point; earlier frames are skipped with a log line saying why");
    v("confirm_keyframes", confirm_keyframes, "from = vp: the start's gravity is checked against this many keyframes' vanishing points carried to the first by the SLAM's rotations; a start farther than restart_deg (and 3 standard errors) from their consensus is re-run from the same frame with the consensus (0 = off: one image's gravity, as the paper)");
    v("confirm_gate_deg", confirm_gate_deg, "a keyframe's gravity farther than this from the samples' median is an outlier [deg]");
    v("restart_deg", restart_deg, "the start is re-run when the consensus differs from its gravity by more than this and by 3 of the consensus's standard errors [deg] (the consensus is itself up to ~5 deg off on rendered sequences: it catches a wrong start, it does not refine a good one)");
    v("max_restarts", max_restarts, "re-runs of the start at most (then the last is kept, with a warning)");
  }
  void check() const;
};

/// Motion model: the odometry factor between consecutive keyframes carries
/// the constant-velocity prediction with these standard deviations.
struct MotionOptions {
  // 0.11 m RMS (3D) constant-velocity error per keyframe on TUM cabinet:
  // docs/experiments/back_end_noise.md.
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

/// An external metric odometry (`popslam run --odometry FILE`).
struct FileOdometryOptions {
  double sigma_translation = 0.02;
  double sigma_rotation_deg = 0.5;
  bool height_prior = false;

  template <class V>
  void visit(V& v) {
    v("sigma_translation", sigma_translation, "std of a keyframe-to-keyframe translation [m]");
    v("sigma_rotation_deg", sigma_rotation_deg, "std of a keyframe-to-keyframe rotation [deg]");
    v("height_prior", height_prior, "keep motion.height_prior_sigma (off: a metric external odometry carries the camera height, and the prior to the first keyframe's height fights a hand-held camera's real height changes)");
  }
  void check() const;
};

/// A direct image alignment where the feature odometry fails.
struct PhotometricFallbackOptions {
  bool enabled = false;
  double max_rotation_change_deg = 1.5;
  double sigma_translation = 0.03;
  double sigma_rotation_deg = 1.0;
  PhotometricAlignmentOptions alignment;

  template <class V>
  void visit(V& v) {
    v("enabled", enabled, "where the feature odometry fails, align the previous keyframe's image and pop-up depth to this image directly (odometry/photometric_alignment.h), from the prediction");
    v("max_rotation_change_deg", max_rotation_change_deg, "the alignment is used only if its rotation stays this close to the predicted one (the vanishing points' when they gave it) [deg]");
    v("sigma_translation", sigma_translation, "odometry factor std of an alignment, translation [m]");
    v("sigma_rotation_deg", sigma_rotation_deg, "odometry factor std of an alignment, rotation [deg]");
    v("alignment", alignment, "the direct alignment (odometry/)");
  }
  void check() const;
};

/// Direct odometry in the SLAM (odometry.source = direct | hybrid).
struct DirectSlamOptions {
  DirectOdometryOptions tracking;
  double information_scale = 0.02;
  double min_sigma_translation = 0.002;
  double min_sigma_rotation_deg = 0.05;
  double hybrid_max_rotation_deg = 2.0;
  double hybrid_max_translation = 0.05;
  double hybrid_relative_translation = 0.25;

  template <class V>
  void visit(V& v) {
    v("tracking", tracking, "the frame-to-keyframe tracking, keyframe depth and keyframe choice (odometry/direct_odometry.h)");
    v("information_scale", information_scale, "the odometry factor's information is the alignment's (its Gauss-Newton Hessian over the residual variance) times this: neighbouring pixels' residuals are correlated (interpolation, blur) and the alignment's model is not exact, so the Hessian is far too confident");
    v("min_sigma_translation", min_sigma_translation, "the factor's translation std per axis is at least this [m]");
    v("min_sigma_rotation_deg", min_sigma_rotation_deg, "the factor's rotation std per axis is at least this [deg]");
    v("hybrid_max_rotation_deg", hybrid_max_rotation_deg, "source = hybrid: a feature odometry whose rotation is farther than this from the direct motion replaces it, and the direct tracking restarts from the keyframe's pop-up [deg]");
    v("hybrid_max_translation", hybrid_max_translation, "source = hybrid: the same for translations farther apart than this [m] ...");
    v("hybrid_relative_translation", hybrid_relative_translation, "... plus this fraction of the feature odometry's translation");
  }
  void check() const;
};

/// Seeded noise added to each keyframe's odometry measurement, for tests and
/// evaluation only (pipeline/odometry_test_noise.h): it makes a drift of a
/// chosen size on synthetic data, where the odometry is otherwise too good to
/// exercise loop closure. Off (zero) by default.
struct OdometryTestNoise {
  double translation_m = 0.0;
  double rotation_deg = 0.0;
  int seed = 0;

  bool enabled() const { return translation_m > 0 || rotation_deg > 0; }
  template <class V>
  void visit(V& v) {
    v("translation_m", translation_m, "FOR TESTS AND EVALUATION: std of a Gaussian added to each axis of every odometry measurement's translation (the previous keyframe's and the skip factors'; not the loop factors') [m per keyframe] (0 = off)");
    v("rotation_deg", rotation_deg, "FOR TESTS AND EVALUATION: std of a Gaussian rotation added about each axis of the same measurements [deg per keyframe] (0 = off)");
    v("seed", seed, "seed of that noise; the noise of a keyframe depends on the seed and its index only, so a run is reproducible");
  }
  void check() const;
};

/// The motion tracker: keyframe-to-keyframe odometry (pipeline/motion_tracker.h).
struct OdometryOptions {
  OdometrySource source = OdometrySource::kFeatures;
  OdometryDepth depth = OdometryDepth::kKeyframe;
  bool map_depth_fallback = true;
  int skip_keyframes = 1;
  bool object_tops = true;
  int backward_rotation_min_inliers = 100;
  bool backward_rotation_drops_vp = true;
  FileOdometryOptions file;
  PhotometricFallbackOptions photometric;
  FeatureOdometryOptions features;
  DirectSlamOptions direct;
  OdometryTestNoise test_noise;

  template <class V>
  void visit(V& v) {
    v("source", source, "keyframe-to-keyframe motion: features (ORB + PnP on the previous keyframe's pop-up depth, odometry/; falls back to the motion model), constant_velocity (the paper's Pop-up Plane SLAM), file (relative motions of a metric external odometry, `popslam run --odometry FILE`; the motion model where it has no pose), direct (every frame tracked by semi-dense direct odometry on the keyframe's pop-up-enhanced depth, keyframes chosen by motion: the paper's LSD Pop-up SLAM) or hybrid (direct, and the feature odometry where the direct tracking is lost)");
    v("depth", depth, "source = features: the previous keyframe's features get depth from its own re-popped planes (keyframe) or from the landmarks those planes were associated with (landmarks)");
    v("map_depth_fallback", map_depth_fallback, "where too few matches have depth on the previous keyframe's own pop-up planes (fewer than features.min_inliers), its other features get depth from the map's landmarks at its pose and the odometry is tried again");
    v("skip_keyframes", skip_keyframes, "also the feature odometry from this many keyframes before the previous one, each a further factor where it succeeds and its rotation agrees with the prediction within manhattan.rotation_agree_deg (0 = off)");
    v("object_tops", object_tops, "a floor feature whose ray meets the top of a mapped object (mapping/object_top.h, at the current estimate) before the floor takes the top's depth (off: the floor's, twice too far on a cabinet top seen from above)");
    v("backward_rotation_min_inliers", backward_rotation_min_inliers, "where the previous keyframe's motion came from the motion model, its features PnP-ed on this keyframe's pop-up (the same matches, after the solve); with this many inliers and the previous keyframe's rotation farther than manhattan.rotation_agree_deg from its estimate, a rotation-only factor between the two (the previous pose was popped up at a wrong attitude) (0 = off)");
    v("backward_rotation_drops_vp", backward_rotation_drops_vp, "where such a rotation factor is added and the previous keyframe's own vanishing-point rotation prior is farther than manhattan.rotation_agree_deg from the backward PnP's rotation, that prior is taken out of the graph (it held the wrong attitude)");
    v("file", file, "source = file: the external odometry's noise");
    v("photometric", photometric, "source = features: direct alignment where the features fail");
    v("features", features, "feature odometry (source = features | hybrid)");
    v("direct", direct, "direct odometry (source = direct | hybrid)");
    v("test_noise", test_noise, "FOR TESTS AND EVALUATION ONLY: seeded noise on the odometry measurements (a drift of a chosen size on synthetic data); off by default");
  }
  void check() const;
};

/// Attitude from the Manhattan vanishing points (pipeline/manhattan_attitude.h).
struct ManhattanOptions {
  VanishingPointOptions vanishing_points;
  double attitude_sigma_deg = 0.0;
  double attitude_gate_deg = 5.0;
  double rotation_sigma_deg = 1.0;
  double rotation_gate_deg = 30.0;
  double rotation_agree_deg = 5.0;
  int rotation_far_min_segments = 2;
  int rotation_min_horizontal = 4;
  bool up_from_prediction = true;
  bool vertical_is_world_up = true;

  template <class V>
  void visit(V& v) {
    v("vanishing_points", vanishing_points, "Manhattan vanishing points (popup/): world up for start.from = vp and the attitude and rotation priors");
    v("attitude_sigma_deg", attitude_sigma_deg, "roll/pitch from vanishing points at every keyframe: corrects the prediction and adds a prior with this std [deg] (0 = off, as the paper)");
    v("attitude_gate_deg", attitude_gate_deg, "ignore a vanishing-point attitude farther than this from the prediction [deg]");
    v("rotation_sigma_deg", rotation_sigma_deg, "full camera rotation from the Manhattan vanishing points at every keyframe (yaw up to the 90 deg symmetry, resolved by the prediction): corrects the prediction and adds a rotation prior with this std [deg] (0 = off, as the paper); assumes a Manhattan scene");
    v("rotation_gate_deg", rotation_gate_deg, "ignore a vanishing-point rotation farther than this from the prediction [deg] (< 45: the 90 deg symmetry stays resolved)");
    v("rotation_agree_deg", rotation_agree_deg, "a vanishing-point rotation this close to the prediction is taken; a farther one (up to rotation_gate_deg) only if it explains at least half as many feature matches as the prediction (epipolar support, odometry/feature_odometry.h) [deg]");
    v("rotation_far_min_segments", rotation_far_min_segments, "a vanishing-point rotation farther than rotation_agree_deg from the prediction needs this many segments on each of its three axes (0 = off)");
    v("rotation_min_horizontal", rotation_min_horizontal, "segments needed on the horizontal vanishing points for the yaw to count");
    v("up_from_prediction", up_from_prediction, "after the first keyframe the Manhattan vertical is the axis nearest the predicted up (within vanishing_points.max_tilt_deg of it) rather than nearest the image's -y: a camera looking down by ~45 deg otherwise swaps up and forward");
    v("vertical_is_world_up", vertical_is_world_up, "the Manhattan frame's vertical is the world's z (the floor normal): only its yaw is estimated, so one image's vanishing-point tilt does not tilt every later keyframe's rotation prior");
    for (const char* key : {"iterations", "inlier_deg", "min_length", "max_tilt_deg", "refine_iterations", "seed"})
      v.renamed(key, std::string("manhattan.vanishing_points.") + key);
  }
  void check() const;
};

/// Plane landmarks merged after a loop (pipeline/loop_plane_merger.h).
struct PlaneMergeOptions {
  // Off: on the synthetic loop60 corridor the merges did not lower the ATE
  // (docs/experiments/loop_closure.md, 2026-12-25).
  bool enabled = false;
  int keyframes = 3;
  double max_angle_deg = 3.0;
  double max_offset = 0.05;
  double min_overlap = 0.0;

  template <class V>
  void visit(V& v) {
    v("enabled", enabled, "after the batch solve of a loop, landmarks of one label (not the ground, which is one landmark) measured near the two ends of the loop that are the same plane are merged: measurements moved to the older landmark, a keyframe that measured both keeping one; off by default (on the synthetic loop60 corridor it did not lower the ATE)");
    v("keyframes", keyframes, "the ends: the keyframes within this many of the new keyframe and of each loop keyframe");
    v("max_angle_deg", max_angle_deg, "same plane: oriented normals within this angle [deg]");
    v("max_offset", max_offset, "... each landmark's extent centre within this distance of the other plane [m]");
    v("min_overlap", min_overlap, "... and their extents, in the older landmark's plane, overlapping by at least this along each in-plane axis (0 = touching) [m]");
  }
  void check() const;
};

/// Loop closure by proximity (pipeline/loop_closer.h).
struct LoopClosureOptions {
  bool enabled = true;
  double min_path = 2.0;
  double max_distance = 1.0;
  double max_angle_deg = 30.0;
  int candidates = 2;
  int min_inliers = 25;
  double ratio = 0.9;
  double max_correction = 0.15;
  bool proximity = true;
  // Off by default for now: the runs before it stay identical to the bit.
  bool appearance = false;
  std::string vocabulary;
  double min_score = 0.3;
  int min_gap_keyframes = 20;
  int consistency = 3;
  int appearance_min_inliers = 40;
  double appearance_max_rms_px = 1.5;
  double appearance_max_rotation_deg = 30.0;
  PlaneMergeOptions merge;

  template <class V>
  void visit(V& v) {
    v("enabled", enabled, "odometry.source = features: a keyframe whose predicted pose is near an older keyframe's estimate runs the feature odometry against that keyframe's features and pop-up depth; where it agrees with the prediction it is one more odometry factor, and the graph is solved in batch (keeps every keyframe's features)");
    v("min_path", min_path, "candidates lie at least this far back along the estimated path (a camera hovering over one spot revisits without closing a loop) [m]");
    v("max_distance", max_distance, "... their camera centre within this distance of the predicted one [m]");
    v("max_angle_deg", max_angle_deg, "... and their optical axis within this angle of the predicted one [deg]");
    v("candidates", candidates, "the nearest this many candidates are tried per keyframe");
    v("ratio", ratio, "the ratio test of a loop's descriptor matches (odometry.features.ratio between consecutive keyframes): across a loop's change of viewpoint the second-best match is close more often");
    v("min_inliers", min_inliers, "a loop odometry needs this many PnP inliers (and odometry.features.min_inliers)");
    v("max_correction", max_correction, "... and must put the camera within this fraction of the path since the candidate from the prediction (the drift grows with the path; rotation within manhattan.rotation_agree_deg)");
    v("proximity", proximity, "candidates by proximity: the older keyframes near the predicted pose (the options above)");
    v("appearance", appearance, "candidates by appearance as well: each keyframe's ORB words are queried in a database of the older keyframes' (place/), so loops are found when the drift exceeds max_distance; off by default for now, which keeps the runs before it identical to the bit");
    v("vocabulary", vocabulary, "appearance: the vocabulary file (empty = the shipped models/orb_vocabulary.bin); missing or corrupt is an input error");
    v("min_score", min_score, "appearance: a candidate's score divided by the query's score against the keyframe before it at least this (Galvez-Lopez and Tardos use 0.3)");
    v("min_gap_keyframes", min_gap_keyframes, "appearance: candidates at least this many keyframes back (nearer ones are the same view, not a loop)");
    v("consistency", consistency, "appearance: this many consecutive keyframes must have a candidate near the same old keyframe (within 3 keyframes of the previous one's) before the best is verified (1 = no such check)");
    v("appearance_min_inliers", appearance_min_inliers, "appearance: the loop odometry needs this many PnP inliers; no agreement with the prediction is asked (a large drift is the case it is for), so more than min_inliers");
    v("appearance_max_rms_px", appearance_max_rms_px, "appearance: ... and an inlier reprojection RMS at most this (a wrong consensus spreads over the RANSAC gate: uniform in 3 px gives 1.73) [px]");
    v("appearance_max_rotation_deg", appearance_max_rotation_deg, "appearance: ... and its rotation within this of the prediction's (the vanishing points hold the rotation drift to a few degrees, a look-alike place in a Manhattan building is 90 or 180 deg off) [deg]");
    v("merge", merge, "after a loop's batch solve, the landmarks on both ends that are the same plane are merged (Pop-up SLAM Sec. IV-D)");
  }
  void check() const;
};

/// Walls in the graph (pipeline/graph_builder.h).
struct WallOptions {
  WallFactor factor = WallFactor::kBoth;
  double edge_sigma_px = 20.0;
  double vertical_sigma_deg = 1.0;
  double min_view_angle_deg = 10.0;

  template <class V>
  void visit(V& v) {
    v("factor", factor, "how a wall measurement enters the graph: plane (the pop-up plane, as the paper), edge (its ground edge reprojected, backend/ground_edge_factor.h, with a vertical prior) or both");
    v("edge_sigma_px", edge_sigma_px, "std of a ground-edge endpoint's distance to the projected wall-floor line [px]");
    v("vertical_sigma_deg", vertical_sigma_deg, "std of the prior that a wall landmark measured by edges is vertical [deg]");
    v("min_view_angle_deg", min_view_angle_deg, "drop a wall seen at a smaller angle than this between the line of sight to its centre and the wall [deg] (edge-on pop-ups are ill-conditioned; 0 = keep all)");
  }
  void check() const;
};

/// Object faces' top lines in the graph (pipeline/graph_builder.h).
struct TopEdgeOptions {
  bool factors = true;
  double agree = 0.25;
  bool confirm = true;
  bool shared = true;

  template <class V>
  void visit(V& v) {
    v("factors", factors, "a wall cut at an object's top also measures the top line (PlaneGraph::add_top_edge, sigma walls.edge_sigma_px): the landmark's top height is estimated with the poses, and foot and top together hold the camera height relative to the object");
    v("agree", agree, "a top measured more than this fraction away from the landmark's estimate is another line (a drawer, the far top edge): no factor");
    v("confirm", confirm, "a landmark's first top edge waits until another keyframe measures a top within agree of it; both then enter the graph (one wrong first top otherwise set the landmark's top and the right ones were refused)");
    v("shared", shared, "faces of one object in an image (the pop-up's top group: a convex corner, tops within popup.top_line_group_tol) share one top height variable in the graph");
  }
  void check() const;
};

/// When the graph is solved.
struct OptimisationOptions {
  int batch_every = 5;
  int final_iterations = 3;

  template <class V>
  void visit(V& v) {
    v("batch_every", batch_every, "batch optimisation every this many keyframes (incremental otherwise)");
    v("final_iterations", final_iterations, "re-pop-up + batch solve rounds in finish()");
  }
  void check() const;
};

/// The SLAM's pop-up: the single-image defaults except where the SLAM needs
/// otherwise (no per-pixel sigma, small walls kept, one top line per face).
PopupOptions slam_popup_defaults();
/// The SLAM's back end: plane noise for walls popped at an estimated attitude.
PlaneGraphOptions slam_backend_defaults();

struct SlamOptions {
  StartOptions start;
  bool use_masks_when_given = true;
  OdometryOptions odometry;
  ManhattanOptions manhattan;
  LoopClosureOptions loop_closure;
  WallOptions walls;
  TopEdgeOptions top_edges;
  OptimisationOptions optimisation;
  MotionOptions motion;
  SegmentOptions segment;
  LineDetectorOptions lines;
  EdgeSelectionOptions edges;
  PopupOptions popup = slam_popup_defaults();
  AssociationOptions association;
  PlaneGraphOptions backend = slam_backend_defaults();

  template <class V>
  void visit(V& v) {
    v.renamed_if_scalar("odometry", "odometry.source");
    v.renamed_if_scalar("loop_closure", "loop_closure.enabled");
    v("start", start, "the first pose");
    v("use_masks_when_given", use_masks_when_given, "a frame that comes with a ground mask uses it instead of the segmenter");
    v("odometry", odometry, "motion tracking between keyframes (pipeline/motion_tracker.h)");
    v("manhattan", manhattan, "attitude from the Manhattan vanishing points (pipeline/manhattan_attitude.h)");
    v("loop_closure", loop_closure, "loop closure by proximity and (appearance) by place recognition (pipeline/loop_closer.h)");
    v("walls", walls, "walls in the factor graph");
    v("top_edges", top_edges, "object faces' top lines in the factor graph");
    v("optimisation", optimisation, "when the graph is solved");
    v("motion", motion, "constant-velocity motion model and gauge priors");
    v("segment", segment, "ground segmentation (segment/)");
    v("lines", lines, "line segment detection (lines/)");
    v("edges", edges, "ground-wall edge selection (lines/, Sec. III-B)");
    v("popup", popup, "single-image pop-up (popup/, Sec. III-C); the SLAM's defaults differ (slam_popup_defaults)");
    v("association", association, "plane data association (mapping/, Sec. IV-C)");
    v("backend", backend, "factor graph, solver and plane measurement noise (backend/)");
    renamed_keys(v);
  }
  void check() const;

 private:
  // The flat keys before the options were nested, each naming its new place.
  template <class V>
  static void renamed_keys(V& v) {
    static constexpr std::array<std::array<const char*, 2>, 43> kMoved{{
        {"init", "start.from"},
        {"camera_height", "start.camera_height"},
        {"batch_every", "optimisation.batch_every"},
        {"final_iterations", "optimisation.final_iterations"},
        {"vp_attitude_sigma_deg", "manhattan.attitude_sigma_deg"},
        {"vp_gate_deg", "manhattan.attitude_gate_deg"},
        {"vp_rotation_sigma_deg", "manhattan.rotation_sigma_deg"},
        {"vp_rotation_gate_deg", "manhattan.rotation_gate_deg"},
        {"vp_rotation_agree_deg", "manhattan.rotation_agree_deg"},
        {"vp_rotation_far_min_segments", "manhattan.rotation_far_min_segments"},
        {"vp_rotation_min_horizontal", "manhattan.rotation_min_horizontal"},
        {"vp_up_from_prediction", "manhattan.up_from_prediction"},
        {"manhattan_vertical_is_world_up", "manhattan.vertical_is_world_up"},
        {"min_wall_view_angle_deg", "walls.min_view_angle_deg"},
        {"wall_factor", "walls.factor"},
        {"edge_sigma_px", "walls.edge_sigma_px"},
        {"wall_vertical_sigma_deg", "walls.vertical_sigma_deg"},
        {"odometry_file_sigma_translation", "odometry.file.sigma_translation"},
        {"odometry_file_sigma_rotation_deg", "odometry.file.sigma_rotation_deg"},
        {"odometry_file_height_prior", "odometry.file.height_prior"},
        {"odometry_depth", "odometry.depth"},
        {"odometry_map_depth_fallback", "odometry.map_depth_fallback"},
        {"odometry_skip_keyframes", "odometry.skip_keyframes"},
        {"odometry_object_tops", "odometry.object_tops"},
        {"backward_rotation_min_inliers", "odometry.backward_rotation_min_inliers"},
        {"backward_rotation_drops_vp", "odometry.backward_rotation_drops_vp"},
        {"photometric_fallback", "odometry.photometric.enabled"},
        {"photometric_max_rotation_change_deg", "odometry.photometric.max_rotation_change_deg"},
        {"photometric_sigma_translation", "odometry.photometric.sigma_translation"},
        {"photometric_sigma_rotation_deg", "odometry.photometric.sigma_rotation_deg"},
        {"photometric", "odometry.photometric.alignment"},
        {"features", "odometry.features"},
        {"loop_min_path", "loop_closure.min_path"},
        {"loop_max_distance", "loop_closure.max_distance"},
        {"loop_max_angle_deg", "loop_closure.max_angle_deg"},
        {"loop_candidates", "loop_closure.candidates"},
        {"loop_min_inliers", "loop_closure.min_inliers"},
        {"loop_ratio", "loop_closure.ratio"},
        {"loop_max_correction", "loop_closure.max_correction"},
        {"top_edge_factors", "top_edges.factors"},
        {"top_edge_agree", "top_edges.agree"},
        {"top_edge_confirm", "top_edges.confirm"},
        {"top_edge_shared", "top_edges.shared"},
    }};
    for (const auto& [old_key, new_key] : kMoved) v.renamed(old_key, new_key);
    v.renamed("plane_noise", "backend.noise");
  }
};

}  // namespace popslam
