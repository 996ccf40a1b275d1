#include "popslam/eval/rpe.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "popslam/core/error.h"
#include "popslam/eval/trajectory_match.h"

namespace popslam {

void RpeOptions::check() const {
  if (!(delta > 0) || !std::isfinite(delta)) throw Error("rpe: delta must be > 0");
  if (delta_unit == DeltaUnit::kFrames && delta != std::round(delta))
    throw Error("rpe: a delta in frames must be an integer");
  if (!(max_diff > 0)) throw Error("rpe: max_diff must be > 0 s");
}

namespace {
// Closest element of the non-decreasing `index` to x; ties go to the lower k.
std::size_t closest(const std::vector<double>& index, double x) {
  const auto it = std::lower_bound(index.begin(), index.end(), x);
  std::size_t k = static_cast<std::size_t>(it - index.begin());
  if (k == index.size() || (k > 0 && x - index[k - 1] <= index[k] - x)) {
    // The lower neighbour wins; of a run of equal entries (a pause, unit m) the first.
    k = static_cast<std::size_t>(std::lower_bound(index.begin(), index.end(), index[k - 1]) - index.begin());
  }
  return k;
}
}  // namespace

RpeResult compute_rpe(const Trajectory& gt, const Trajectory& est, const RpeOptions& opt) {
  opt.check();
  const DeltaUnit unit = opt.delta_unit;
  auto m = match_trajectories(gt, est, opt.max_diff);
  std::sort(m.begin(), m.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
  const std::size_t n = m.size();

  std::vector<double> index(n);
  for (std::size_t k = 0; k < n; ++k) {
    switch (unit) {
      case DeltaUnit::kFrames: index[k] = static_cast<double>(k); break;
      case DeltaUnit::kSeconds: index[k] = est[m[k].second].t; break;
      case DeltaUnit::kMetres:
        index[k] = k == 0 ? 0.0
                          : index[k - 1] + (est[m[k].second].T_world_cam.translation() -
                                            est[m[k - 1].second].T_world_cam.translation())
                                               .norm();
        break;
    }
  }

  RpeResult r;
  r.associated = n;
  std::vector<double> te, re;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = closest(index, index[i] + opt.delta);
    // j <= i: nothing lies delta ahead (unit m: the estimate stops moving), and
    // a pose paired with itself or an earlier one is no relative error.
    if (j == n - 1 || j <= i) continue;
    const SE3& Pi = est[m[i].second].T_world_cam;
    const SE3& Pj = est[m[j].second].T_world_cam;
    const SE3& Qi = gt[m[i].first].T_world_cam;
    const SE3& Qj = gt[m[j].first].T_world_cam;
    const SE3 E = (Pj.inverse() * Pi).inverse() * (Qj.inverse() * Qi);
    RpePair p;
    p.i = i;
    p.j = j;
    p.t_i = est[m[i].second].t;
    p.t_j = est[m[j].second].t;
    p.trans_error = E.translation().norm();
    const auto q = E.quaternion();
    p.rot_error_deg = 2.0 * std::atan2(q.vec().norm(), std::abs(q.w())) * 180.0 / M_PI;
    te.push_back(p.trans_error);
    re.push_back(p.rot_error_deg);
    r.pairs.push_back(p);
  }
  if (r.pairs.empty()) {
    std::ostringstream os;
    os << "no pose pair is " << opt.delta << " " << enum_name(opt.delta_unit) << " apart among the " << n
       << " associated poses (delta too large?";
    if (unit == DeltaUnit::kMetres && n > 0) os << " the estimate travels " << index[n - 1] << " m in all";
    os << ")";
    throw Error(os.str());
  }
  r.trans = compute_error_stats(te);
  r.rot_deg = compute_error_stats(re);
  return r;
}

RpeResult evaluate_rpe_files(const std::string& gt_path, const std::string& est_path, TrajectoryFormat fmt,
                             const RpeOptions& opt) {
  opt.check();
  return evaluate_trajectory_files(gt_path, est_path, fmt,
                                   [&](const Trajectory& gt, const Trajectory& est) { return compute_rpe(gt, est, opt); });
}

std::string rpe_report(const RpeResult& r, bool json) {
  if (json) {
    nlohmann::json j = {{"pairs", r.pairs.size()}};
    put_error_stats(j, "trans_", r.trans);
    put_error_stats(j, "rot_", r.rot_deg);
    return j.dump() + "\n";
  }
  std::ostringstream os;
  print_error_stats(os, "trans_", r.trans, " m", 13);
  print_error_stats(os, "rot_", r.rot_deg, " deg", 13);
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%-13s %zu\n", "pairs", r.pairs.size());
  os << buf;
  return os.str();
}

}  // namespace popslam
