#pragma once
// Run statistics of the SLAM (written to OUT/stats.json): per-stage timings
// per keyframe and graph sizes, as the paper's Table III.
#include <map>
#include <string>
#include <vector>

namespace popslam {

struct TimingSummary {
  double mean = 0, median = 0, max = 0;
  int count = 0;
};
TimingSummary summarize(std::vector<double> values_ms);

struct SlamStats {
  /// Milliseconds per keyframe of each stage: "odometry", "segmentation", "lines_edges",
  /// "popup", "association", "optimisation", "total"; with direct odometry
  /// also per frame "tracking" and per keyframe "keyframe_depth".
  std::map<std::string, std::vector<double>> stage_ms;
  int frames = 0;      // input frames read
  int frames_undecodable = 0;  // frames to process whose image was missing, empty, garbage or cut short: skipped
  int keyframes = 0;   // frames processed
  int poses = 0, planes = 0, factors = 0;
  int keyframes_without_ground = 0;    // no ground visible: motion model only
  int keyframes_without_planes = 0;    // nothing popped up
  int keyframes_popup_warnings = 0;    // the pop-up skipped edges or walls (PopupModel::warnings; -v logs them)
  int keyframes_feature_odometry = 0;  // motion from feature odometry (others: motion model)
  int keyframes_file_odometry = 0;     // motion from the external odometry file
  int keyframes_direct_odometry = 0;     // motion from the direct tracking (odometry.source = direct | hybrid)
  int frames_tracked = 0;                // frames the direct tracking aligned to their keyframe
  int keyframes_direct_overruled = 0;    // hybrid: direct motions the feature odometry contradicted and replaced
  /// Why keyframes were made (odometry.source = direct | hybrid): first,
  /// distance, rotation, overlap, lost (tracking failed), every (forced).
  std::map<std::string, int> keyframe_reasons;
  int keyframes_photometric_odometry = 0;  // of keyframes_feature_odometry: from the direct alignment fallback
  int keyframes_map_depth_odometry = 0;    // of keyframes_feature_odometry: after depth from the map (odometry.map_depth_fallback)
  int backward_rotation_factors = 0;       // rotation-only factors from a backward PnP (odometry.backward_rotation_min_inliers)
  int backward_rotation_vp_dropped = 0;    // vanishing-point rotation priors those factors contradicted, taken out
  int odometry_skip_factors = 0;           // odometry factors from keyframes before the previous one (odometry.skip_keyframes)
  int loop_closures = 0;                   // loop odometry factors (loop_closure.enabled), both sources
  int loop_attempts = 0;                   // proximity loop candidates tried
  int loop_plane_merges = 0;               // landmarks merged after a loop (loop_closure.merge)
  int loop_merge_measurements_dropped = 0; // ... measurements dropped by them: a keyframe had measured both
  /// An accepted loop: keyframe, the old keyframe, the appearance score, and
  /// (with GT poses) its relative pose's error against the GT one (-1 without).
  struct LoopRecord {
    int keyframe = 0, from = 0;
    double score = 0, error_m = -1, error_deg = -1;
  };
  /// Loop candidates by appearance (loop_closure.appearance).
  struct AppearanceLoops {
    int queries = 0;        // keyframes queried against the database
    int scored = 0;         // ... with a candidate at least min_score
    int candidates = 0;     // consistent candidates verified
    int accepted = 0;       // loop factors from them
    std::map<std::string, int> rejected;  // by test: "odometry: <failure>", "inliers", "rms", ... (loop_closer.cpp)
    std::vector<LoopRecord> loops;  // each accepted one
  } appearance;
  std::vector<LoopRecord> proximity_loops;  // each loop factor by proximity (score 0)
  /// Keyframes after the first whose feature odometry was not used, by
  /// reason (OdometryEstimate::failure, or "contradicted by the vanishing
  /// points"): they took the motion model.
  std::map<std::string, int> odometry_rejections;
  int keyframes_under_constrained = 0; // observed normals span < 3 directions
  int top_edge_factors = 0;            // object-top edge factors (top_edges.factors)
  int rejected_solves = 0;             // optimisations whose result was not finite
  int degenerate_landmarks = 0;        // landmarks whose estimate was rejected
  std::string init;                    // "gt", "vp", "vp-keyframes" (a re-run from the keyframes' consensus) or "level"
  /// start.from = vp: how the start was found and checked (docs/start.md).
  struct Start {
    int frame = 0;                 // the first keyframe's index in the input
    int skipped = 0;               // input frames before it that could not start (start_blocker)
    std::string skipped_because;   // the last of their reasons
    int restarts = 0;              // re-runs from the keyframes' consensus
    int samples = 0, outliers = 0; // keyframes' gravity in the last check, of which outside its gate
    double correction_deg = 0;     // the last check: the start's gravity against the consensus
    double sigma_deg = 0;          // the consensus's standard error
    bool confirmed = false;        // within start.restart_deg
    std::string message;
    double gravity_error_vs_gt_deg = -1;  // the first keyframe's up against the ground truth's (-1 = no GT)
  } start;
  std::string match_kernel;            // odometry.source = features: the descriptor matcher's kernel on this CPU (avx512 | scalar)
  /// Where consecutive keyframes have GT poses: the error of the motion the
  /// odometry factor between them carries (T_prev_cur of the feature
  /// odometry, the file or the direct alignment, else the motion model's)
  /// against the GT relative motion, by source ("features", "photometric",
  /// "file", "motion_model"). Judges the odometry apart from the graph,
  /// whose ATE moves with single associations.
  struct MotionErrors {
    std::vector<double> translation_m, rotation_deg;
  };
  std::map<std::string, MotionErrors> motion_error_vs_gt;
  /// One row per keyframe, in keyframe order (stats.json "per_keyframe", one
  /// array per field; with stage_ms's per-keyframe timings beside them as
  /// "ms"): what the report plots over time. Read only; the SLAM never uses it.
  struct KeyframeRow {
    double t = 0;             // input timestamp [s]
    std::string stem;         // rgb stem (the depth/, labels/ file names)
    std::string source;       // the motion's source: features | photometric | file | direct | motion_model
    std::string reason;       // why a keyframe: first | distance | rotation | overlap | lost | every
    int planes_measured = 0;  // good planes sent to the graph
    int landmarks = 0;        // alive landmarks after its optimisation
    int factors = 0;          // alive factors after it
    bool under_constrained = false;
  };
  std::vector<KeyframeRow> per_keyframe;
};

}  // namespace popslam
