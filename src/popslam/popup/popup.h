#pragma once
// Single-image plane pop-up from an arbitrary pose (Pop-up SLAM Sec. III-C).
//
// World frame: z up, the floor is pi_gnd,w = (0, 0, 1, 0) (z = 0). Camera:
// x right, y down, z forward, pose T_world_cam (camera to world). Only roll,
// pitch and height (t_z) change the result in the camera frame.
//
// Walls: each ground-wall edge (u0, u1) is back-projected onto the floor
// (eq. 3 with the ground plane) to P0, P1; the wall normal is
// n_wall = n_gnd x (P1 - P0) (eq. 4) and d = -n_wall . P0. With the edge
// ordered left to right in the image the normal points away from the camera.
// The wall's 3D polygon is P0, P1, P1 + H e_z, P0 + H e_z (H = ceiling or
// wall height): its image is bounded by the edge, the projected world
// verticals through the endpoints and the projected top.
// Ground: the floor fan from the camera's foot point through all edge
// endpoints, plus (optionally) the mask pixels below the horizon.
// Dense depth is the ray-plane intersection of eq. (3) with a z-buffer.
// Beyond the paper (popup_options.h): with a mask, each edge is first moved
// onto the mask's floor boundary and cut to the columns with floor below it;
// with the image's vanishing points, walls near a Manhattan axis take it as
// their normal.
#include <optional>
#include <string>
#include <vector>

#include "popslam/geometry/camera.h"
#include "popslam/popup/popup_model.h"
#include "popslam/popup/popup_options.h"
#include "popslam/popup/vanishing_points.h"

