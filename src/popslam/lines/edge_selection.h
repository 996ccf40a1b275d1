#pragma once
// Optimal ground-wall boundary selection (Pop-up SLAM Sec. III-B, Eq. 1-5,
// and the appendix).
//
// Given line segments V and a ground mask (255 = ground):
//  1. xi = the boundary curve of the ground region: the outer contour of the
//     largest ground component (after a morphological closing), without the
//     points that lie on the image border.
//  2. Candidates: non-vertical segments (|angle| <= 90 - vertical_deg) that,
//     when the vertical vanishing point is given (camera attitude known), do
//     not point at it within vertical_vp_deg (3D vertical edges, e.g. a box's
//     corner seen from above, lean away from image-vertical), in
//     I_close (Eq. 2: every sample of the edge within close_px of xi);
//     broken collinear pieces are joined (the paper's "a long straight line
//     may be detected as two disconnected segments"), then short ones dropped.
//  3. Greedy (Eq. 5): starting from S = {}, add the feasible edge with the
//     largest marginal gain Delta(e|S) = F(S u {e}) - F(S), where F = C(S) is
//     the horizontal covering length (Eq. 4) and feasibility is I_ovlp (Eq. 3:
//     pairwise horizontal overlap O(e_i, e_j) < overlap_px), until no
//     feasible edge has positive gain. F is monotone submodular and I_ovlp an
//     intersection of k partition matroids, so greedy is within 1/(k+1) of the
//     optimum (appendix).
//  4. Post-processing: trim the residual overlaps at their middle, drop tiny
//     edges, merge collinear neighbours, bind close endpoints, extend the
//     outer ends to the image border when the extension stays near xi.
// All thresholds are in EdgeSelectionOptions; defaults are the original
// release's popup_param.yaml values.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "popslam/lines/line_segment.h"

namespace popslam {

struct EdgeSelectionOptions {
  double vertical_deg = 15.0;
  double vertical_vp_deg = 3.0;
  double min_length = 15.0;
  double close_px = 50.0;
  double overlap_px = 20.0;
  bool pre_merge = true;
  double pre_merge_dist = 10.0;
  double pre_merge_angle_deg = 10.0;
  int closing_kernel = 11;
  double min_hole_fraction = 0.002;
  bool require_ground_below = true;
  // A little under close_px: an object's base edge stands above its
  // contact shadow, which a colour segmenter leaves out of the floor (TUM
  // cabinet: 30-40 px), which 25 px dropped (docs/experiments/line_detection.md).
  double ground_below_px = 45.0;
  int ground_run_px = 3;
  double ground_below_fraction = 0.5;
  double curve_border_px = 2.0;
  // A boundary edge has the other region right above it. Off for the ground
  // (kept as measured); select_ceiling_edges sets it: there, lines of
  // ceiling tiles and lamps run parallel to the boundary within close_px and
  // have ceiling on both sides.
  double non_ground_above_px = 0.0;
  bool trim_overlaps = true;
  double post_short = 20.0;
  double bind_px = 15.0;
  double merge_dist = 10.0;
  double merge_angle_deg = 10.0;
  double extend_px = 50.0;

