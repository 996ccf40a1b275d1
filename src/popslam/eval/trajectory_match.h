#pragma once
// Association of an estimated trajectory with ground truth by timestamp,
// exactly as TUM associate.py (see io/associate.h), shared by ATE and RPE.
#include <cstddef>
#include <utility>
#include <vector>

#include "popslam/io/trajectory.h"

namespace popslam {

/// (gt index, est index) pairs with |t_gt - t_est| < max_diff, chosen greedily
/// by increasing difference, sorted by gt index. Throws popslam::Error when no
/// pair associates (message gives both time ranges, the usual cause).
std::vector<std::pair<std::size_t, std::size_t>> match_trajectories(const Trajectory& gt, const Trajectory& est,
                                                                    double max_diff);

}  // namespace popslam
