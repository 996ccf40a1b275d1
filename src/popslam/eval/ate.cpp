#include "popslam/eval/ate.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <sstream>

#include "popslam/core/error.h"
#include "popslam/eval/trajectory_match.h"

namespace popslam {

void AteOptions::check() const {
  if (!(max_diff > 0)) throw Error("ate: max_diff must be > 0 s");
}

AteResult compute_ate(const Trajectory& gt, const Trajectory& est, const AteOptions& opt) {
  opt.check();
  AteResult r;
  r.matches = match_trajectories(gt, est, opt.max_diff);
  const std::size_t n = r.matches.size();
  Eigen::Matrix3Xd P_gt(3, n), P_est(3, n);
  for (std::size_t k = 0; k < n; ++k) {
    P_gt.col(k) = gt[r.matches[k].first].T_world_cam.translation();
    P_est.col(k) = est[r.matches[k].second].T_world_cam.translation();
  }
  r.alignment = align_points(P_est, P_gt, opt.align);
  r.scale = r.alignment.s;
  r.pairs = n;
  r.errors.resize(n);
  for (std::size_t k = 0; k < n; ++k) r.errors[k] = (P_gt.col(k) - r.alignment.apply(P_est.col(k))).norm();
  for (std::size_t k = 1; k < n; ++k) r.gt_length += (P_gt.col(k) - P_gt.col(k - 1)).norm();
  r.stats = compute_error_stats(r.errors);
  return r;
}

AteResult evaluate_ate_files(const std::string& gt_path, const std::string& est_path, TrajectoryFormat fmt,
                             const AteOptions& opt) {
  opt.check();
  return evaluate_trajectory_files(gt_path, est_path, fmt, [&](const Trajectory& gt, const Trajectory& est) {
    try {
      return compute_ate(gt, est, opt);
    } catch (const DegenerateGroundTruth& e) {
      throw InputError(gt_path, 0, std::string(e.what()) + " (estimate: " + est_path + ")");
    }
  });
}

std::string ate_report(const AteResult& r, bool json) {
  if (json) {
    nlohmann::json j = {{"pairs", r.pairs}, {"scale", r.scale}, {"gt_length", r.gt_length}};
    put_error_stats(j, "", r.stats);
    return j.dump() + "\n";
  }
  std::ostringstream os;
  print_error_stats(os, "", r.stats, " m", 10);
  char buf[128];
  std::snprintf(buf, sizeof(buf), "%-10s %zu\n%-10s %.6f\n%-10s %.6f m\n", "pairs", r.pairs, "scale", r.scale,
                "gt_length", r.gt_length);
  os << buf;
  return os.str();
}

}  // namespace popslam
