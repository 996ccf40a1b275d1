#include "popslam/pipeline/topdown_plot.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <spdlog/spdlog.h>
#include <string>

#include "popslam/pipeline/outputs.h"

namespace popslam {
namespace {

// Coordinates beyond this are not drawn: a diverged run or a GT in another
// frame would otherwise blow the extent up (and the 1 m grid with it).
constexpr double kFarM = 1e6;

bool drawable(const Eigen::Vector2d& p) { return p.allFinite() && p.cwiseAbs().maxCoeff() <= kFarM; }

// A wall's footprint: the extreme points of its polygon along the wall's
// horizontal direction (a vertical plane's polygon projects onto one line).
bool wall_footprint(const Landmark& L, Eigen::Vector2d& a, Eigen::Vector2d& b) {
  if (L.label != PlaneLabel::kWall || L.polygon_world.size() < 2) return false;
  const Eigen::Vector3d n = L.plane_world.normal();
  Eigen::Vector2d dir(-n.y(), n.x());
  if (!(dir.norm() > 1e-6) || !dir.allFinite()) return false;
  dir.normalize();
  double lo = 1e300, hi = -1e300;
  for (const Eigen::Vector3d& X : L.polygon_world) {
    if (!X.allFinite()) return false;
    const double s = dir.dot(X.head<2>());
    if (s < lo) lo = s, a = X.head<2>();
    if (s > hi) hi = s, b = X.head<2>();
  }
  return hi > lo;
}

}  // namespace

TopdownPlot render_topdown(const Trajectory& est, const Trajectory& gt, const std::vector<Landmark>& landmarks,
                           const TopdownOptions& opt) {
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> walls;
  std::vector<int> wall_ids;
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  const auto grow = [&](const Eigen::Vector2d& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  };
  std::size_t skipped = 0;
  for (const Trajectory* t : {&est, &gt})
    for (const StampedPose& p : *t) {
      if (drawable(p.T_world_cam.translation().head<2>())) grow(p.T_world_cam.translation().head<2>());
      else ++skipped;
    }
  // Walls within the trajectory's box grown by its size (at least 5 m) set
  // the extent; a far, wrongly popped wall would shrink everything else (it
  // is still drawn, clipped at the border).
  const bool any_pose = hi.x() >= lo.x();
  const double reach = any_pose ? std::max(5.0, (hi - lo).maxCoeff()) : 0;
  const Eigen::Vector2d box_lo = lo.array() - reach, box_hi = hi.array() + reach;
  const auto inside = [&](const Eigen::Vector2d& p) {
    return !any_pose || ((p.array() >= box_lo.array()).all() && (p.array() <= box_hi.array()).all());
  };
  for (const Landmark& L : landmarks) {
    Eigen::Vector2d a, b;
    if (!wall_footprint(L, a, b)) continue;
    if (!drawable(a) || !drawable(b)) {
      ++skipped;
      continue;
    }
    walls.emplace_back(a, b);
    wall_ids.push_back(L.id);
    if (inside(a)) grow(a);
    if (inside(b)) grow(b);
  }
  if (skipped > 0) spdlog::warn("top-down plot: {} poses or walls beyond {:g} m (or not finite) not drawn", skipped, kFarM);
  if (!(hi.x() >= lo.x())) lo = hi = Eigen::Vector2d::Zero();  // nothing to draw
  // At least 1 m each way, centred.
  const Eigen::Vector2d c = 0.5 * (lo + hi);
  const Eigen::Vector2d half = (0.5 * (hi - lo)).cwiseMax(Eigen::Vector2d::Constant(0.5));
  lo = c - half, hi = c + half;

  TopdownPlot plot;
  const int inner = std::max(opt.max_side_px - 2 * opt.margin_px, 50);
  plot.px_per_m = inner / (2 * half.maxCoeff());
  const int w = static_cast<int>(std::ceil(2 * half.x() * plot.px_per_m)) + 2 * opt.margin_px;
  const int legend = 24;  // a band above the plot for the legend
  const int h = static_cast<int>(std::ceil(2 * half.y() * plot.px_per_m)) + 2 * opt.margin_px + legend;
  plot.u0 = opt.margin_px - plot.px_per_m * lo.x();
  plot.v0 = opt.margin_px + legend + plot.px_per_m * hi.y();
  plot.image = cv::Mat(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::Mat& img = plot.image;
  const auto px = [&](const Eigen::Vector2d& p) {
    const cv::Point2d q = plot.to_px(p.x(), p.y());
    const auto i = [](double x) { return static_cast<int>(std::lround(std::clamp(x, -1e6, 1e6))); };  // clipped later
    return cv::Point(i(q.x), i(q.y));
  };

  // 1 m grid; a coarser power of ten when 1 m lines would be under 4 px apart.
  const cv::Scalar grid(225, 225, 225);
  const double step = std::pow(10.0, std::max(0.0, std::ceil(std::log10(4.0 / plot.px_per_m))));
  for (double x = step * std::ceil(lo.x() / step); x <= hi.x(); x += step)
    cv::line(img, px({x, lo.y()}), px({x, hi.y()}), grid, 1);
  for (double y = step * std::ceil(lo.y() / step); y <= hi.y(); y += step)
    cv::line(img, px({lo.x(), y}), px({hi.x(), y}), grid, 1);

  // Walls past the extent are clipped below the legend's band.
  const cv::Rect area(0, legend + 3, w, h - legend - 3);
  for (std::size_t i = 0; i < walls.size(); ++i) {
    const cv::Vec3b col = plane_color(wall_ids[i]);
    cv::Point a = px(walls[i].first), b = px(walls[i].second);
    if (cv::clipLine(area, a, b)) cv::line(img, a, b, cv::Scalar(col[0], col[1], col[2]), 3, cv::LINE_AA);
  }
  const auto path = [&](const Trajectory& t, const cv::Scalar& col) {
    for (std::size_t k = 1; k < t.size(); ++k) {
      const Eigen::Vector3d a = t[k - 1].T_world_cam.translation(), b = t[k].T_world_cam.translation();
      if (drawable(a.head<2>()) && drawable(b.head<2>()))
        cv::line(img, px(a.head<2>()), px(b.head<2>()), col, 2, cv::LINE_AA);
    }
  };
  path(gt, cv::Scalar(0, 0, 0));
  path(est, cv::Scalar(0, 0, 220));
  if (!est.empty() && drawable(est.front().T_world_cam.translation().head<2>()))
    cv::circle(img, px(est.front().T_world_cam.translation().head<2>()), 5, cv::Scalar(0, 160, 0), cv::FILLED);

  // Scale bar (1 m) and legend.
  const cv::Point bar0(opt.margin_px, h - opt.margin_px / 2);
  cv::line(img, bar0, bar0 + cv::Point(static_cast<int>(std::lround(plot.px_per_m)), 0), cv::Scalar(0, 0, 0), 2);
  cv::putText(img, "1 m", bar0 + cv::Point(4, -6), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(img, gt.empty() ? "estimate (red), walls" : "estimate (red), ground truth (black), walls",
              cv::Point(opt.margin_px, 20), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  return plot;
}

}  // namespace popslam
