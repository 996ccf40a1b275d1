#pragma once
// Handheld-like camera walk along a scene's path (docs/synth.md).
//
// The camera moves at constant speed along the path polyline with corners
// rounded by circular arcs, looking towards the path point look_ahead metres
// ahead (plus the path's yaw offset), so that it turns into a corridor
// before reaching the corner, pitched down by pitch_deg, at `height` above the floor,
// with smooth deterministic roll / pitch / yaw / height jitter (sums of
// sinusoids with seeded frequencies and phases). Poses are T_world_cam
// (camera x right, y down, z forward; world z up).
#include <vector>

#include "popslam/geometry/se3.h"
#include "popslam/io/trajectory.h"
#include "popslam/synth/scene.h"

namespace popslam::synth {

struct TrajectoryOptions {
  double height = 1.0;          // camera height above the floor [m]
  double speed = 1.0;           // walking speed [m/s]
  double fps = 30.0;            // frame rate [Hz]
  int frames = 0;               // number of frames; 0 = walk the path once
  double pitch_deg = 10.0;      // mean downward pitch [deg]
  double roll_jitter_deg = 1.0; // std of roll jitter [deg]
  double pitch_jitter_deg = 1.5;
  double yaw_jitter_deg = 1.0;
  double height_jitter = 0.015; // std of height jitter [m]
  double look_ahead = 1.2;      // heading towards the path point this far ahead [m]; 0 = tangent
  double start_time = 0.0;      // timestamp of frame 0 [s]
  int seed = 1;

  template <class V>
  void visit(V& v) {
    v("height", height, "camera height above the floor [m]");
    v("speed", speed, "walking speed [m/s]");
    v("fps", fps, "frame rate [Hz]");
    v("frames", frames, "number of frames; 0 = walk the path once (a closed path ends at its start)");
    v("pitch_deg", pitch_deg, "mean downward pitch [deg]");
    v("roll_jitter_deg", roll_jitter_deg, "std of the smooth roll jitter [deg]");
    v("pitch_jitter_deg", pitch_jitter_deg, "std of the smooth pitch jitter [deg]");
    v("yaw_jitter_deg", yaw_jitter_deg, "std of the smooth yaw jitter [deg]");
    v("height_jitter", height_jitter, "std of the smooth height jitter [m]");
    v("look_ahead", look_ahead, "look at the path point this far ahead [m] (turns start early, like a walker); 0 = tangent");
    v("start_time", start_time, "timestamp of the first frame [s]");
    v("seed", seed, "seed of the jitter");
  }
  void check() const;
};

/// Length of the rounded path [m].
double path_length(const Path& path);

/// Camera poses at 1/fps intervals. On an open path the camera stops at the
/// end when more frames are asked for than the path holds. Throws
/// popslam::Error when the scene has no path.
Trajectory generate_trajectory(const Scene& scene, const TrajectoryOptions& opt);

/// T_world_cam for a camera at `position` with heading yaw (radians, from
/// world x towards y), pitch down and roll (radians).
SE3 camera_pose(const Eigen::Vector3d& position, double yaw, double pitch_down, double roll);

}  // namespace popslam::synth
