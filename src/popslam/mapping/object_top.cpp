#include "popslam/mapping/object_top.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>

namespace popslam {

namespace {
// Opposite sides closer than this make no object [m].
constexpr double kMinObjectDepth = 0.05;
// Faces of one side of an object further apart than this are one face
// mapped twice (drift): the object is not drawn [m].
constexpr double kMaxSideSpread = 0.1;
// A face longer than this times the object's side along it was mapped over
// drifting poses (TUM cabinet, every frame: faces 1.13-1.26 x the rectangle;
// every 3rd frame, where the map drifted: 2.0-2.6 x) [ratio].
constexpr double kMaxFaceGrowth = 1.5;
}  // namespace

std::array<Eigen::Vector3d, 4> ObjectTop::corners() const {
  std::array<Eigen::Vector3d, 4> c;
  const std::array<std::pair<double, double>, 4> uv = {{{u0, v0}, {u1, v0}, {u1, v1}, {u0, v1}}};
  for (std::size_t i = 0; i < 4; ++i) {
    const Eigen::Vector2d xy = uv[i].first * axis_u + uv[i].second * axis_v;
    c[i] = Eigen::Vector3d(xy.x(), xy.y(), height);
  }
  return c;
}

std::vector<ObjectTop> object_tops(const std::vector<Landmark>& landmarks, double min_angle_deg) {
  std::map<int, std::vector<const Landmark*>> groups;  // ordered: same input, same output
  for (const Landmark& L : landmarks)
    if (L.label == PlaneLabel::kWall && L.top_height > 0 && L.top_group >= 0 && L.polygon_world.size() >= 3 &&
        L.plane_world.coeffs().allFinite())
      groups[L.top_group].push_back(&L);
  std::vector<ObjectTop> out;
  const double cos_min = std::cos(min_angle_deg * M_PI / 180.0);
  for (const auto& [g, faces] : groups) {
    const Eigen::Vector3d n0 = faces.front()->plane_world.normal();
    Eigen::Vector2d v(n0.x(), n0.y());
    if (v.norm() < 1e-6) continue;
    v.normalize();
    bool spans = false;
    for (const Landmark* L : faces) {
      const Eigen::Vector3d n = L->plane_world.normal();
      const Eigen::Vector2d h(n.x(), n.y());
      if (h.norm() > 1e-6 && std::abs(h.normalized().dot(v)) < cos_min) spans = true;
    }
    if (!spans) continue;
    ObjectTop t;
    t.axis_v = v;
    t.axis_u = Eigen::Vector2d(-v.y(), v.x());
    // Along each axis: between the object's two opposite sides where both
    // are mapped (their planes are estimated; their extents are hulls of
    // every observation and over-grow as poses drift), else from the one
    // side to the faces' extent. A face's normal points away from the
    // camera that first saw it (popup.cpp, eq. 4): into the object, so a
    // side facing +axis is its low end. Faces of one side that disagree are
    // one face mapped twice as the poses drifted: no top.
    std::array<std::vector<double>, 4> side;  // positions of the faces facing +u, -u, +v, -v
    double hu0 = std::numeric_limits<double>::infinity(), hu1 = -hu0, hv0 = hu0, hv1 = -hu0;
    for (const Landmark* L : faces) {
      Eigen::Vector2d c = Eigen::Vector2d::Zero();
      for (const Eigen::Vector3d& X : L->polygon_world) {
        const Eigen::Vector2d p(X.x(), X.y());
        c += p;
        hu0 = std::min(hu0, p.dot(t.axis_u)), hu1 = std::max(hu1, p.dot(t.axis_u));
        hv0 = std::min(hv0, p.dot(t.axis_v)), hv1 = std::max(hv1, p.dot(t.axis_v));
      }
      c /= static_cast<double>(L->polygon_world.size());
      const Eigen::Vector3d n = L->plane_world.oriented_towards(L->normal_hint).normal();
      const Eigen::Vector2d h(n.x(), n.y());
      const double hu = h.dot(t.axis_u), hv = h.dot(t.axis_v);  // the face faces the axis it is nearer to
      if (std::abs(hv) >= std::abs(hu))
        side[hv >= 0 ? 2 : 3].push_back(c.dot(t.axis_v));
      else
        side[hu >= 0 ? 0 : 1].push_back(c.dot(t.axis_u));
    }
    bool consistent = true;
    auto bounds = [&](const std::vector<double>& lo, const std::vector<double>& hi, double h0, double h1, double& b0,
                      double& b1) {
      auto mean = [&](const std::vector<double>& x) {
        if (*std::max_element(x.begin(), x.end()) - *std::min_element(x.begin(), x.end()) > kMaxSideSpread)
          consistent = false;
        return std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size());
      };
      b0 = lo.empty() ? h0 : mean(lo);
      b1 = hi.empty() ? h1 : mean(hi);
      if (b1 - b0 < kMinObjectDepth) consistent = false;
    };
    bounds(side[0], side[1], hu0, hu1, t.u0, t.u1);
    bounds(side[2], side[3], hv0, hv1, t.v0, t.v1);
    // Two sides facing each other bound the object along one axis at least:
    // a corner alone (two faces) is as much a folded panel seen from its
    // ridge, whose "depth" behind the faces is empty.
    const bool opposite = (!side[0].empty() && !side[1].empty()) || (!side[2].empty() && !side[3].empty());
    if (!opposite) consistent = false;
    // Each face's extent against the rectangle's side along it: a face
    // far longer than the object it bounds was mapped over drifting poses.
    for (const Landmark* L : faces) {
      const Eigen::Vector3d n = L->plane_world.normal();
      const Eigen::Vector2d along = Eigen::Vector2d(-n.y(), n.x()).normalized();
      double a0 = std::numeric_limits<double>::infinity(), a1 = -a0;
      for (const Eigen::Vector3d& X : L->polygon_world) {
        const double a = Eigen::Vector2d(X.x(), X.y()).dot(along);
        a0 = std::min(a0, a), a1 = std::max(a1, a);
      }
      const bool along_u = std::abs(along.dot(t.axis_u)) >= std::abs(along.dot(t.axis_v));
      const double side_len = along_u ? t.u1 - t.u0 : t.v1 - t.v0;
      if (a1 - a0 > kMaxFaceGrowth * side_len) consistent = false;
    }
    if (!consistent) continue;
    t.height = faces.front()->top_height;
    if (std::isfinite(t.u0 + t.u1 + t.v0 + t.v1 + t.height)) out.push_back(t);
  }
  return out;
}

std::optional<double> hit_object_top(const std::vector<ObjectTop>& tops, const Eigen::Vector3d& C,
                                     const Eigen::Vector3d& r) {
  std::optional<double> best;
  if (!(r.z() < 0)) return best;  // only a ray going down meets a top from above
  for (const ObjectTop& t : tops) {
    if (C.z() <= t.height) continue;
    const double s = (t.height - C.z()) / r.z();
    const Eigen::Vector2d p(C.x() + s * r.x(), C.y() + s * r.y());
    const double u = p.dot(t.axis_u), v = p.dot(t.axis_v);
    if (u < t.u0 || u > t.u1 || v < t.v0 || v > t.v1) continue;
    if (!best || s < *best) best = s;
  }
  return best;
}

double floor_depth_before_tops(const std::vector<ObjectTop>& tops, const SE3& T_world_cam, const Eigen::Vector3d& ray_cam,
                               double z) {
  // ray_cam has camera z = 1, so the world ray's parameter is the camera-z depth.
  const auto s = hit_object_top(tops, T_world_cam.translation(), T_world_cam.rotation() * ray_cam);
  return s && *s < z ? *s : z;
}

}  // namespace popslam
