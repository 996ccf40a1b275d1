#pragma once
// Association of an estimated trajectory with ground truth by timestamp,
// exactly as TUM associate.py (see io/associate.h), shared by ATE and RPE.
#include <cstddef>
#include <utility>
#include <vector>

#include <string>

#include "popslam/core/error.h"
#include "popslam/io/trajectory.h"

namespace popslam {

/// (gt index, est index) pairs with |t_gt - t_est| < max_diff, chosen greedily
/// by increasing difference, sorted by gt index. Throws popslam::Error when no
/// pair associates (message gives both time ranges, the usual cause).
std::vector<std::pair<std::size_t, std::size_t>> match_trajectories(const Trajectory& gt, const Trajectory& est,
                                                                    double max_diff);

/// Reads both trajectory files and runs compute(gt, est); an evaluation error
/// that is not already an InputError is re-thrown naming the estimate file
/// (and the ground truth), so the CLI reports which input was at fault.
template <class Compute>
auto evaluate_trajectory_files(const std::string& gt_path, const std::string& est_path, TrajectoryFormat fmt,
                               Compute&& compute) {
  const Trajectory gt = read_trajectory(gt_path, fmt);
  const Trajectory est = read_trajectory(est_path, fmt);
  try {
    return compute(gt, est);
  } catch (const InputError&) {
    throw;
  } catch (const Error& e) {
    throw InputError(est_path, 0, std::string(e.what()) + " (ground truth: " + gt_path + ")");
  }
}

}  // namespace popslam
