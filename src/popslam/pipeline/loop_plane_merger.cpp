#include "popslam/pipeline/loop_plane_merger.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

namespace popslam {

namespace {
constexpr double kDeg = M_PI / 180.0;

Eigen::Vector3d centre(const std::vector<Eigen::Vector3d>& poly) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& X : poly) c += X;
  return c / static_cast<double>(poly.size());
}

// Overlap of the extents' intervals along an in-plane axis [m] (negative: a gap).
double overlap_along(const Eigen::Vector3d& axis, const std::vector<Eigen::Vector3d>& a,
                     const std::vector<Eigen::Vector3d>& b) {
  auto range = [&](const std::vector<Eigen::Vector3d>& p) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const Eigen::Vector3d& X : p) lo = std::min(lo, X.dot(axis)), hi = std::max(hi, X.dot(axis));
    return std::make_pair(lo, hi);
  };
  const auto [a0, a1] = range(a);
  const auto [b0, b1] = range(b);
  return std::min(a1, b1) - std::max(a0, b0);
}

// The landmarks measured by keyframes [k - n, k + n].
std::set<int> landmarks_near(const KeyframeStore& kfs, int k, int n) {
  std::set<int> out;
  const int last = static_cast<int>(kfs.size()) - 1;
  for (int i = std::max(0, k - n); i <= std::min(last, k + n); ++i)
    for (int id : kfs[static_cast<std::size_t>(i)].landmark) out.insert(id);
  return out;
}
}  // namespace

bool same_plane(const Landmark& a, const Landmark& b, const PlaneMergeOptions& opt) {
  if (a.id == b.id || a.label != b.label || a.label == PlaneLabel::kGround || a.merged_into >= 0 ||
      b.merged_into >= 0 || a.polygon_world.size() < 3 || b.polygon_world.size() < 3)
    return false;
  const Plane pa = a.plane_world.oriented_towards(a.normal_hint), pb = b.plane_world.oriented_towards(b.normal_hint);
  if (!pa.coeffs().allFinite() || !pb.coeffs().allFinite()) return false;
  if (pa.normal().dot(pb.normal()) < std::cos(opt.max_angle_deg * kDeg)) return false;
  if (std::abs(pa.signed_distance(centre(b.polygon_world))) > opt.max_offset ||
      std::abs(pb.signed_distance(centre(a.polygon_world))) > opt.max_offset)
    return false;
  Eigen::Vector3d e1, e2;
  plane_basis(pa.normal(), e1, e2);
  return overlap_along(e1, a.polygon_world, b.polygon_world) >= opt.min_overlap &&
         overlap_along(e2, a.polygon_world, b.polygon_world) >= opt.min_overlap;
}

int merge_loop_planes(GraphBuilder& g, KeyframeStore& kfs, int newest, const std::vector<int>& loop_ends,
                      const PlaneMergeOptions& opt, double top_agree, SlamStats& stats) {
  const std::set<int> near_new = landmarks_near(kfs, newest, opt.keyframes);
  std::set<int> near_old;
  for (int e : loop_ends) near_old.merge(landmarks_near(kfs, e, opt.keyframes));
  // The extents at the corrected poses: the map's hulls were grown at the drifted ones.
  std::vector<char> want(g.map().size(), 0);
  for (int id : near_new) want[static_cast<std::size_t>(id)] = 1;
  for (int id : near_old) want[static_cast<std::size_t>(id)] = 1;
  LandmarkMap fresh = rebuilt_extents(g.map(), kfs, &want);
  int merges = 0;
  for (int a : near_new)
    for (int b : near_old) {
      const Landmark& A = fresh.at(a);
      const Landmark& B = fresh.at(b);
      if (!same_plane(A, B, opt)) continue;
      const std::optional<double> ta = g.top_height(a), tb = g.top_height(b);
      if (ta && tb && std::abs(*ta - *tb) > top_agree * std::max(*ta, *tb)) continue;
      const int keep = std::min(a, b), drop = std::max(a, b);  // the older landmark stays
      const int dropped = g.merge_landmarks(keep, drop, kfs);
      fresh.merge(keep, drop);
      ++merges;
      ++stats.loop_plane_merges;
      stats.loop_merge_measurements_dropped += dropped;
      spdlog::debug("kf {} loop: landmark {} merged into {} ({} measurements of one keyframe dropped)", newest, drop,
                    keep, dropped);
    }
  return merges;
}

}  // namespace popslam
