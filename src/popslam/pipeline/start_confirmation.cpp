#include "popslam/pipeline/start_confirmation.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "popslam/geometry/so3.h"

namespace popslam {

namespace {

constexpr double kDeg = M_PI / 180.0;
// Fewer agreeing keyframes cannot outvote one wrong image: with two, a
// wrong start and one wrong keyframe would be a tie.
constexpr int kMinAgreeing = 3;

}  // namespace

StartConfirmation confirm_start(const std::vector<GravitySample>& samples, const StartOptions& opt) {
  StartConfirmation c;
  std::vector<Eigen::Vector3d> up;
  for (const GravitySample& s : samples) {
    const Eigen::Vector3d w = s.R_world_cam * s.up_cam;
    if (w.allFinite() && w.norm() > 0) up.push_back(w.normalized());
  }
  c.samples = static_cast<int>(up.size());
  if (c.samples < kMinAgreeing) {
    c.message = fmt::format("{} keyframes with a vertical vanishing point, {} needed", c.samples, kMinAgreeing);
    return c;
  }
  // The medoid (least summed angle to the others) is the robust centre.
  std::size_t centre = 0;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < up.size(); ++i) {
    double sum = 0;
    for (const Eigen::Vector3d& u : up) sum += angle_between_directions(up[i], u);
    if (sum < best) best = sum, centre = i;
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> in;
  for (const Eigen::Vector3d& u : up)
    if (angle_between_directions(u, up[centre]) <= opt.confirm_gate_deg * kDeg) in.push_back(u), mean += u;
  c.outliers = c.samples - static_cast<int>(in.size());
  if (static_cast<int>(in.size()) < kMinAgreeing || 2 * in.size() <= up.size()) {
    c.message = fmt::format("only {} of {} keyframes' gravity agree within {} deg", in.size(), up.size(),
                            opt.confirm_gate_deg);
    return c;
  }
  mean.normalize();
  double ss = 0;
  for (const Eigen::Vector3d& u : in) ss += std::pow(angle_between_directions(u, mean), 2);
  const double n = static_cast<double>(in.size());
  c.decided = true;
  c.up_world = mean;
  c.up_start_cam = (samples.front().R_world_cam.transpose() * mean).normalized();
  c.correction_deg = angle_between_directions(mean, Eigen::Vector3d::UnitZ()) / kDeg;
  c.sigma_deg = std::sqrt(ss / (n - 1)) / std::sqrt(n) / kDeg;
  // Only a correction both large and well above the consensus's own error
  // re-runs the start: the consensus carries the rotations' errors too
  // (docs/start.md: up to 5 deg from the truth on rendered sequences whose
  // single-image start was within 1.5 deg), so it cannot refine a good
  // start, only catch a wrong one.
  c.confirmed = c.correction_deg <= std::max(opt.restart_deg, 3 * c.sigma_deg);
  c.message = fmt::format("{} of {} keyframes agree: the start's gravity is {:.2f} deg from their consensus "
                          "(standard error {:.2f} deg)",
                          in.size(), up.size(), c.correction_deg, c.sigma_deg);
  return c;
}

}  // namespace popslam