  template <class V>
  void visit(V& v) {
    v("vertical_deg", vertical_deg, "drop segments within this angle of vertical [deg]");
    v("vertical_vp_deg", vertical_vp_deg, "with a known camera attitude: drop segments whose line passes within this angle of the vertical vanishing point (3D vertical edges) [deg] (0 = off)");
    v("min_length", min_length, "drop candidate segments shorter than this [px]");
    v("close_px", close_px, "delta_close of Eq. 2: max distance of every edge sample to the ground boundary xi [px]");
    v("overlap_px", overlap_px, "delta_ovlp of Eq. 3: max pairwise horizontal overlap of selected edges [px]");
    v("pre_merge", pre_merge, "join broken collinear pieces before the greedy selection");
    v("pre_merge_dist", pre_merge_dist, "pre-join: max gap between end and start, and max lateral offset [px]");
    v("pre_merge_angle_deg", pre_merge_angle_deg, "pre-join: max angle difference [deg]");
    v("require_ground_below", require_ground_below, "only edges with ground just below them are candidates (a ground-wall edge has the floor below it; an object's top edge seen from above has it above)");
    v("ground_below_px", ground_below_px, "how far below an edge a run of ground rows is looked for [px]");
    v("ground_run_px", ground_run_px, "consecutive ground rows that count as ground below an edge");
    v("ground_below_fraction", ground_below_fraction, "fraction of an edge's columns that must have ground below it");
    v("min_hole_fraction", min_hole_fraction, "holes of the ground region (objects surrounded by floor) larger than this fraction of the image add their outline to xi (>= 1 = outer contour only)");
    v("closing_kernel", closing_kernel, "side of the square morphological closing applied to the mask before extracting xi [px] (<= 1 = none)");
    v("non_ground_above_px", non_ground_above_px, "candidates must have non-ground rows this far above them (in half their columns) (0 = off; see CeilingEdgeOptions)");
    v("curve_border_px", curve_border_px, "points of the ground contour this close to the image border are not part of xi [px]");
    v("trim_overlaps", trim_overlaps, "cut horizontally overlapping selected edges at the middle of their overlap");
    v("post_short", post_short, "post-processing: drop selected edges shorter than this [px]");
    v("bind_px", bind_px, "post-processing: snap end(i) and start(i+1) to their midpoint when closer than this [px]");
    v("merge_dist", merge_dist, "post-processing: merge neighbours whose endpoints are this close to the other's line [px]");
    v("merge_angle_deg", merge_angle_deg, "post-processing: merge neighbours with angle difference below this [deg]");
    v("extend_px", extend_px, "post-processing: extend the outer ends to the image border if the extended edge stays this close to xi [px] (0 = never)");
  }
  /// Throws popslam::Error on negative or non-finite thresholds.
  void check() const;
};

struct EdgeSelectionDiagnostics {
  int n_input = 0;        // segments given
  int n_non_vertical = 0; // after the length/verticality filter
  int n_close = 0;        // in I_close
  int n_candidates = 0;   // after joining and the length filter
  int n_greedy = 0;       // chosen by the greedy step
  double greedy_coverage_px = 0;  // F(S) after the greedy step
  double coverage_px = 0;         // horizontal coverage of the final edges
  std::vector<std::string> warnings;
};

struct EdgeSelection {
  /// xi: ground contour points (pixel centres), in contour order, without
  /// the points on the image border. Empty when there is no ground.
  std::vector<Eigen::Vector2d> boundary;
  /// Candidates given to the greedy step (for display).
  LineSegments candidates;
  /// Selected ground-wall edges, sorted left to right, each with p0.x <= p1.x.
  LineSegments edges;
  EdgeSelectionDiagnostics diag;
  bool empty() const { return edges.empty(); }
};

/// Horizontal overlap O(a, b) of Eq. 3: length of [u_min, u_max] intersection.
double horizontal_overlap(const LineSegment& a, const LineSegment& b);
/// Horizontal covering length C(S) of Eq. 4: measure of the union of the
/// edges' [u_min, u_max] intervals.
double horizontal_coverage(const LineSegments& edges);
/// Marginal gain Delta(e | S) = C(S u {e}) - C(S) (appendix).
double marginal_gain(const LineSegment& e, const LineSegments& S);
/// The greedy step of Eq. 5 on already-feasible-for-I_close candidates:
/// indices into candidates, in the order chosen. Ties in gain go to the
/// longer segment, then the lower index (deterministic).
std::vector<int> greedy_select(const LineSegments& candidates, double overlap_px);

/// xi of a ground mask (CV_8U, > 127 = ground), as in select_ground_edges:
/// the outer contour of the largest ground region, then the contours of its
/// holes covering at least min_hole_fraction of the image (an object with
/// floor visible all around it, e.g. a cabinet seen from above).
std::vector<Eigen::Vector2d> ground_boundary_curve(const cv::Mat& ground_mask,
                                                   int closing_kernel = 11,
                                                   double border_px = 2.0,
                                                   double min_hole_fraction = 0.002);

/// Per image column of the edge from u0 (set): 1 when a run of run_px ground
/// rows (mask > 0) starts within below_px below the edge (or the search
/// window leaves the image). Empty for an edge without columns.
std::vector<char> ground_below_columns(const LineSegment& edge, const cv::Mat& ground_mask, double below_px,
                                       int run_px, int& u0);

/// True when at least `fraction` of the edge's image columns have a run of
/// run_px ground rows (mask > 0) within below_px below the edge; columns whose
/// search window leaves the image count as having ground.
bool ground_below_edge(const LineSegment& edge, const cv::Mat& ground_mask, double below_px, int run_px,
                       double fraction);

/// Bounding box of xi grown by margin and clipped to the image: the only
/// place where edges can satisfy I_close with margin = close_px. Empty when
/// xi is empty.
cv::Rect boundary_roi(const std::vector<Eigen::Vector2d>& boundary, cv::Size image, double margin);

/// Runs steps 1-4 above. Bad input (empty mask, no ground, no lines, wrong
/// mask type) gives an empty selection with a warning in diag.warnings (and
/// in the log), never an exception or NaN. Segments with an endpoint more
/// than 1 px outside the mask are dropped with a warning.
/// vertical_vp: the image of the world's vertical direction, homogeneous
/// (K R_world_cam^T e_z; third coordinate 0 when it is at infinity), or null
/// when the attitude is unknown.
EdgeSelection select_ground_edges(const LineSegments& lines, const cv::Mat& ground_mask,
                                  const EdgeSelectionOptions& opt = {}, const Eigen::Vector3d* vertical_vp = nullptr);

/// Ceiling-wall edges: the same selection on the image turned upside down
/// (rows v -> rows - 1 - v), where the ceiling region is a "ground" at the
/// image bottom and a ceiling-wall edge has ceiling "below" it; results
/// (boundary, candidates, edges) are mapped back to the image's rows. The
/// region's holes (lamps, vents) are not part of xi, and a candidate needs
/// non-ceiling rows just below it (past the mask's boundary blur).
/// ceiling_mask: CV_8U, > 127 = ceiling. vertical_vp as for the ground.
struct CeilingEdgeOptions {
  double wall_below_px = 4.0;     // candidates need non-ceiling rows this far below them [px]
  // Ceiling-wall corners are often too low in contrast for a line detector
  // (two white surfaces; ICL's shaded side walls): xi itself, as a polyline
  // within boundary_tol_px, adds its straight pieces as candidates.
  double boundary_tol_px = 2.0;   // 0 = only the image's lines
  double boundary_min_px = 40.0;  // shortest such piece [px]

  template <class V>
  void visit(V& v) {
    v("wall_below_px", wall_below_px, "a ceiling-wall edge has non-ceiling mask rows this far below it, in half its columns [px]");
    v("boundary_tol_px", boundary_tol_px, "the ceiling boundary as a polyline within this tolerance adds its straight pieces as candidate edges [px] (0 = off)");
    v("boundary_min_px", boundary_min_px, "shortest boundary piece used as a candidate [px]");
  }
  void check() const;
};

EdgeSelection select_ceiling_edges(const LineSegments& lines, const cv::Mat& ceiling_mask,
                                   const EdgeSelectionOptions& opt = {}, const Eigen::Vector3d* vertical_vp = nullptr,
                                   const CeilingEdgeOptions& ceiling_opt = {});

/// Angle [deg, 0..90] between a segment's line and the direction from its
/// midpoint to the homogeneous image point vp (0: the line passes through vp).
double angle_to_vanishing_point(const LineSegment& s, const Eigen::Vector3d& vp);

/// Draws the selection over an image (xi yellow, candidates grey, selected
/// edges red with endpoints) for inspection.
cv::Mat draw_edge_selection(const cv::Mat& bgr, const EdgeSelection& sel);

}  // namespace popslam