namespace popslam {

/// Camera pose at height h with the documented roll/pitch convention:
/// R_world_cam = Rz_world(yaw) * R_level * Rx(-pitch) * Rz(roll), where
/// R_level looks along world +y with image x = world x (camera y = -z_w).
/// pitch > 0 tilts the optical axis down towards the floor; roll > 0 turns the
/// camera clockwise about its optical axis (seen from behind the camera), so
/// the image content turns counter-clockwise. Angles in radians.
SE3 pose_from_roll_pitch_height(double roll, double pitch, double height, double yaw = 0.0);

struct RollPitchHeight {
  double roll = 0, pitch = 0, height = 0;  // radians, radians, metres
};
/// Inverse of pose_from_roll_pitch_height (yaw is dropped).
RollPitchHeight roll_pitch_height(const SE3& T_world_cam);

/// The floor in the camera frame: pi_gnd,c = T_world_cam^T (0, 0, 1, 0).
Plane ground_plane_cam(const SE3& T_world_cam);

/// Image of the world's vertical direction, homogeneous: K R_world_cam^T e_z
/// (edge selection drops segments through it: 3D vertical edges).
Eigen::Vector3d vertical_vanishing_point(const Camera& cam, const SE3& T_world_cam);

/// Intersection of the ray through pixel uv with the floor z = 0, in world
/// coordinates (z set to exactly 0); nullopt when the ray does not hit the
/// floor in front of the camera (pixel at or above the horizon, camera at or
/// below the floor).
std::optional<Eigen::Vector3d> back_project_to_ground(const Camera& cam, const SE3& T_world_cam,
                                                      const Eigen::Vector2d& uv);

/// Intersection of the ray through uv with the horizontal plane z = h (world;
/// z set to exactly h); nullopt when the ray does not reach it in front of the
/// camera (for h above the camera: pixel at or below the horizon).
std::optional<Eigen::Vector3d> back_project_to_height(const Camera& cam, const SE3& T_world_cam,
                                                      const Eigen::Vector2d& uv, double h);

/// Pops up one wall from a ground-wall edge (eq. 3-4). nullopt when an
/// endpoint does not hit the floor in front of the camera or the two floor
/// points coincide. The result has label kWall, plane_cam/plane_world,
/// polygon_world (bounded: up to the ceiling or wall height), polygon_image
/// (the polygon projected and clipped to the near plane) and good set as in
/// reference §1.6 (both endpoints in front, xy distance < plane_cam_dist_thre).
/// edge_height > 0: the edge is a ceiling-wall edge on the ceiling z =
/// edge_height (same construction on that plane; the polygon still spans
/// z = 0 .. edge_height, see PoppedPlane::bottom_height).
std::optional<PoppedPlane> pop_up_wall(const Camera& cam, const SE3& T_world_cam, const LineSegment& edge,
                                       const PopupOptions& opt, double edge_height = 0.0);

/// Ceiling evidence for pop_up: the ceiling region and its wall edges, the
/// mirror image of the ground mask and ground-wall edges (lines/
/// select_ceiling_edges), and the ceiling height above the floor (estimate
/// it with estimate_ceiling_height when unknown).
struct CeilingEvidence {
  cv::Mat mask;          // CV_8U, non-zero = ceiling; may be empty
  LineSegments edges;    // ceiling-wall edges, p0.x <= p1.x
  double height = 0;     // [m] above the floor; must be above the camera
  cv::Mat image;         // CV_8UC3 BGR, optional: walls from the ceiling grow down in it (PopupOptions::grow_ceiling_walls)
};

/// Ceiling height from one image: where a ceiling-wall edge runs above a
/// wall popped from its floor contact (an uncut, good wall of `walls`), its
/// rays meet that wall at the ceiling. Median over such edges of the height
/// of that 3D line (when it is horizontal within 3 deg and above the
/// camera); nullopt when no edge qualifies.
std::optional<double> estimate_ceiling_height(const Camera& cam, const SE3& T_world_cam,
                                              const std::vector<PoppedPlane>& walls, const LineSegments& ceiling_edges);

/// The full pop-up of one image: ground (planes[0] when the floor is visible),
/// one wall per usable edge, the ceiling when opt.use_ceiling, and the dense
/// depth, depth_sigma, labels and plane_index maps (camera size).
/// ground_mask: CV_8U, non-zero = ground; may be empty. A mask of another size
/// is ignored with a warning. Never throws for image content: degenerate
/// input (no edges, sky only, walls behind the camera, camera below the
/// floor) gives an empty or ground-only model listed in model.warnings.
/// Throws popslam::Error for a non-standard camera (fy < 0 or distortion).
/// image_lines (optional, all detected segments): with opt.bound_walls_by_lines
/// a wall is cut at the lowest line that lies on it as a horizontal 3D line
/// parallel to its ground edge (an object's top edge, see popup_options.h).
/// manhattan (optional): the image's vanishing-point frame; with
/// opt.snap_walls_to_manhattan walls are snapped to its horizontal axes
/// (snap_wall_to_manhattan). When null and image_lines are given, it is
/// estimated from them with default VanishingPointOptions.
/// ceiling (optional): walls are also popped from its edges (where their
/// floor contact is hidden, e.g. by furniture, down to
/// opt.ceiling_wall_bottom below the camera), the ceiling mask's pixels are
/// labelled ceiling, and every wall ends at ceiling->height.
PopupModel pop_up(const Camera& cam, const SE3& T_world_cam, const LineSegments& ground_edges,
                  const cv::Mat& ground_mask, const PopupOptions& opt = {}, const LineSegments& image_lines = {},
                  const VanishingPointResult* manhattan = nullptr, const CeilingEvidence* ceiling = nullptr);

/// The same into an existing model, reusing its image buffers when their
/// size matches (no page faults per frame; any cv::Mat sharing those buffers
/// sees them overwritten).
void pop_up_into(const Camera& cam, const SE3& T_world_cam, const LineSegments& ground_edges,
                 const cv::Mat& ground_mask, const PopupOptions& opt, PopupModel& out,
                 const LineSegments& image_lines = {}, const VanishingPointResult* manhattan = nullptr,
                 const CeilingEvidence* ceiling = nullptr);

/// Manhattan snapping of one popped wall: the horizontal Manhattan
/// direction (camera frame, in world via T_world_cam, projected on the
/// floor) nearest the wall's edge normal replaces it when within gate_deg;
/// the wall then passes through its edge's floor midpoint (the least-squares
/// fit of the two endpoints for a fixed normal) and its floor endpoints are
/// projected onto it. dirs_cam: candidate directions (e.g. the VP frame's
/// world x and y axes, rows 0 and 1 of R_world_cam). Returns false (wall
/// unchanged) when no direction is within the gate.
bool snap_wall_to_manhattan(const Camera& cam, const SE3& T_world_cam, const std::vector<Eigen::Vector3d>& dirs_cam,
                            double gate_deg, const PopupOptions& opt, PoppedPlane& wall);

/// Re-pop-up (Sec. IV-B): recomputes plane_cam, plane_world, polygon_world,
/// polygon_image, distance_to_camera and good of each plane from its stored
/// 2D ground edge at a new pose (ground and ceiling from the pose alone).
/// Walls that can no longer be popped keep their old values with good = false.
/// A wall snapped to a Manhattan direction is snapped to it again (same gate).
/// O(1) per plane, no image access.
std::vector<PoppedPlane> re_pop_up(const std::vector<PoppedPlane>& planes, const Camera& cam,
                                   const SE3& T_world_cam, const PopupOptions& opt = {});

/// World-frame point cloud of the labelled pixels (every step-th pixel).
struct ColoredPoint {
  Eigen::Vector3f p_world;
  std::uint8_t r, g, b;
};
std::vector<ColoredPoint> popup_point_cloud(const PopupModel& model, const Camera& cam, const cv::Mat& image_bgr,
                                            int step = 1);

}  // namespace popslam
