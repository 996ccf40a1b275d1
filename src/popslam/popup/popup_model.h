#pragma once
// The single-image pop-up 3D plane model (Pop-up SLAM Sec. III): the
// measurement every later stage consumes.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "popslam/geometry/plane.h"
#include "popslam/geometry/plane_label.h"
#include "popslam/geometry/se3.h"
#include "popslam/lines/line_segment.h"

namespace popslam {

struct PoppedPlane {
  PlaneLabel label = PlaneLabel::kNone;
  Plane plane_cam;    // measurement pi_c in the camera frame
  Plane plane_world;  // pi_w = T_world_cam^-T pi_c with the pose used to pop up
  /// Walls: the selected ground-wall edge (image, p0.x <= p1.x) it was popped
  /// from; re-pop-up recomputes plane_cam from it with a new pose.
  LineSegment ground_edge{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  std::vector<Eigen::Vector2d> polygon_image;  // boundary in the image
  std::vector<Eigen::Vector3d> polygon_world;  // 3D extent on the plane
  double distance_to_camera = 0;  // |signed distance| of camera centre (noise model)
  /// Walls: height of the polygon top above the floor [m]; 0 = the option's
  /// default (ceiling or wall_height). Set lower when the image shows the
  /// plane is an object face (floor visible above it), kept by re-pop-up.
  double top_height = 0;
  /// Walls with a top: faces of one object in this image (a convex corner,
  /// tops within top_line_group_tol) share this id; -1 = no top.
  int top_group = -1;
  /// Walls: height of the edge the wall was popped from: 0 = a ground-wall
  /// edge (ground_edge), > 0 = a ceiling-wall edge on the ceiling at that
  /// height (ground_edge then holds the ceiling edge).
  double edge_height = 0;
  /// Walls: height of the polygon bottom [m]; > 0 for a wall popped from the
  /// ceiling whose floor contact is hidden (furniture may stand before it).
  double bottom_height = 0;
  /// Walls: camera-frame Manhattan direction (from vanishing points) the
  /// normal was snapped to; zero = normal from the ground edge. Re-pop-up
  /// snaps again with the new pose.
  Eigen::Vector3d manhattan_dir_cam = Eigen::Vector3d::Zero();
  bool good = true;               // sent to SLAM (Sec. III-C "good" planes)
  /// Walls from a ground-wall edge: its index in pop_up's ground_edges (the
  /// run's edges/ output names the wall of each selected edge); -1 = none.
  /// Not kept by re_pop_up (a caller that needs it keeps it from the pop-up).
  int source_edge = -1;
};

struct PopupModel {
  SE3 T_world_cam;  // pose used to pop up (only roll, pitch, height matter)
  std::vector<PoppedPlane> planes;  // planes[0] is the ground when present
  cv::Mat depth;        // CV_32F metres (camera z), 0 = no plane
  cv::Mat depth_sigma;  // CV_32F standard deviation of depth [m], 0 = none
  cv::Mat labels;       // CV_8U PlaneLabel per pixel
  cv::Mat plane_index;  // CV_16S index into planes, -1 = none
  std::vector<std::string> warnings;  // degenerate input explained (also logged)
  bool has_ground() const { return !planes.empty() && planes[0].label == PlaneLabel::kGround; }
};

}  // namespace popslam
