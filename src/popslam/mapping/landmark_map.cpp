#include "popslam/mapping/landmark_map.h"

#include <algorithm>
#include <cmath>

#include "popslam/core/error.h"

namespace popslam {

void plane_basis(const Eigen::Vector3d& normal, Eigen::Vector3d& e1, Eigen::Vector3d& e2) {
  const Eigen::Vector3d n = normal.normalized();
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  if (std::abs(n.dot(up)) < 0.7) {
    // Wall-like: e1 horizontal along the plane, e2 "up" within the plane.
    e1 = up.cross(n).normalized();
    e2 = n.cross(e1).normalized();
  } else {
    e1 = (Eigen::Vector3d::UnitX() - n.x() * n).normalized();
    e2 = n.cross(e1).normalized();
  }
}

Eigen::Vector3d project_onto(const Plane& plane, const Eigen::Vector3d& X) {
  return X - plane.signed_distance(X) * plane.normal();
}

std::vector<Eigen::Vector2d> convex_hull(std::vector<Eigen::Vector2d> pts) {
  std::sort(pts.begin(), pts.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) return pts;
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2d> h(2 * pts.size());
  std::size_t k = 0;
  for (const auto& p : pts) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p) <= 0) --k;
    h[k++] = p;
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  h.resize(k - 1);
  return h;
}

int LandmarkMap::add(PlaneLabel label, const Plane& plane_world, const std::vector<Eigen::Vector3d>& polygon,
                     int keyframe) {
  Landmark lm;
  lm.id = static_cast<int>(landmarks_.size());
  lm.label = label;
  lm.plane_world = plane_world;
  lm.normal_hint = plane_world.normal();
  lm.first_seen = lm.last_seen = keyframe;
  lm.observations = 1;
  merge_extent(lm, polygon);
  if (label == PlaneLabel::kGround && ground_id_ < 0) ground_id_ = lm.id;
  landmarks_.push_back(std::move(lm));
  return landmarks_.back().id;
}

void LandmarkMap::observe(int id, const std::vector<Eigen::Vector3d>& polygon, int keyframe) {
  Landmark& lm = landmarks_.at(static_cast<std::size_t>(id));
  ++lm.observations;
  lm.last_seen = std::max(lm.last_seen, keyframe);
  merge_extent(lm, polygon);
}

void LandmarkMap::merge(int keep, int drop) {
  if (keep == drop) return;
  Landmark& k = landmarks_.at(static_cast<std::size_t>(keep));
  Landmark& d = landmarks_.at(static_cast<std::size_t>(drop));
  if (k.merged_into >= 0 || d.merged_into >= 0) throw Error("LandmarkMap::merge: a landmark already merged");
  merge_extent(k, d.polygon_world);
  k.observations += d.observations;
  k.first_seen = std::min(k.first_seen, d.first_seen);
  k.last_seen = std::max(k.last_seen, d.last_seen);
  d.polygon_world.clear();
  d.merged_into = keep;
  for (Landmark& L : landmarks_)  // no chains: merged_into is always alive
    if (L.merged_into == drop) L.merged_into = keep;
}

void LandmarkMap::set_plane(int id, const Plane& plane_world) {
  if (!plane_world.coeffs().allFinite()) return;
  Landmark& lm = landmarks_.at(static_cast<std::size_t>(id));
  lm.plane_world = plane_world.oriented_towards(lm.normal_hint);
  std::vector<Eigen::Vector3d> old;
  old.swap(lm.polygon_world);
  merge_extent(lm, old);
}

void LandmarkMap::merge_extent(Landmark& lm, const std::vector<Eigen::Vector3d>& polygon) const {
  Eigen::Vector3d e1, e2;
  plane_basis(lm.plane_world.normal(), e1, e2);
  const Eigen::Vector3d origin = project_onto(lm.plane_world, Eigen::Vector3d::Zero());
  std::vector<Eigen::Vector2d> pts;
  pts.reserve(lm.polygon_world.size() + polygon.size());
  auto push = [&](const Eigen::Vector3d& X) {
    if (!X.allFinite()) return;
    const Eigen::Vector3d d = X - origin;
    pts.emplace_back(d.dot(e1), d.dot(e2));
  };
  for (const auto& X : lm.polygon_world) push(X);
  for (const auto& X : polygon) push(X);
  const std::vector<Eigen::Vector2d> hull = convex_hull(std::move(pts));
  lm.polygon_world.clear();
  for (const auto& p : hull) lm.polygon_world.push_back(origin + p.x() * e1 + p.y() * e2);
}

}  // namespace popslam
