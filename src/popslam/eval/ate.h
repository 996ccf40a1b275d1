#pragma once
// Absolute trajectory error (ATE), as TUM evaluate_ate.py:
//  1. associate estimate and ground-truth stamps (TUM associate.py, see
//     io/associate.h: pairs with |t_gt - t_est| < max_diff, greedy by
//     increasing difference, sorted by t_gt);
//  2. align the estimated positions to the GT positions (eval/alignment.h);
//  3. e_i = || p_gt,i - (s R p_est,i + t) || over the associated poses.
// Only positions enter (as in evaluate_ate.py); orientations do not.
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "popslam/core/error_stats.h"
#include "popslam/eval/alignment.h"
#include "popslam/io/trajectory.h"

namespace popslam {

struct AteOptions {
  AlignMode align = AlignMode::kSe3;
  double max_diff = 0.02;

  template <class V>
  void visit(V& v) {
    v("align", align, "alignment of the estimate to ground truth: none | se3 (Horn) | sim3 (Umeyama, with scale)");
    v("max_diff", max_diff, "maximum |t_gt - t_est| for two poses to be associated [s] (TUM default 0.02)");
  }
  void check() const;  // throws popslam::Error
};

struct AteResult {
  ErrorStats stats;        // of e_i [m]
  std::size_t pairs = 0;   // associated poses
  double scale = 1.0;      // s of the alignment (1 unless sim3)
  double gt_length = 0.0;  // GT path length over the associated poses, sum ||p_gt,k+1 - p_gt,k|| [m]
  PointAlignment alignment;
  std::vector<std::pair<std::size_t, std::size_t>> matches;  // (gt index, est index), sorted by gt stamp
  std::vector<double> errors;                                // e_i, in match order
};

/// Throws popslam::Error when no pose associates or the alignment is
/// undetermined (evaluate_ate_files turns it into an InputError naming the files).
AteResult compute_ate(const Trajectory& gt, const Trajectory& est, const AteOptions& opt);

/// Reads both files (same format) and computes the ATE; errors name the files.
AteResult evaluate_ate_files(const std::string& gt_path, const std::string& est_path, TrajectoryFormat fmt,
                             const AteOptions& opt);

/// Human-readable lines ("rmse 0.012345 m", ...) or, with json, one JSON
/// object with exactly the keys rmse mean median std min max pairs scale gt_length.
std::string ate_report(const AteResult& r, bool json);

}  // namespace popslam
