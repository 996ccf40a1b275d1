#include "popslam/pipeline/keyframe_support.h"

#include <cmath>

#include "popslam/mapping/object_top.h"

namespace popslam {

KeyframeSupport encode_support(const cv::Mat& index, const std::vector<int>& landmark_of) {
  KeyframeSupport s;
  if (index.empty() || index.type() != CV_16S) return s;
  s.rows = index.rows;
  s.cols = index.cols;
  for (int v = 0; v < index.rows; ++v) {
    const short* row = index.ptr<short>(v);
    int u = 0;
    while (u < index.cols) {
      const int i = row[u];
      const int lm = i >= 0 && i < static_cast<int>(landmark_of.size()) ? landmark_of[static_cast<std::size_t>(i)] : -1;
      int e = u + 1;
      while (e < index.cols && row[e] == row[u]) ++e;
      if (lm >= 0)
        s.runs.push_back({static_cast<std::uint16_t>(v), static_cast<std::uint16_t>(u), static_cast<std::uint16_t>(e - u), lm});
      u = e;
    }
  }
  s.runs.shrink_to_fit();  // kept for the whole run: not the doubling's spare capacity
  return s;
}

PlaneRender render_support(const Camera& cam, const SE3& T, const std::vector<Landmark>& landmarks,
                           const KeyframeSupport& s, double max_depth, double near_clip) {
  PlaneRender r = empty_render(cam);
  if (s.rows != r.depth.rows || s.cols != r.depth.cols) return r;
  std::vector<Plane> pc(landmarks.size());
  std::vector<char> ok(landmarks.size(), 0);
  for (std::size_t i = 0; i < landmarks.size(); ++i) {
    if (!landmarks[i].plane_world.coeffs().allFinite()) continue;
    pc[i] = landmarks[i].plane_world.transformed_to(T);
    ok[i] = pc[i].coeffs().allFinite();
  }
  const Eigen::RowVector3d up_row = T.rotation().row(2);  // world z of a camera-frame direction
  const std::vector<ObjectTop> tops = object_tops(landmarks);
  const bool standard = cam.is_standard();
  for (const KeyframeSupport::Run& run : s.runs) {
    const auto id = static_cast<std::size_t>(run.landmark);
    if (id >= landmarks.size() || !ok[id]) continue;
    float* d = r.depth.ptr<float>(run.v);
    std::uint8_t* l = r.labels.ptr<std::uint8_t>(run.v);
    short* pi = r.plane_index.ptr<short>(run.v);
    const Eigen::Vector3d n = pc[id].normal();
    // Camera::ray without its per-pixel call: for a standard camera it is
    // ((u - cx) / fx, (v - cy) / fy, 1), and n . ray summed in Eigen's
    // order, so the depths are the same to the bit.
    const double ny_ry = n.y() * ((run.v - cam.cy()) / cam.fy());
    for (int u = run.u0; u < run.u0 + run.length; ++u) {
      double den;
      if (standard) {
        den = n.x() * ((u - cam.cx()) / cam.fx()) + ny_ry + n.z();
      } else {
        den = n.dot(cam.ray(Eigen::Vector2d(u, run.v)));
      }
      if (std::abs(den) < 1e-12) continue;
      const double z = -pc[id].offset() / den;
      if (!(z > near_clip && z <= max_depth)) continue;
      // A face with a top (Landmark::top_height) ends there.
      const double top = landmarks[id].top_height;
      if (top > 0 && T.translation().z() + z * up_row.dot(cam.ray(Eigen::Vector2d(u, run.v))) > top) continue;
      // A floor pixel whose ray meets an object's top first sees that top
      // (mapping/object_top.h): camera z on the top, still labelled ground.
      const double zz = !tops.empty() && landmarks[id].label == PlaneLabel::kGround
                            ? floor_depth_before_tops(tops, T, cam.ray(Eigen::Vector2d(u, run.v)), z)
                            : z;
      d[u] = static_cast<float>(zz);
      l[u] = static_cast<std::uint8_t>(landmarks[id].label);
      pi[u] = static_cast<short>(run.landmark);
    }
  }
  return r;
}

}  // namespace popslam
