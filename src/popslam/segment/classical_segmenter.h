#pragma once
// Training-free ground segmentation for low-texture indoor images.
//
// Model: in each image column the visible floor is one run of rows from the
// image bottom up to the ground-wall (or ground-object) boundary b(u). The
// boundary curve is the minimiser, found exactly by dynamic programming over
// columns, of
//
//   E(b) = sum_u [ sum_{v >= b(u)} (-LLR(u, v) + w_inside_edge * T(u, v))
//                  -  w_edge * G(u, b(u)) ]
//        + sum_u min(w_smooth * |b(u) - b(u+1)|, jump_cost)
//
// where LLR = log p(colour | floor) - log p(colour | other) from two Lab
// colour histograms (blurred over neighbouring bins, mixed with a uniform
// density so that colours never seen on the floor count as "other"), G the
// normalised vertical colour gradient at the boundary, T the normalised
// gradient magnitude inside the run (floors are low-texture; objects standing
// on them have edges), and the truncated L1 term keeps the curve coherent
// while allowing jumps at occluders. The floor histogram is seeded with the
// dominant colour of the bottom-centre band (non-edge pixels within one bin
// of its mode: the band may also hold furniture); "other" with the pixels
// above the horizon when it is known, else the top rows, which the floor then
// may not claim either (cap_top_without_horizon). With iterations > 1
// both are re-estimated from the DP labelling (as in GrabCut). When the
// camera and T_world_cam (z-up world, floor at z = 0) are given, the horizon
// of the floor plane also bounds b(u). The DP runs on an image downscaled to
// work_width; the curve is then refined at full resolution to the strongest
// horizontal edge within refine_band_px (a second, band-limited DP on the
// offsets), i.e. snapped to edges. Floor seen again above an occluder (behind
// a cabinet), which one run per column cannot hold, is added afterwards as
// large low-texture blobs of clearly floor-like colour between the curve and
// the horizon (extra_*). A run that ends at a weak step below a strong edge
// is extended to that edge through smooth pixels of floor chroma (climb_*):
// the contact shadow or highlight at an object's base otherwise keeps the
// object's bottom edge, its ground-wall edge, out of the boundary (TUM
// cabinet keyframes 13-21: no wall popped at all). About 2 ms CPU at
// 640x480 (bench_segment, 2026-12-18).
//
// Measured (bench_segment --eval, all frames, GT pose prior for ICL/TUM, GT
// floor re-fitted per frame): mean floor IoU 0.64 on the corridor samples
// (0.66 with a level-camera hint), 0.19 on ICL kt3 and 0.92 on TUM
// fr3/cabinet. Known failures: furniture whose colour matches the floor and
// that touches the floor run is swallowed (ICL: the dark desk front and the
// carpet differ by only ~5-7 units in Lab a, b, i.e. share one 16-unit chroma
// bin, and the desk fills the bottom band; in about half of the kt3 frames the
// floor covers < 2.5% of the image, away from the bottom band; bright
// corridor walls);
// multi-coloured floors (corridor rgb_0700 tiles) keep only the seed colour
// unless seed_second_mode_fraction is set; far, differently lit floor is missed.
// With its colour models fitted to each image's GT labels instead of its
// seeds (oracle_labels below) and 2-unit chroma bins it reaches 0.69 (ICL),
// 0.79 (corridor) and 0.97 (TUM): on ICL the seed is most of the gap, and
// the rest is the model's (docs/popup.md, "Floor IoU: what colour allows").
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "popslam/core/error.h"
#include "popslam/geometry/camera.h"
#include "popslam/geometry/se3.h"

namespace popslam {

struct ClassicalSegmenterOptions {
  int work_width = 160;
  double seed_bottom_fraction = 0.12;
  double seed_center_fraction = 0.5;
  double other_top_fraction = 0.35;
  int seed_mode_blur = 1;
  int seed_lightness_bins = 1;
  double seed_flood_fraction = 0.0;
  double seed_second_mode_fraction = 0.0;
  int hist_bins = 16;
  double chroma_range = 128;
  double floor_uniform = 0.02;
  double other_uniform = 0.5;
  double llr_clip = 3.0;
  double w_edge = 6.0;
  double w_inside_edge = 6.0;
  double w_smooth = 0.6;
  double jump_cost = 12.0;
  int iterations = 2;
  int climb_max_rows = 16;
  int climb_min_columns = 3;
  double climb_smooth = 0.3;
  double climb_edge = 0.6;
  double climb_chroma_tolerance = 8.0;
  bool use_horizon = true;
  bool cap_top_without_horizon = true;
  double horizon_margin_px = 2.0;
  int refine_band_px = 4;
  double refine_smooth = 0.5;
  double extra_min_area = 0.01;
  double extra_min_llr = 1.0;
  double extra_max_texture = 0.5;

