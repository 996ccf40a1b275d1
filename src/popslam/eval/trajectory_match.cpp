#include "popslam/eval/trajectory_match.h"

#include <sstream>

#include "popslam/core/error.h"
#include "popslam/io/associate.h"

namespace popslam {

std::vector<std::pair<std::size_t, std::size_t>> match_trajectories(const Trajectory& gt, const Trajectory& est,
                                                                    double max_diff) {
  std::vector<double> a(gt.size()), b(est.size());
  for (std::size_t k = 0; k < gt.size(); ++k) a[k] = gt[k].t;
  for (std::size_t k = 0; k < est.size(); ++k) b[k] = est[k].t;
  auto m = associate_stamps(a, b, max_diff);
  if (m.empty()) {
    std::ostringstream os;
    os.precision(16);
    os << "no estimated pose is within " << max_diff << " s of a ground-truth pose (estimate: " << est.size()
       << " poses";
    if (!est.empty()) os << ", t in [" << est.front().t << ", " << est.back().t << "]";
    os << "; ground truth: " << gt.size() << " poses";
    if (!gt.empty()) os << ", t in [" << gt.front().t << ", " << gt.back().t << "]";
    os << ")";
    throw Error(os.str());
  }
  return m;
}

}  // namespace popslam
