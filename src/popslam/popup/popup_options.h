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
  // Shorter ground edges (after the floor checks trimmed them) are ignored
  // [px]: edge selection drops selected edges under its post_short (20 px,
  // the original release's) for their noisy direction; a 16 px edge trimmed
  // from a longer one gave TUM cabinet's worst wall normal (14 deg).
  double min_edge_length = 20.0;
  // A wall of which the image shows almost nothing above its edge (the edge
  // runs near the image top, or the face is cut low and far away) has no
  // evidence of being a wall: TUM cabinet's spurious walls (a cable at the
  // image top, a floor-coloured blob on the cabinet top, 90 deg off the GT)
  // cover 670-1843 px, the smallest real face 3267 px.
  double min_wall_image_fraction = 0.008;  // of the image area, its polygon clipped to the image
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
  // A kept edge is cut to the columns that have floor below it: beyond them
  // an occluder (desk, cabinet side) stands between the camera and the line.
  bool trim_edges_to_floor = true;   // with require_floor_below
  double trim_gap_px = 10.0;         // unsupported gaps up to this are bridged [px]
  // With the image's line segments: a segment above a wall's edge that lies
  // on the wall as a horizontal 3D line parallel to the edge is the top of
  // an object face (cabinet, desk front); the wall is cut at the lowest one.
  bool bound_walls_by_lines = true;   // only when pop_up is given image_lines
  // Its column overlap / the edge's column span: under 1, as objects on top
  // break the line and edges run past the face (docs/experiments/object_tops.md).
  double top_line_min_overlap = 0.8;
  double top_line_max_slope_deg = 8.0;  // max 3D angle to the horizontal on the plane [deg]
  double top_line_min_height = 0.2;   // lower lines (skirting, drawers' bottoms) are ignored [m]
  double top_line_min_piece_px = 10.0;  // a line's piece above the edge narrower than this: slope is noise [px]
  double top_line_group_tol = 0.03;   // pieces of one top edge: height difference [m]
  // A wall whose edge runs from image border to image border (a room wall
  // seen along its length) is cut by a top line only when it meets another
  // wall at a convex corner or the floor reappears above it: chosen on
  // `popslam eval-tops`, docs/experiments/object_tops.md.
  bool border_walls_need_corner = true;
  double border_margin_px = 4.0;  // an edge end this near the image border is at the border [px]
  // A top plate overhanging the face shows two covered lines, its lower edge
  // and its top; with a band > 0 the face is cut at the highest covered line
  // within it above the lowest. Off for a single image (worse on ICL,
  // docs/experiments/object_tops.md); the SLAM, where a top is one variable
  // seen from many views, sets it.
  double top_line_lip_band = 0.0;  // [m]
  // An object face cut at a height below the camera shows the object's top
  // right above its top edge: when an image line lies on that height as the
  // top's far edge (parallel to the face's top edge, behind it), the mask's
  // floor pixels between the two edges are the top, not floor (a shiny
  // cabinet top reflects the floor's colour).
  // Two faces meeting at a convex corner (each one's far end behind the
  // other's plane, as seen from the camera) are sides of one object and
  // share its top, the lower of theirs: a face whose top edge was not found
  // (TUM cabinet: a shaded side face ran 3 m up past the top), or that took
  // a line above it, takes its neighbour's.
  bool share_tops_at_corners = true;
  double corner_max_gap = 0.1;      // floor distance between the faces' corner ends [m]
  double corner_min_angle_deg = 30;  // between the faces' normals [deg]
  bool clear_floor_on_object_tops = true;  // with a mask and image lines
  double object_top_min_depth = 0.1;   // nearest far edge behind the face [m]
  double object_top_max_depth = 1.5;   // farthest [m]
  double object_top_parallel_deg = 10.0;  // far edge vs the face's top edge direction [deg]
  double object_top_min_overlap = 0.5;    // far edge's overlap along the top edge / its length
  // With a mask: the image line chosen as a wall's foot is often a few
  // pixels above the floor contact (skirting boards, shadows); at a few
  // metres a pixel is centimetres of wall depth. Each edge is moved onto the
  // mask's floor boundary when that boundary runs within refine_edge_px of it
  // (robust: median offsets of the edge's two halves). 12 px reaches the
  // contact from the top of ICL's 8 px skirting boards
  // (docs/experiments/popup_floor_edges.md).
  bool refine_edges_to_mask = true;
  double refine_edge_px = 12.0;  // search distance from the line [px]
  // Given the image lines, a parallel line just below the edge, within its
  // columns and with floor below it, is the contact itself (the lower edge
  // of a skirting board or plinth, whose top edge is the longer line and
  // the one the greedy selection keeps): the edge moves onto it, to the
  // line's sub-pixel position, and the mask refinement is skipped for it
  // (a mask's boundary is a pixel row, and a GT mask built with a height
  // tolerance lies above the contact; docs/experiments/popup_floor_edges.md).
  double contact_drop_px = 10.0;
  double contact_drop_angle_deg = 5.0;
  // Manhattan walls: a wall's normal from its ground edge's direction is
  // off by degrees for a few pixels of edge error; when the image's
  // vanishing points give a Manhattan frame whose vertical agrees with the
  // pose, a wall within manhattan_snap_deg of a horizontal Manhattan axis
  // takes that axis as its normal (through the edge's midpoint).
  bool snap_walls_to_manhattan = true;  // only when pop_up is given image lines or a VP result
  double manhattan_snap_deg = 10.0;      // gate between edge normal and Manhattan axis [deg]
  double manhattan_max_gravity_deg = 3.0;  // VP vertical vs pose vertical, else the VP is not used [deg]
  // With ceiling evidence (pop_up's CeilingEvidence): a wall is also popped
  // from a ceiling-wall edge. Where the image shows floor right below its
  // floor line the wall reaches the floor; elsewhere its foot is hidden
  // (desks, cabinets stand before it) and it ends ceiling_wall_bottom below
  // the camera: furniture rarely stands above eye height (lower ends gave
  // more coverage but a larger depth error on ICL, docs/popup.md).
  bool walls_from_ceiling = true;
  double ceiling_wall_bottom = 0.0;   // [m] below the camera height (clamped at the floor)
  bool ceiling_from_mask = true;      // ceiling-mask pixels above the horizon are ceiling
  bool refine_ceiling_edges_to_mask = true;  // as refine_edges_to_mask, for the ceiling mask's edges
  // Given the image (CeilingEvidence::image): such a wall is grown down
  // each column from its bottom to the first image edge or colour change
  // (pop_up's grow_walls_down).
  bool grow_ceiling_walls = true;
  double grow_colour_tol = 12.0;  // max BGR channel difference to the wall's colour above its bottom [0-255]
  double grow_edge_tol = 8.0;     // grey gradient magnitude that ends the wall [grey levels per px]
  int grow_ref_px = 6;            // rows above the bottom whose mean colour is the wall's
  double grow_follow = 0.1;       // the reference colour follows the column's shading at this rate per row
  double grow_drift_tol = 48.0;   // max BGR channel difference to the colour at the bottom [0-255]
  double sigma_px = 1.0;         // std of edge endpoints and pixels [px]
  double sigma_roll_deg = 0.5;   // std of roll [deg]
  double sigma_pitch_deg = 0.5;  // std of pitch [deg]
  double sigma_height = 0.02;    // std of camera height [m]

  /// Height of a wall whose top is not cut: the ceiling's when there is one.
  double full_wall_height() const { return use_ceiling ? ceiling_height : wall_height; }

  template <class V>
  void visit(V& v) {
    v("use_ceiling", use_ceiling, "add a horizontal ceiling plane at ceiling_height");
    v("ceiling_height", ceiling_height, "ceiling height above the floor [m] (walls end there when use_ceiling)");
    v("wall_height", wall_height, "height of the wall polygons when use_ceiling is false [m]");
    v("plane_cam_dist_thre", plane_cam_dist_thre, "a wall is 'good' when its ground edge is within this xy distance of the camera [m]");
    v("max_depth", max_depth, "pixels whose plane depth exceeds this are left unlabelled [m]");
    v("near_clip", near_clip, "polygons are clipped at this camera-frame depth [m]");
    v("min_edge_length", min_edge_length, "ground edges shorter than this are ignored [px]");
    v("min_wall_image_fraction", min_wall_image_fraction, "a wall whose image polygon (clipped to the image, after its top is cut) covers less than this fraction of the image is not good (0 = off)");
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
    v("trim_edges_to_floor", trim_edges_to_floor, "with require_floor_below: cut a kept edge to its longest run of columns with floor below it (beyond, an occluder stands in front of the line)");
    v("trim_gap_px", trim_gap_px, "column gaps without floor below up to this length do not cut the edge [px]");
    v("bound_walls_by_lines", bound_walls_by_lines, "given the image lines: cut a wall at the lowest segment lying on it as a horizontal 3D line parallel to its edge (an object's top)");
    v("border_walls_need_corner", border_walls_need_corner, "a wall whose edge runs from image border to image border is cut by a top line only when it meets another wall at a convex corner (or the floor reappears above it)");
    v("border_margin_px", border_margin_px, "an edge end this near the image border is at the border [px]");
    v("top_line_min_overlap", top_line_min_overlap, "a top line must overlap this fraction of the wall edge's column span");
    v("top_line_max_slope_deg", top_line_max_slope_deg, "a top line back-projected on the wall is within this angle of horizontal [deg]");
    v("top_line_min_height", top_line_min_height, "top lines lower than this above the floor are ignored [m]");
    v("top_line_min_piece_px", top_line_min_piece_px, "a line is tested on its piece above the wall's edge; pieces narrower than this are ignored [px]");
    v("share_tops_at_corners", share_tops_at_corners, "two walls meeting at a convex corner (one object's sides) share the lower of their tops");
    v("corner_max_gap", corner_max_gap, "max floor distance between the two faces' corner ends [m]");
    v("corner_min_angle_deg", corner_min_angle_deg, "min angle between the two faces' normals [deg]");
    v("clear_floor_on_object_tops", clear_floor_on_object_tops, "with a mask and image lines: mask floor pixels on an object's top (between a cut face's top edge and an image line on that height behind it) are not ground");
    v("object_top_min_depth", object_top_min_depth, "an object top's far edge is at least this far behind its face [m]");
    v("object_top_max_depth", object_top_max_depth, "and at most this far [m]");
    v("object_top_parallel_deg", object_top_parallel_deg, "max angle between the far edge and the face's top edge on the top's plane [deg]");
    v("object_top_min_overlap", object_top_min_overlap, "the far edge's overlap along the top edge, as a fraction of the top edge's length");
    v("top_line_group_tol", top_line_group_tol, "collinear pieces of a top edge: max height difference on the wall [m]");
    v("top_line_lip_band", top_line_lip_band, "a covered top line at most this far above the lowest one is the top of the plate overhanging the face (the face is cut at the highest such line; 0 = at the lowest) [m]");
    v("refine_edges_to_mask", refine_edges_to_mask, "with a mask: move each ground edge onto the mask's floor boundary (the non-floor to floor transition nearest the line, median offset of each half of the edge)");
    v("refine_edge_px", refine_edge_px, "how far from the line the mask boundary is looked for [px]");
    v("contact_drop_px", contact_drop_px, "given the image lines: a ground edge with a parallel line up to this far below it, inside its columns and with floor below it, moves onto that line (a skirting board's floor contact) instead of the mask boundary [px] (0 = off)");
    v("contact_drop_angle_deg", contact_drop_angle_deg, "... parallel: directions within this angle [deg]");
    v("snap_walls_to_manhattan", snap_walls_to_manhattan, "given the image lines (or a vanishing-point result): a wall whose edge normal is within manhattan_snap_deg of a horizontal Manhattan axis takes that axis as its normal");
    v("manhattan_snap_deg", manhattan_snap_deg, "max angle between a wall's edge normal and a Manhattan axis for snapping [deg]");
    v("manhattan_max_gravity_deg", manhattan_max_gravity_deg, "the vanishing-point frame is used only when its vertical is within this angle of the pose's vertical [deg]");
    v("walls_from_ceiling", walls_from_ceiling, "with ceiling evidence (a ceiling mask and its edges): also pop up walls from ceiling-wall edges");
    v("ceiling_wall_bottom", ceiling_wall_bottom, "a wall popped from the ceiling whose floor contact the ground mask does not show ends this far below the camera [m]");
    v("grow_ceiling_walls", grow_ceiling_walls, "given the image with the ceiling evidence: a wall popped from the ceiling whose foot is hidden grows down each column from its bottom while the colour stays the wall's and no image edge is crossed");
    v("grow_colour_tol", grow_colour_tol, "... max BGR channel difference to the wall's mean colour in the grow_ref_px rows above its bottom [0-255]");
    v("grow_edge_tol", grow_edge_tol, "... grey gradient magnitude (Sobel / 4 on a 3x3 Gaussian blur) that ends the wall [grey levels per px]");
    v("grow_ref_px", grow_ref_px, "... rows above the wall's bottom whose mean colour is the wall's [px]");
    v("grow_follow", grow_follow, "... the reference colour follows the column's shading at this rate per row (0 = fixed, 1 = the pixel above)");
    v("grow_drift_tol", grow_drift_tol, "... max BGR channel difference to the wall's colour above its bottom, however slow the change [0-255]");
    v("refine_ceiling_edges_to_mask", refine_ceiling_edges_to_mask, "with a ceiling mask: move each ceiling-wall edge onto the mask's boundary (refine_edges_to_mask on the upside-down mask)");
    v("ceiling_from_mask", ceiling_from_mask, "with ceiling evidence: label ceiling-mask pixels above the horizon as ceiling");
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