  template <class V>
  void visit(V& v) {
    v("work_width", work_width, "width of the downscaled image the boundary DP runs on [px]");
    v("seed_bottom_fraction", seed_bottom_fraction, "floor seed: this bottom fraction of the rows ...");
    v("seed_center_fraction", seed_center_fraction, "... and this central fraction of the columns");
    v("seed_mode_blur", seed_mode_blur, "floor seed mode: passes of the 3x3x3 bin blur before taking the peak (noisy floors)");
    v("seed_lightness_bins", seed_lightness_bins, "floor seed: bins within this many L bins (and one a, b bin) of the mode (shading)");
    v("seed_flood_fraction", seed_flood_fraction, "floor seed: also bins connected to the mode through blurred band density >= this x the mode's (0 = off)");
    v("seed_second_mode_fraction", seed_second_mode_fraction, "floor seed: a second colour peak joins when its density is >= this x the mode's (0 = off)");
    v("other_top_fraction", other_top_fraction, "non-floor seed without a horizon: this top fraction of the rows");
    v("hist_bins", hist_bins, "bins per Lab channel of the colour histograms");
    v("chroma_range", chroma_range, "a and b histogram bins span 128 +- this (8-bit Lab; 128 = full range)");
    v("floor_uniform", floor_uniform, "weight of the uniform component of the floor colour density");
    v("other_uniform", other_uniform, "weight of the uniform component of the non-floor colour density");
    v("llr_clip", llr_clip, "per-pixel log-likelihood ratio clipped to +-this");
    v("w_edge", w_edge, "weight of the boundary edge strength (per column, in LLR units)");
    v("w_inside_edge", w_inside_edge, "cost of each edge response inside the floor run (floors are low-texture)");
    v("w_smooth", w_smooth, "boundary smoothness: cost per row of change between columns (work resolution)");
    v("jump_cost", jump_cost, "truncation of the smoothness cost (allows jumps at occluders)");
    v("iterations", iterations, "colour model re-estimations from the DP labelling (>= 1)");
    v("climb_max_rows", climb_max_rows, "contact strips: a run ending at a weak step climbs at most this many work rows of smooth floor-chroma pixels to a strong edge (0 = off)");
    v("climb_min_columns", climb_min_columns, "... kept only in runs of at least this many adjacent work columns");
    v("climb_smooth", climb_smooth, "... the climbed rows' normalised vertical step stays at or below this");
    v("climb_edge", climb_edge, "... and the edge it ends at (and the run's weak start) is judged by this normalised step");
    v("climb_chroma_tolerance", climb_chroma_tolerance, "... climbed pixels within this Lab a, b distance of the floor's mean chroma");
    v("cap_top_without_horizon", cap_top_without_horizon, "without a horizon, no floor in the top other_top_fraction of the rows (the non-floor seed)");
    v("use_horizon", use_horizon, "bound the floor by the horizon when camera and T_world_cam are given");
    v("horizon_margin_px", horizon_margin_px, "floor starts this far below the horizon [px, full resolution]");
    v("refine_band_px", refine_band_px, "full-resolution edge snapping band, +- rows [px] (0 = none)");
    v("refine_smooth", refine_smooth, "full-resolution snapping: cost per row of change between columns");
    v("extra_min_area", extra_min_area, "floor blobs above the curve (behind occluders): min area, fraction of the image (0 = off)");
    v("extra_min_llr", extra_min_llr, "... whose 5x5-smoothed colour LLR exceeds this ...");
    v("extra_max_texture", extra_max_texture, "... and whose 5x5-smoothed normalised gradient stays below this");
  }
  void check() const;
};

/// Horizon of the floor plane: for each image column u, the first row whose
/// ray points below the horizon, i.e. up_cam . K^-1 (u, v, 1) < 0 with
/// up_cam = R_world_cam^T e_z. Returns nullopt when the camera looks (almost)
/// straight down or up (no horizon row in the image geometry sense).
/// cam must match the image size (it is scaled when only the size differs).
std::optional<std::vector<double>> floor_horizon_rows(const Camera& cam, const SE3& T_world_cam, int width,
                                                      int height);

/// A floor probability from another model (the learned network) fused into
/// the colour model: its log-odds, times weight, join the per-pixel colour
/// log-likelihood ratio the boundary DP sums, and with seed its confident
/// pixels seed the two colour models in place of the bottom-centre and
/// above-horizon seeds. The DP still puts the boundary on image edges, one
/// run per column.
struct FloorPrior {
  cv::Mat probability;            // CV_32F, the image's size, in [0, 1]
  double weight = 1.0;            // LLR units per unit of prior log-odds
  bool seed = true;               // colour models seeded by the prior (else by the image)
  double seed_probability = 0.8;  // floor seed where p > this, other seed where p < 1 - this
};

struct ClassicalSegmentation {
  cv::Mat mask;                  // CV_8U 255 = ground
  std::vector<double> boundary;  // per full-res column, first ground row (height = none)
  bool used_horizon = false;
  cv::Mat llr;  // CV_32F, work resolution: last colour log-likelihood ratio (diagnostics)
};

/// Runs the method. bgr: CV_8UC3 or CV_8UC1. camera/T_world_cam optional.
/// oracle_labels (evaluation only, CV_8U of the image's size: 255 floor,
/// 0 other, anything else unknown): the two colour models are fitted to
/// these labels instead of the seeds, once (no re-estimation), so that the
/// rest of the model (edges, texture, DP, snapping) is scored with the best
/// colour model the image allows (`popslam eval-segment --seg
/// classical-oracle`). prior (optional): see FloorPrior; the oracle labels,
/// when given too, still fit the colour models.
ClassicalSegmentation segment_floor_classical(const cv::Mat& bgr, const ClassicalSegmenterOptions& opt,
                                              const std::optional<Camera>& camera = std::nullopt,
                                              const std::optional<SE3>& T_world_cam = std::nullopt,
                                              const cv::Mat& oracle_labels = cv::Mat(),
                                              const FloorPrior* prior = nullptr);

}  // namespace popslam
