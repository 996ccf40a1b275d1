#pragma once
// Synthetic corridor for backend tests and benchmarks (not used at run time
// by the pipeline): a straight corridor along world +y with a ground plane,
// left/right walls split into short segments (one landmark each, slightly
// jittered like real pop-up walls), optional perpendicular faces (door frames,
// pillars) and an optional end wall. The camera walks along the corridor
// looking forward (+y), 1 m above the floor, with a gentle yaw/pitch wiggle.
// Without faces and end wall, translation along y is unobserved by planes
// (Pop-up SLAM Sec. V's degenerate corridor).
#include <cstdint>
#include <vector>

#include "popslam/backend/plane_graph.h"
#include "popslam/geometry/plane.h"
#include "popslam/geometry/plane_label.h"
#include "popslam/geometry/se3.h"

namespace popslam {

struct CorridorOptions {
  int keyframes = 100;
  double spacing = 0.2;           // [m] between keyframes
  double width = 2.0;             // [m]
  double segment_length = 1.5;    // [m] wall landmark length
  double face_every = 4.0;        // [m] between perpendicular faces, 0 = none
  bool end_wall = true;           // wall across the corridor beyond the last pose
  double end_wall_gap = 2.0;      // [m] from the last pose to the end wall
  double end_wall_view = 30.0;    // [m] the end wall is seen from closer than this
  double view_min = 0.3, view_max = 6.0;  // [m] along-corridor visibility ahead
  double camera_height = 1.0;     // [m]
  double wall_jitter_deg = 1.0;   // per-segment normal jitter [deg]
  double wall_jitter_offset = 0.05;  // per-segment offset jitter [m]
  double odom_sigma_xyz = 0.02;      // odometry noise per step [m]
  double odom_sigma_rpy_deg = 0.5;   // odometry noise per step [deg]
  double measurement_noise = 0.0;    // scale of PlaneNoiseOptions sigmas on measurements (0 = exact)
  std::uint64_t seed = 1;
};

struct CorridorObservation {
  int plane = -1;    // index into CorridorData::planes
  Plane z_cam;       // (noisy) measurement
  double distance = 0;  // camera centre to plane [m]
};

struct CorridorData {
  std::vector<SE3> true_poses;  // T_world_cam
  std::vector<SE3> odometry;    // noisy T_{k-1}_k; odometry[0] = identity
  std::vector<Plane> true_planes;
  std::vector<PlaneLabel> labels;  // planes[0] is the ground
  std::vector<std::vector<CorridorObservation>> observations;  // per keyframe
};

CorridorData make_corridor(const CorridorOptions& opt, const PlaneNoiseOptions& noise = {});

/// Feeds a corridor into a graph as a front end would: pose k initialised by
/// chaining the noisy odometry on the current estimate of pose k-1, a plane
/// landmark created at its first observation (pi_w from the estimated pose),
/// ground prior, pose prior on pose 0, odometry factors with the generator's
/// sigmas and plane measurements with the distance noise model. Calls
/// optimize_incremental() after every keyframe when `incremental`. Returns the
/// graph's plane id of each corridor plane (-1 = never seen).
std::vector<PlaneId> feed_corridor(const CorridorData& data, const CorridorOptions& opt,
                                   const PlaneNoiseOptions& noise, PlaneGraph& graph, bool incremental);

}  // namespace popslam
