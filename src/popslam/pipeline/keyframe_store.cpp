#include "popslam/pipeline/keyframe_store.h"

#include <cmath>
#include <utility>

#include "popslam/geometry/so3.h"

namespace popslam {

std::optional<std::pair<double, double>> motion_error_vs_gt(const SE3& T_from_to, const std::optional<SE3>& T_from_gt,
                                                            const std::optional<SE3>& T_to_gt) {
  if (!T_from_gt || !T_to_gt) return std::nullopt;
  const SE3 G = T_from_gt->inverse() * *T_to_gt;
  return std::make_pair((T_from_to.translation() - G.translation()).norm(),
                        rotation_angle_between(T_from_to.rotation(), G.rotation()) / (M_PI / 180.0));
}

void store_popup(Keyframe& kf, const PopupModel& model, const std::vector<int>& plane_of_model, const cv::Mat& bgr,
                 int step, bool keep_colour, FeatureFrame&& features) {
  if (!model.plane_index.empty()) {
    std::vector<int> landmark_of(model.planes.size(), -1);
    for (std::size_t i = 0; i < model.planes.size(); ++i)
      if (plane_of_model[i] >= 0) landmark_of[i] = kf.landmark[static_cast<std::size_t>(plane_of_model[i])];
    kf.support = encode_support(model.plane_index, landmark_of);
    // Dense samples for the model: every step-th pixel of a sent plane.
    kf.samples = sample_support(kf.support, bgr, step, keep_colour);
  }
  // Features remember the plane they lie on (kf.planes index) for the next
  // keyframes' odometry.
  if (!features.points.empty()) {
    assign_planes(features, model.plane_index);
    for (int& pl : features.plane)
      pl = pl >= 0 && pl < static_cast<int>(plane_of_model.size()) ? plane_of_model[static_cast<std::size_t>(pl)] : -1;
    kf.features = std::move(features);
  }
}

LandmarkMap rebuilt_extents(const LandmarkMap& map, const KeyframeStore& kfs, const std::vector<char>* want) {
  LandmarkMap fresh;
  std::vector<std::vector<std::vector<Eigen::Vector3d>>> polys(map.size());
  std::vector<std::vector<int>> seen(map.size());
  for (std::size_t k = 0; k < kfs.size(); ++k) {
    for (std::size_t i = 0; i < kfs[k].planes.size(); ++i) {
      const auto id = static_cast<std::size_t>(kfs[k].landmark[i]);
      if (want && !(*want)[id]) continue;
      std::vector<Eigen::Vector3d> poly;
      for (const auto& X : kfs[k].planes[i].polygon_world)
        poly.push_back(project_onto(map.at(static_cast<int>(id)).plane_world, X));
      polys[id].push_back(std::move(poly));
      seen[id].push_back(static_cast<int>(k));
    }
  }
  for (std::size_t id = 0; id < map.size(); ++id) {
    const Landmark& L = map.at(static_cast<int>(id));
    const auto empty = std::vector<Eigen::Vector3d>{};
    const int nid = fresh.add(L.label, L.plane_world, polys[id].empty() ? empty : polys[id][0],
                              seen[id].empty() ? L.first_seen : seen[id][0]);
    for (std::size_t j = 1; j < polys[id].size(); ++j) fresh.observe(nid, polys[id][j], seen[id][j]);
    if (polys[id].empty()) fresh.set_plane(nid, L.plane_world);
  }
  // Keep the first-observation normal sign of the original map.
  for (std::size_t id = 0; id < map.size(); ++id)
    fresh.set_plane(static_cast<int>(id), map.at(static_cast<int>(id)).plane_world);
  // Merged landmarks stay merged (the keyframes name the kept one: no extent of their own).
  for (std::size_t id = 0; id < map.size(); ++id)
    if (const int keep = map.at(static_cast<int>(id)).merged_into; keep >= 0) fresh.merge(keep, static_cast<int>(id));
  return fresh;
}

std::vector<KeyframeEdge> selected_edges(const LineSegments& edges, const PopupModel& model,
                                         const std::vector<int>& plane_of_model) {
  std::vector<KeyframeEdge> out;
  for (const LineSegment& e : edges) out.push_back({e.p0, e.p1, -1});
  for (std::size_t i = 0; i < model.planes.size() && i < plane_of_model.size(); ++i) {
    const int edge = model.planes[i].source_edge;
    if (edge >= 0 && static_cast<std::size_t>(edge) < out.size() && plane_of_model[i] >= 0)
      out[static_cast<std::size_t>(edge)].plane = plane_of_model[i];
  }
  return out;
}

}  // namespace popslam
