#pragma once
// Dense rendering of a set of world planes with bounded 3D polygons at a pose:
// per-pixel depth (ray-plane intersection, Pop-up SLAM eq. 3), label and plane
// index with a z-buffer (the nearest plane wins). Used by the pop-up itself
// and by the SLAM to write depth maps of its optimised map.
#include <vector>

#include "popslam/geometry/camera.h"
#include "popslam/popup/popup_model.h"

namespace popslam {

struct PlaneRender {
  cv::Mat depth;        // CV_32F camera z [m], 0 = no plane
  cv::Mat labels;       // CV_8U PlaneLabel
  cv::Mat plane_index;  // CV_16S index into the planes, -1 = none
};

/// Empty render targets of the camera's size.
PlaneRender empty_render(const Camera& cam);

/// Clips a world polygon to the camera half-space z >= near_clip and projects
/// it (pinhole, no distortion). Empty when nothing is in front.
std::vector<Eigen::Vector2d> project_polygon(const Camera& cam, const SE3& T_world_cam,
                                             const std::vector<Eigen::Vector3d>& polygon_world, double near_clip);

/// Draws one plane into the render with a z-buffer test: every pixel inside
/// the polygon (world coordinates, fan-triangulated from its first vertex, so
/// convex or star-shaped from vertex 0; each triangle is clipped at near_clip)
/// whose ray meets plane_cam at near_clip < z <= max_depth (eq. 3) nearer than
/// the current depth. An empty polygon means the whole image. Returns the
/// number of pixels written. Pixels where locked (CV_8U, optional) is
/// non-zero are never written.
int render_plane(const Camera& cam, const SE3& T_world_cam, const Plane& plane_cam,
                 const std::vector<Eigen::Vector3d>& polygon_world, PlaneLabel label, int index, double near_clip,
                 double max_depth, PlaneRender& out, const cv::Mat& locked = cv::Mat());

/// Renders planes (plane_world, polygon_world, label; an empty polygon_world is
/// unbounded) at T_world_cam. Planes with good == false are skipped.
PlaneRender depth_from_planes(const Camera& cam, const SE3& T_world_cam, const std::vector<PoppedPlane>& planes,
                              double max_depth = 15.0, double near_clip = 0.05);

}  // namespace popslam
