#pragma once
// Trajectories: timestamped camera-to-world poses T_world_cam.
// Formats: TUM ("t tx ty tz qx qy qz qw"), KITTI (12 numbers, row-major 3x4,
// no timestamps: index i gets t = i), EuRoC CSV (ns timestamp, p xyz, q wxyz).
#include <string>
#include <vector>

#include "popslam/geometry/se3.h"

namespace popslam {

struct StampedPose {
  double t = 0;  // seconds
  SE3 T_world_cam;
};

using Trajectory = std::vector<StampedPose>;

enum class TrajectoryFormat { kTum, kKitti, kEuroc };

/// Parses "tum", "kitti", "euroc" (throws popslam::Error otherwise).
TrajectoryFormat parse_trajectory_format(const std::string& name);

/// Reads a trajectory; malformed lines and non-monotonic timestamps throw
/// InputError with the file and line. Comments (#) and blank lines skipped;
/// TUM separators may be spaces, tabs or commas.
Trajectory read_trajectory(const std::string& path, TrajectoryFormat fmt = TrajectoryFormat::kTum);
void write_trajectory(const std::string& path, const Trajectory& traj,
                      TrajectoryFormat fmt = TrajectoryFormat::kTum);

}  // namespace popslam
