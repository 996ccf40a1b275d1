#pragma once
// `popslam run`: the main job over a dataset folder (see outputs.h for the
// files). Frames are read lazily, one keyframe at a time.
#include <string>

#include "popslam/pipeline/slam_system.h"

namespace popslam {

struct RunConfig {
  std::string dataset;            // sequence folder
  std::string format = "auto";    // auto | tum | icl | folder
  std::string camera;             // preset or calibration YAML
  std::string config;             // SlamOptions YAML (empty = defaults)
  std::string masks;              // folder of <rgb stem>.png ground masks (empty = segmenter)
  std::string out;                // output folder (created)
  std::string odometry;           // TUM trajectory of an external metric odometry (sets odometry = file)
  bool init_from_gt = false;      // overrides options.init
  int keyframe_every = 0;         // > 0 overrides options.keyframe_every
  int first_frame = 0;            // the first keyframe is this frame index (0-based)
  double camera_height = 0;       // > 0 overrides options.camera_height
  bool progress = true;
};

struct RunSummary {
  int frames = 0, keyframes = 0, planes = 0;
  bool floor_aligned = false;  // init = gt on a non-floor-aligned GT (ICL): world = floor frame
};

/// Runs the SLAM and writes OUT/{trajectory.txt, planes.json, cloud.ply,
/// depth/, labels/, stats.json} and, when the sequence has ground truth,
/// OUT/groundtruth_keyframes.txt: the keyframes' GT poses in the SLAM's world
/// frame when init = gt (floor-aligned for ICL), else as stated.
RunSummary run_sequence(const RunConfig& cfg);

/// The documented default configuration (every stage's options).
std::string default_config_yaml();

}  // namespace popslam
