#include "popslam/pipeline/graph_builder.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "popslam/popup/popup.h"

namespace popslam {

namespace {
constexpr double kDeg = M_PI / 180.0;
}  // namespace

double measurement_range(const PoppedPlane& p, const SE3& T_world_cam, double full_height) {
  if (p.label != PlaneLabel::kWall || p.polygon_world.size() < 2) return p.distance_to_camera;
  const Eigen::Vector3d c = 0.5 * (p.polygon_world[0] + p.polygon_world[1]) + Eigen::Vector3d(0, 0, 0.5 * full_height);
  const double range = (c - T_world_cam.translation()).norm();
  return std::isfinite(range) ? std::max(range, p.distance_to_camera) : p.distance_to_camera;
}

bool wall_too_oblique(const Camera& cam, const PoppedPlane& p, const SE3& T_world_cam, double min_view_angle_deg) {
  if (p.label != PlaneLabel::kWall || min_view_angle_deg <= 0) return false;
  const auto P0 = back_project_to_ground(cam, T_world_cam, p.ground_edge.p0);
  const auto P1 = back_project_to_ground(cam, T_world_cam, p.ground_edge.p1);
  if (!P0 || !P1) return true;
  // Nearest point of the 3D ground edge to the camera centre.
  const Eigen::Vector3d C = T_world_cam.translation(), e = *P1 - *P0;
  const double s = e.squaredNorm() > 0 ? std::clamp((C - *P0).dot(e) / e.squaredNorm(), 0.0, 1.0) : 0.0;
  const double range = (*P0 + s * e - C).norm();
  if (!(range > 0)) return true;
  return p.distance_to_camera / range < std::sin(min_view_angle_deg * M_PI / 180.0);
}

GraphBuilder::GraphBuilder(const Camera& cam, const SlamOptions& opt) : cam_(cam), opt_(opt), graph_(opt.backend) {}

// The noise grows with how far the plane's image support is from the camera
// (Sec. IV-B), i.e. the range to its polygon, not the perpendicular
// camera-plane distance: a wall seen obliquely is near the camera's plane but
// its ground edge is metres away. Walls cut at an object's top keep the
// full-height range: the plane comes from the same foot edge.
Eigen::Matrix3d GraphBuilder::sqrt_info(const PoppedPlane& p, const SE3& T) const {
  return graph_.plane_sqrt_info(p.plane_cam, std::max(measurement_range(p, T, opt_.popup.full_wall_height()), 1e-3));
}

PlaneAssociation GraphBuilder::associate(const PopupModel& model, const SE3& T_pred, int k) const {
  PlaneAssociation a;
  a.plane_of_model.assign(model.planes.size(), -1);
  std::vector<PlaneObservation> obs;
  for (std::size_t i = 0; i < model.planes.size(); ++i) {
    const PoppedPlane& p = model.planes[i];
    if (!p.good || p.label == PlaneLabel::kNone || !p.plane_cam.coeffs().allFinite() ||
        !p.plane_world.coeffs().allFinite())
      continue;
    if (wall_too_oblique(cam_, p, T_pred, opt_.walls.min_view_angle_deg)) {
      ++a.oblique;
      continue;
    }
    a.plane_of_model[i] = static_cast<int>(a.planes.size());
    a.planes.push_back(p);
    obs.push_back({p.label, p.plane_world, p.polygon_world});
  }
  a.landmark = associate_planes(obs, map_, k, opt_.association);
  // A second ground landmark is never created: the floor is one plane.
  for (std::size_t i = 0; i < obs.size(); ++i)
    if (obs[i].label == PlaneLabel::kGround && a.landmark[i] < 0 && map_.ground_id() >= 0) {
      const bool taken = std::find(a.landmark.begin(), a.landmark.end(), map_.ground_id()) != a.landmark.end();
      if (!taken) a.landmark[i] = map_.ground_id();
    }
  for (std::size_t i = 0; spdlog::should_log(spdlog::level::debug) && i < obs.size(); ++i) {
    const Eigen::Vector3d n = obs[i].plane_world.normal();
    std::string metrics;
    if (a.landmark[i] >= 0)
      if (const auto mm = match_plane(obs[i], map_.at(a.landmark[i]), opt_.association))
        metrics = fmt::format("angle {:.1f} dist {:.2f} overlap {:.2f} score {:.2f}", mm->angle_deg, mm->distance,
                              mm->overlap, mm->score);
    spdlog::debug("kf {} plane {} label {} n ({:.2f} {:.2f} {:.2f}) d {:.2f} dist_cam {:.2f} -> landmark {} {}", k, i,
                  static_cast<int>(obs[i].label), n.x(), n.y(), n.z(), obs[i].plane_world.offset(),
                  a.planes[i].distance_to_camera, a.landmark[i], metrics);
  }
  return a;
}

void GraphBuilder::add_height_prior(PoseId pose, const SE3& T_pred, double h0) {
  // Error Log(P^-1 T) has rho ~ R_P^T (t - t_P): its world-z part is row 2 of R_P.
  const SE3 P(Eigen::Matrix3d(T_pred.rotation()), Eigen::Vector3d(T_pred.translation().x(), T_pred.translation().y(), h0));
  Matrix6d L = Matrix6d::Zero();
  L.block<1, 3>(2, 0) = P.rotation().row(2) / opt_.motion.height_prior_sigma;
  graph_.add_pose_prior(pose, P, L);
}

PlaneUpdate GraphBuilder::add_planes(int k, Keyframe& kf, const std::vector<int>& landmark, const SE3& T_pred,
                                     SlamStats& stats) {
  PlaneUpdate u;
  for (std::size_t i = 0; i < kf.planes.size(); ++i) {
    const PoppedPlane& p = kf.planes[i];
    int id = landmark[i];
    if (id < 0) {
      id = map_.add(p.label, p.plane_world, p.polygon_world, k);
      graph_plane_.push_back(graph_.add_plane(p.plane_world, p.label));
      if (p.label == PlaneLabel::kGround && id == map_.ground_id())
        graph_.add_ground_prior(graph_plane_[static_cast<std::size_t>(id)], opt_.motion.ground_prior_sigma_deg * kDeg,
                                opt_.motion.ground_prior_sigma_offset);
      ++u.planes_new;
    } else {
      map_.observe(id, p.polygon_world, k);
      ++u.planes_associated;
    }
    kf.landmark.push_back(id);
    const PlaneId gid = graph_plane_[static_cast<std::size_t>(id)];
    const bool wall = p.label == PlaneLabel::kWall;
    // Only floor contacts: a wall popped from the ceiling would need its edge
    // on the ceiling's z.
    const bool edge = wall && p.edge_height == 0 && opt_.walls.factor != WallFactor::kPlane &&
                      (p.ground_edge.p1 - p.ground_edge.p0).norm() > 1.0;
    if (edge) {
      if (!graph_.has_vertical_prior(gid)) graph_.add_vertical_prior(gid, opt_.walls.vertical_sigma_deg * kDeg);
      graph_.add_ground_edge(kf.pose, gid, p.ground_edge.p0, p.ground_edge.p1,
                             Eigen::Vector4d(cam_.fx(), cam_.fy(), cam_.cx(), cam_.cy()), opt_.walls.edge_sigma_px);
      if (opt_.top_edges.factors && p.top_height >= PlaneGraph::kMinTopHeight && p.polygon_world.size() == 4)
        add_top_edge(k, kf, i, id, gid, T_pred, stats);
    }
    const bool plane_factor = (!edge || opt_.walls.factor == WallFactor::kBoth) &&
                              (p.label != PlaneLabel::kGround || opt_.motion.ground_measurement);
    kf.factor.push_back(plane_factor ? graph_.add_plane_measurement(kf.pose, gid, p.plane_cam, sqrt_info(p, T_pred))
                                     : -1);
    if (p.label == PlaneLabel::kGround) u.has_ground = true;
  }
  return u;
}

void GraphBuilder::add_top_edge(int k, Keyframe& kf, std::size_t i, int id, PlaneId gid, const SE3& T_pred,
                                SlamStats& stats) {
  const PoppedPlane& p = kf.planes[i];
  // The observed top line: the popped top edge projected with the pose it was
  // popped at (the image line itself).
  const auto a = cam_.project(T_pred.inverse() * p.polygon_world[3]);
  const auto b = cam_.project(T_pred.inverse() * p.polygon_world[2]);
  // Faces of one object in this image (the pop-up's top group) share one top
  // variable: the top a face was seen with holds the camera height for the
  // views of the others.
  if (opt_.top_edges.shared && p.top_group >= 0)
    for (std::size_t j = 0; j < i; ++j)
      if (kf.planes[j].top_group == p.top_group && kf.landmark[j] >= 0 && kf.landmark[j] != id)
        graph_.tie_tops(graph_plane_[static_cast<std::size_t>(kf.landmark[j])], gid);
  const std::optional<double> top = graph_.top_height(gid);
  const Eigen::Vector4d K(cam_.fx(), cam_.fy(), cam_.cx(), cam_.cy());
  const double sigma = opt_.walls.edge_sigma_px;
  const auto agree = [&](double x, double ref) { return std::abs(x - ref) <= opt_.top_edges.agree * ref; };
  const char* what = "refused";
  if (a && b && (top ? agree(p.top_height, *top) : !opt_.top_edges.confirm)) {
    graph_.add_top_edge(kf.pose, gid, *a, *b, K, sigma, p.top_height);
    ++stats.top_edge_factors;
    what = top ? "added" : "added, first";
  } else if (a && b && !top) {
    // The first top of this landmark: taken once another keyframe's top
    // agrees with it, and then both are (the pending one first, the
    // landmark's top starting at their mean).
    auto& pend = pending_tops_[gid];
    const auto it = std::find_if(pend.begin(), pend.end(), [&](const PendingTop& q) {
      return agree(p.top_height, q.top) && agree(q.top, p.top_height);
    });
    if (it != pend.end()) {
      graph_.add_top_edge(it->pose, gid, it->a, it->b, K, sigma, 0.5 * (it->top + p.top_height));
      graph_.add_top_edge(kf.pose, gid, *a, *b, K, sigma, p.top_height);
      stats.top_edge_factors += 2;
      pend.clear();
      what = "added, confirmed";
    } else {
      pend.push_back({kf.pose, *a, *b, p.top_height});
      what = "pending";
    }
  }
  if (spdlog::should_log(spdlog::level::debug))
    spdlog::debug("kf {} landmark {} top edge at {:.3f} m (landmark's top {}): {}", k, id, p.top_height,
                  top ? fmt::format("{:.3f} m", *top) : std::string("none"), what);
}

void GraphBuilder::solve(bool batch, SlamStats& stats) {
  const SolveSummary s = batch ? graph_.optimize_batch() : graph_.optimize_incremental();
  if (!s.ok) {
    ++stats.rejected_solves;
    spdlog::warn("optimisation rejected ({}); keeping the previous estimate", s.message);
  }
}

void GraphBuilder::re_pop_all(KeyframeStore& kfs) {
  for (Keyframe& kf : kfs) {
    if (kf.planes.empty()) continue;
    const SE3 T = graph_.pose(kf.pose);
    std::vector<PoppedPlane> fresh = re_pop_up(kf.planes, cam_, T, opt_.popup);
    for (std::size_t i = 0; i < fresh.size(); ++i) {
      const PoppedPlane& p = fresh[i];
      // A wall that cannot be re-popped keeps its last good measurement.
      if (!p.good || !p.plane_cam.coeffs().allFinite()) continue;
      kf.planes[i] = p;
      if (kf.factor[i] >= 0) graph_.set_plane_measurement(kf.factor[i], p.plane_cam, sqrt_info(p, T));
    }
  }
}

int GraphBuilder::merge_landmarks(int keep, int drop, KeyframeStore& kfs) {
  const PlaneId gk = graph_plane_[static_cast<std::size_t>(keep)], gd = graph_plane_[static_cast<std::size_t>(drop)];
  const int dropped = graph_.merge_planes(gk, gd);
  map_.merge(keep, drop);
  // Top edges waiting for a second view of drop wait for one of keep now.
  if (auto it = pending_tops_.find(gd); it != pending_tops_.end()) {
    auto& to = pending_tops_[graph_.resolve(gk)];
    to.insert(to.end(), it->second.begin(), it->second.end());
    pending_tops_.erase(gd);
  }
  for (Keyframe& kf : kfs)
    for (int& id : kf.landmark)
      if (id == drop) id = keep;
  return dropped;
}

void GraphBuilder::pull_planes(SlamStats& stats) {
  for (std::size_t id = 0; id < graph_plane_.size(); ++id) {
    const Plane& p = graph_.plane(graph_plane_[id]);
    if (!p.coeffs().allFinite()) {
      ++stats.degenerate_landmarks;
      continue;
    }
    map_.set_plane(static_cast<int>(id), p);
  }
}

std::vector<Landmark> GraphBuilder::landmarks_with_tops(bool groups) const {
  std::vector<Landmark> out = map_.landmarks();
  for (Landmark& L : out)
    if (L.label == PlaneLabel::kWall && L.merged_into < 0 && static_cast<std::size_t>(L.id) < graph_plane_.size())
      if (const auto top = graph_.top_height(graph_plane_[static_cast<std::size_t>(L.id)]); top && std::isfinite(*top)) {
        L.top_height = *top;
        if (groups) L.top_group = graph_.top_group(graph_plane_[static_cast<std::size_t>(L.id)]);
      }
  return out;
}

std::vector<ObjectTop> GraphBuilder::current_object_tops(const KeyframeStore& kfs) const {
  std::vector<Landmark> L = landmarks_with_tops(true);
  std::vector<char> faces(L.size(), 0);
  for (std::size_t id = 0; id < L.size(); ++id) faces[id] = L[id].top_group >= 0;
  if (std::find(faces.begin(), faces.end(), 1) == faces.end()) return {};
  const LandmarkMap fresh = rebuilt_extents(map_, kfs, &faces);
  for (std::size_t id = 0; id < L.size(); ++id)
    if (faces[id]) L[id].polygon_world = fresh.at(static_cast<int>(id)).polygon_world;
  return object_tops(L);
}

}  // namespace popslam
