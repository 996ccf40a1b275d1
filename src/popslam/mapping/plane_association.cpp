#include "popslam/core/option_checks.h"
#include "popslam/mapping/plane_association.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "popslam/core/error.h"

namespace popslam {

void AssociationOptions::check() const {
  auto fail = [](const char* what) { throw Error(std::string("association options: ") + what); };
  if (!(max_angle_deg > 0 && max_angle_deg <= 180)) fail("max_angle_deg must be in (0, 180]");
  if (!(max_distance > 0)) fail("max_distance must be > 0");
  if (!(min_overlap <= 1)) fail("min_overlap must be <= 1");
  if (max_age < 0) fail("max_age must be >= 0");
  require_each("association options", {{"w_angle", w_angle}, {"w_distance", w_distance}, {"w_overlap", w_overlap}},
               [](double w) { return w >= 0; }, ">= 0");
}

namespace {

Eigen::Vector3d centroid(const std::vector<Eigen::Vector3d>& pts) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : pts) c += p;
  return pts.empty() ? c : Eigen::Vector3d(c / static_cast<double>(pts.size()));
}

// [min, max] of the points along axis e.
std::pair<double, double> extent(const std::vector<Eigen::Vector3d>& pts, const Eigen::Vector3d& e) {
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& p : pts) {
    lo = std::min(lo, p.dot(e));
    hi = std::max(hi, p.dot(e));
  }
  return {lo, hi};
}

}  // namespace

std::optional<MatchMetrics> match_plane(const PlaneObservation& m, const Landmark& L,
                                        const AssociationOptions& opt) {
  if (m.label != L.label) return std::nullopt;
  MatchMetrics r;
  const Eigen::Vector3d nL = L.plane_world.oriented_towards(L.normal_hint).normal();
  const double c = std::clamp(m.plane_world.normal().dot(nL), -1.0, 1.0);
  r.angle_deg = std::acos(c) * 180.0 / M_PI;
  if (!(r.angle_deg <= opt.max_angle_deg)) return std::nullopt;

  const Plane pL = L.plane_world.oriented_towards(L.normal_hint);
  if (!m.polygon_world.empty()) {
    r.distance = std::abs(pL.signed_distance(centroid(m.polygon_world)));
  } else {
    // No extent: compare the offsets along the shared normal direction.
    const Plane pm = m.plane_world.oriented_towards(nL);
    r.distance = std::abs(pm.offset() - pL.offset());
  }
  if (!(r.distance <= opt.max_distance)) return std::nullopt;

  if (L.label == PlaneLabel::kWall && !m.polygon_world.empty() && !L.polygon_world.empty()) {
    Eigen::Vector3d e1, e2;
    plane_basis(nL, e1, e2);
    const auto [a0, a1] = extent(L.polygon_world, e1);
    const auto [b0, b1] = extent(m.polygon_world, e1);
    const double inter = std::min(a1, b1) - std::max(a0, b0);
    const double shorter = std::max(1e-9, std::min(a1 - a0, b1 - b0));
    r.overlap = std::clamp(inter / shorter, 0.0, 1.0);
    r.gap = std::max(0.0, -inter);
    if (opt.min_overlap >= 0 && r.overlap < opt.min_overlap) return std::nullopt;
    if (opt.max_gap >= 0 && r.gap > opt.max_gap) return std::nullopt;
  }
  r.score = opt.w_angle * r.angle_deg / opt.max_angle_deg + opt.w_distance * r.distance +
            opt.w_overlap * (1.0 - r.overlap);
  if (!std::isfinite(r.score)) return std::nullopt;
  return r;
}

std::vector<int> associate_planes(const std::vector<PlaneObservation>& measurements, const LandmarkMap& map,
                                  int keyframe, const AssociationOptions& opt) {
  std::vector<std::tuple<double, int, int>> cands;  // (score, measurement, landmark)
  for (int i = 0; i < static_cast<int>(measurements.size()); ++i) {
    for (const Landmark& L : map.landmarks()) {
      if (L.last_seen < keyframe - opt.max_age || L.merged_into >= 0) continue;
      if (const auto r = match_plane(measurements[static_cast<std::size_t>(i)], L, opt)) {
        cands.emplace_back(r->score, i, L.id);
      }
    }
  }
  std::sort(cands.begin(), cands.end());
  std::vector<int> out(measurements.size(), -1);
  std::vector<char> taken(map.size(), 0);
  for (const auto& [score, i, id] : cands) {
    if (out[static_cast<std::size_t>(i)] >= 0 || taken[static_cast<std::size_t>(id)]) continue;
    out[static_cast<std::size_t>(i)] = id;
    taken[static_cast<std::size_t>(id)] = 1;
  }
  return out;
}

}  // namespace popslam
