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

/// Reads a trajectory; malformed lines (wrong column count, non-numbers,
/// NaN/inf), quaternions with | |q| - 1 | > 0.01 (or KITTI blocks that are not
/// a rotation within 0.01) and timestamps that go back in time throw
/// InputError with the file and line. A repeated timestamp (TUM ground truth
/// has a few, from 0.1 ms rounding) keeps the later line, as the TUM tools do.
/// Comments (#) and blank lines are skipped; separators may be spaces, tabs or
/// commas in every format. EuRoC stamps are integer ns, converted to the
/// nearest double in seconds; extra EuRoC columns are ignored.
/// An empty file gives an empty trajectory; a missing file is InputError(path, 0).
Trajectory read_trajectory(const std::string& path, TrajectoryFormat fmt = TrajectoryFormat::kTum);
/// Writes stamps with %.9f (TUM; EuRoC as integer ns) and every other number
/// with the shortest text that reads back to the same double. KITTI drops the
/// stamps. Throws InputError(path, 0) when the file cannot be written.
void write_trajectory(const std::string& path, const Trajectory& traj,
                      TrajectoryFormat fmt = TrajectoryFormat::kTum);

}  // namespace popslam
