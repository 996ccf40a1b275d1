#include "popslam/pipeline/map_depth.h"

#include <cmath>

#include "popslam/popup/plane_render.h"

namespace popslam {

int fill_depth_from_map(const Camera& cam, const SE3& T_world_cam, const std::vector<PoppedPlane>& planes,
                        const FeatureFrame& frame, double max_depth, double near_clip, std::vector<double>& depth) {
  depth.resize(frame.points.size(), 0.0);
  bool needed = false;
  for (double z : depth) needed = needed || !(z > 0);
  if (!needed || planes.empty()) return 0;
  // One z-buffered render of the map (as the run's outputs.depth_output map does);
  // only on keyframes whose odometry failed, so its few ms rarely count.
  const cv::Mat map = depth_from_planes(cam, T_world_cam, planes, max_depth, near_clip).depth;
  int added = 0;
  for (std::size_t i = 0; i < frame.points.size(); ++i) {
    if (depth[i] > 0) continue;
    const int u = static_cast<int>(std::lround(frame.points[i].x));
    const int v = static_cast<int>(std::lround(frame.points[i].y));
    if (u < 0 || v < 0 || u >= map.cols || v >= map.rows) continue;
    const float z = map.at<float>(v, u);
    if (z > 0) {
      depth[i] = z;
      ++added;
    }
  }
  return added;
}

int floor_depth_onto_tops(const Camera& cam, const SE3& T_world_cam, const std::vector<ObjectTop>& tops,
                          const FeatureFrame& frame, const std::vector<char>& on_floor, std::vector<double>& depth) {
  if (tops.empty()) return 0;
  int moved = 0;
  for (std::size_t i = 0; i < frame.points.size() && i < depth.size() && i < on_floor.size(); ++i) {
    if (!on_floor[i] || !(depth[i] > 0)) continue;
    const cv::Point2f& uv = frame.points[i];
    const double z = floor_depth_before_tops(tops, T_world_cam, cam.ray(Eigen::Vector2d(uv.x, uv.y)), depth[i]);
    if (z < depth[i]) {
      depth[i] = z;
      ++moved;
    }
  }
  return moved;
}

}  // namespace popslam
