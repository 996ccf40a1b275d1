#pragma once
// `popslam run`: the main job over a dataset folder (see outputs.h for the
// files). Frames are read lazily, one keyframe at a time.
#include <string>

#include "popslam/io/sequence.h"
#include "popslam/pipeline/outputs.h"
#include "popslam/pipeline/slam_system.h"

namespace popslam {

/// How keyframes are chosen from the input frames.
struct KeyframeOptions {
  int every = 0;
  double interval_s = 1.0 / 3.0;

  template <class V>
  void visit(V& v) {
    v("every", every, "0 = automatic: odometry.source = direct | hybrid tracks every frame and makes keyframes by motion (odometry.direct.tracking.keyframe_*), the other sources take the input frames about interval_s apart; N > 0: every N-th frame is a keyframe (direct | hybrid: at the latest; lost tracking makes one too)");
    v("interval_s", interval_s, "every = 0 with a source that does not track every frame: keyframes every round(interval_s / the median frame interval) frames, at least every frame (1/3 s: every 10th at 30 Hz, the paper's)");
  }
  void check() const;
  /// The stride of the sources that do not track every frame, for frames
  /// median_dt apart [s] (<= 0 or unknown: 30 Hz).
  int stride(double median_dt) const;
};

/// The run configuration: one YAML file (`popslam run --config FILE`) with the
/// driver's options (keyframe choice, outputs) and the SLAM's at its root.
struct RunOptions {
  KeyframeOptions keyframes;
  OutputOptions outputs;
  SlamOptions slam;

  template <class V>
  void visit(V& v) {
    v.renamed("keyframe_every", "keyframes.every");
    for (const char* key : {"cloud_step", "cloud_color", "depth_output", "object_tops"})
      v.renamed(key, std::string("outputs.") + key);
    v("keyframes", keyframes, "keyframe choice");
    v("outputs", outputs, "what the run writes besides the trajectory and planes.json");
    slam.visit(v);
  }
  void check() const;
};

struct RunConfig {
  std::string dataset;            // sequence folder or video file
  DatasetFormat format = DatasetFormat::kAuto;
  std::string camera;             // preset or calibration YAML
  std::string config;             // RunOptions YAML (empty = defaults)
  std::string masks;              // folder of <rgb stem>.png ground masks (empty = segmenter)
  std::string out;                // output folder (created; an earlier run's outputs in it are removed first)
  std::string odometry;           // TUM trajectory of an external metric odometry (sets odometry.source = file)
  bool init_from_gt = false;      // overrides start.from
  int keyframe_every = 0;         // > 0 overrides keyframes.every
  int first_frame = 0;            // the first keyframe is this frame index (0-based; start.from = gt: the first
                                  // frame from here with a GT pose)
  double fps = 0;                 // > 0: frame i at i / fps s (image folders, videos; read_sequence)
  double camera_height = 0;       // > 0 overrides start.camera_height
  bool progress = true;
};

struct RunSummary {
  int frames = 0, keyframes = 0, planes = 0;
  bool floor_aligned = false;  // start.from = gt on a non-floor-aligned GT (ICL): world = floor frame
  int first_frame = 0;         // the first keyframe's frame index
  int skipped_without_gt = 0;  // start.from = gt: frames from cfg.first_frame before the first with a GT pose
  int undecodable = 0;         // frames to process that did not decode (videos) or were cut short, skipped
  int loops = 0;               // loop closures
  int lost_tracking = 0;       // episodes: runs of keyframes whose odometry failed (their pose: the motion model),
                               // or of frames the direct tracking lost
  int lost_keyframes = 0;      // the keyframes in them
  double seconds = 0;          // wall time of the whole run
};

/// Runs the SLAM and writes OUT/{trajectory.txt, keyframes.txt, planes.json,
/// cloud.ply, depth/, labels/, stats.json} and, when the sequence has ground
/// truth, OUT/groundtruth_keyframes.txt (and groundtruth_frames.txt where
/// every frame is tracked): the GT poses in the SLAM's world frame when
/// start.from = gt (floor-aligned for ICL), else as stated. trajectory.txt
/// has every frame where odometry.source = direct | hybrid (each relative to
/// its keyframe, so it moves with it in the optimisation), else the keyframes;
/// there OUT/semidense/ has each keyframe's semi-dense depth (16-bit PNG, the
/// depth/ scale, 0 = none) as the direct odometry left it.
RunSummary run_sequence(const RunConfig& cfg);

/// The documented default configuration (every stage's options).
std::string default_config_yaml();

}  // namespace popslam
