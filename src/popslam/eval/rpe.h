#pragma once
// Relative pose error (RPE), as TUM evaluate_rpe.py --fixed_delta, except
// that poses are first associated by timestamp (see trajectory_match.h)
// instead of evaluate_rpe.py's nearest-GT-stamp lookup with a 2x median GT
// interval gate, and that every pair is used (no random subsampling to
// max_pairs; evaluate_rpe.py only subsamples beyond 10000 pairs).
//
// Pair selection, on the associated list k = 0..n-1 in estimate-time order
// (P_k estimated pose, Q_k ground-truth pose, T_world_cam):
//  - index_k = k (unit f, frames), t_est,k (unit s, seconds), or the
//    distance travelled along the estimate, sum_{l<=k} ||p_est,l - p_est,l-1||
//    (unit m, metres of the estimate: meaningful only for a metric estimate);
//  - for every i, j = the k whose index_k is closest to index_i + delta (ties:
//    the lower k); the pair (i, j) is kept unless j = n-1. That last rule is
//    evaluate_rpe.py's guard against targets beyond the end; as there, it also
//    drops a pair that lands exactly on the last pose. A pair with j <= i is
//    dropped too (unit m: an estimate that stops moving has nothing delta
//    ahead; the closest k would be behind i).
// Error of a pair (evaluate_rpe.py's ominus order, ominus(a, b) = a^-1 b):
//   E = (P_j^-1 P_i)^-1 (Q_j^-1 Q_i)
//   translational error = ||t(E)|| [m], rotational error = angle(R(E)) [deg]
//   (evaluate_rpe.py's arccos((tr R - 1)/2), computed as 2 atan2(|v|, |w|) of
//   the quaternion, which is the same angle without arccos's loss near 0).
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "popslam/core/enum_names.h"
#include "popslam/core/error_stats.h"
#include "popslam/io/trajectory.h"

namespace popslam {

enum class DeltaUnit { kFrames, kSeconds, kMetres };
constexpr std::array<EnumName<DeltaUnit>, 3> enum_names(DeltaUnit) {
  return {{{"f", DeltaUnit::kFrames}, {"s", DeltaUnit::kSeconds}, {"m", DeltaUnit::kMetres}}};
}

struct RpeOptions {
  double delta = 1.0;
  DeltaUnit delta_unit = DeltaUnit::kSeconds;
  double max_diff = 0.02;

  template <class V>
  void visit(V& v) {
    v("delta", delta, "pair spacing, in delta_unit (TUM default 1); a positive integer for frames");
    v("delta_unit", delta_unit, "unit of delta: f (frames) | s (seconds) | m (metres travelled by the estimate)");
    v("max_diff", max_diff, "maximum |t_gt - t_est| for two poses to be associated [s] (TUM default 0.02)");
  }
  void check() const;  // throws popslam::Error
};

struct RpePair {
  std::size_t i = 0, j = 0;    // indices into the associated list
  double t_i = 0, t_j = 0;     // estimate stamps [s]
  double trans_error = 0;      // ||t(E)|| [m]
  double rot_error_deg = 0;    // angle(E) [deg]
};

struct RpeResult {
  ErrorStats trans;    // [m]
  ErrorStats rot_deg;  // [deg]
  std::size_t associated = 0;
  std::vector<RpePair> pairs;
};

/// Throws popslam::Error when no pose associates or no pair fits (delta too
/// large for the trajectory).
RpeResult compute_rpe(const Trajectory& gt, const Trajectory& est, const RpeOptions& opt);

/// Reads both files (same format) and computes the RPE; errors name the files.
RpeResult evaluate_rpe_files(const std::string& gt_path, const std::string& est_path, TrajectoryFormat fmt,
                             const RpeOptions& opt);

/// Human-readable lines or, with json, one JSON object with exactly the keys
/// trans_{rmse,mean,median,std,min,max}, rot_{rmse,...,max} (degrees), pairs.
std::string rpe_report(const RpeResult& r, bool json);

}  // namespace popslam
