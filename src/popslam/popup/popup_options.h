#pragma once
// Options of the single-image pop-up (Pop-up SLAM Sec. III-C) and of its
// per-pixel depth uncertainty (Sec. V-A, first-order error propagation).
#include <string>

namespace popslam {

struct PopupOptions {
  bool use_ceiling = false;      // the original release has no ceiling in SLAM
  double ceiling_height = 2.8;   // z of the ceiling plane [m] (reference §1.6)
  double wall_height = 3.0;      // top of a wall when there is no ceiling [m]
  double plane_cam_dist_thre = 10.0;  // "good" walls: xy distance camera-edge [m]
  double max_depth = 15.0;       // pixels deeper than this stay unlabelled [m]
  double near_clip = 0.05;       // polygons are clipped at this camera z [m]
  double min_edge_length = 5.0;  // shorter ground edges are ignored [px]
  bool ground_from_mask = true;  // mask pixels below the horizon are ground
  bool ground_from_edges = true; // floor fan between the camera and the walls
  bool mask_over_walls = true;   // mask ground pixels stay ground even behind a wall
  bool compute_sigma = true;     // fill PopupModel::depth_sigma
  // Object faces: with a mask, floor visible above a wall's edge (within its
  // column span) means the "wall" is the front of an object standing on the
  // floor, whose top is below where the floor reappears.
  bool bound_walls_by_floor = true;  // cut such walls at the height the image supports
  double floor_gap_px = 4.0;         // rows above the edge skipped before looking for floor [px]
  int floor_run_px = 3;              // consecutive mask rows that count as floor reappearing
  double object_min_fraction = 0.2;  // fraction of the wall's columns with floor above it
  double object_height_quantile = 0.25;  // quantile of the per-column heights used as the top
  double min_object_height = 0.05;   // lower tops are ignored (mask noise at the edge) [m]
  // A ground-wall edge has floor right below it: an edge with something else
  // below it (the top/back edge of an object, floor seen behind it) is not
  // a wall's foot and is dropped.
  bool require_floor_below = true;   // with a mask
  double floor_below_px = 25.0;      // search depth below the edge for a floor run [px]
  double floor_below_fraction = 0.5; // fraction of the edge's columns that must find it
  // With the image's line segments: a segment above a wall's edge that lies
  // on the wall as a horizontal 3D line parallel to the edge is the top of
  // an object face (cabinet, desk front); the wall is cut at the lowest one.
  bool bound_walls_by_lines = true;   // only when pop_up is given image_lines
  double top_line_min_overlap = 0.9;  // its column overlap / the edge's column span
  double top_line_max_slope_deg = 8.0;  // max 3D angle to the horizontal on the plane [deg]
  double top_line_min_height = 0.2;   // lower lines (skirting, drawers' bottoms) are ignored [m]
  double top_line_group_tol = 0.03;   // pieces of one top edge: height difference [m]
  double sigma_px = 1.0;         // std of edge endpoints and pixels [px]
  double sigma_roll_deg = 0.5;   // std of roll [deg]
  double sigma_pitch_deg = 0.5;  // std of pitch [deg]
  double sigma_height = 0.02;    // std of camera height [m]

  template <class V>
  void visit(V& v) {
    v("use_ceiling", use_ceiling, "add a horizontal ceiling plane at ceiling_height");
    v("ceiling_height", ceiling_height, "ceiling height above the floor [m] (walls end there when use_ceiling)");
    v("wall_height", wall_height, "height of the wall polygons when use_ceiling is false [m]");
    v("plane_cam_dist_thre", plane_cam_dist_thre, "a wall is 'good' when its ground edge is within this xy distance of the camera [m]");
    v("max_depth", max_depth, "pixels whose plane depth exceeds this are left unlabelled [m]");
    v("near_clip", near_clip, "polygons are clipped at this camera-frame depth [m]");
    v("min_edge_length", min_edge_length, "ground edges shorter than this are ignored [px]");
    v("ground_from_mask", ground_from_mask, "label ground-mask pixels below the horizon as ground");
    v("mask_over_walls", mask_over_walls, "ground-mask pixels below the horizon stay ground even where a wall plane is nearer (a wall edge inside the floor is spurious there)");
    v("ground_from_edges", ground_from_edges, "without a mask: label the floor fan between the camera and the walls as ground");
    v("bound_walls_by_floor", bound_walls_by_floor, "with a mask: a wall with floor visible above its edge is an object face, cut at the height where the floor reappears");
    v("floor_gap_px", floor_gap_px, "rows just above a wall's edge skipped before looking for floor above it [px]");
    v("floor_run_px", floor_run_px, "consecutive ground-mask rows above the edge that count as floor reappearing");
    v("object_min_fraction", object_min_fraction, "a wall is an object face when floor reappears above it in at least this fraction of its columns");
    v("object_height_quantile", object_height_quantile, "quantile of the per-column heights (of the wall point where floor reappears) used as the object top");
    v("min_object_height", min_object_height, "object tops below this height are ignored as mask noise at the edge [m]");
    v("require_floor_below", require_floor_below, "with a mask: drop walls whose edge has no floor just below it (object top/back edges)");
    v("floor_below_px", floor_below_px, "how far below the edge a floor run is looked for [px]");
    v("floor_below_fraction", floor_below_fraction, "fraction of the edge's columns that must have floor below it");
    v("bound_walls_by_lines", bound_walls_by_lines, "given the image lines: cut a wall at the lowest segment lying on it as a horizontal 3D line parallel to its edge (an object's top)");
    v("top_line_min_overlap", top_line_min_overlap, "a top line must overlap this fraction of the wall edge's column span");
    v("top_line_max_slope_deg", top_line_max_slope_deg, "a top line back-projected on the wall is within this angle of horizontal [deg]");
    v("top_line_min_height", top_line_min_height, "top lines lower than this above the floor are ignored [m]");
    v("top_line_group_tol", top_line_group_tol, "collinear pieces of a top edge: max height difference on the wall [m]");
    v("compute_sigma", compute_sigma, "compute the per-pixel depth standard deviation");
    v("sigma_px", sigma_px, "pixel noise of edge endpoints and pixels [px]");
    v("sigma_roll_deg", sigma_roll_deg, "roll uncertainty [deg]");
    v("sigma_pitch_deg", sigma_pitch_deg, "pitch uncertainty [deg]");
    v("sigma_height", sigma_height, "camera height uncertainty [m]");
  }
  /// Throws popslam::Error on a non-positive or non-finite value.
  void check() const;
};

}  // namespace popslam
