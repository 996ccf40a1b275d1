#pragma once
// Measuring the single-image pop-up on a dataset with ground-truth depth and
// poses (the numbers of `popslam popup-eval`):
//  - the pose given to the pop-up is the GT pose in a floor-aligned world
//    (T_floor_world from RANSAC on GT depth, io/floor_alignment.h);
//  - depth error and fraction within 0.1 m over the pixels labelled ground or
//    wall, coverage of the image (eval/depth_metrics.h);
//  - normal error of each popped plane against the GT-depth RANSAC plane
//    covering most of its pixels;
//  - rotation from vanishing points (eq. 5) against the GT roll/pitch.
#include <array>
#include <functional>
#include <string>
#include <vector>

#include "popslam/core/enum_names.h"
#include "popslam/eval/depth_metrics.h"
#include "popslam/geometry/plane_ransac.h"
#include "popslam/io/floor_alignment.h"
#include "popslam/lines/edge_selection.h"
#include "popslam/lines/line_detector.h"
#include "popslam/popup/popup_options.h"
#include "popslam/popup/vanishing_points.h"
#include "popslam/segment/ground_segmenter.h"

namespace popslam {

/// The ground masks: the GT floor's, or those of a segment backend.
enum class PopupEvalGround { kGt, kClassical, kMasks, kOnnx, kLearned };
constexpr std::array<EnumName<PopupEvalGround>, 5> enum_names(PopupEvalGround) {
  return {{{"gt", PopupEvalGround::kGt}, {"classical", PopupEvalGround::kClassical},
           {"masks", PopupEvalGround::kMasks}, {"onnx", PopupEvalGround::kOnnx}, {"learned", PopupEvalGround::kLearned}}};
}

/// The segment backend of a non-gt ground source.
constexpr SegmentBackend segment_backend_of(PopupEvalGround g) {
  return g == PopupEvalGround::kMasks     ? SegmentBackend::kMasks
         : g == PopupEvalGround::kOnnx    ? SegmentBackend::kOnnx
         : g == PopupEvalGround::kLearned ? SegmentBackend::kLearned
                                          : SegmentBackend::kClassical;
}

/// Ceiling evidence for the pop-up.
/// segmenter: the ground segmenter's own ceiling mask (multi-class backends:
/// learned, onnx with ceiling classes); nothing for floor-only backends.
enum class PopupEvalCeiling { kNone, kGt, kClassical, kSegmenter };
constexpr std::array<EnumName<PopupEvalCeiling>, 4> enum_names(PopupEvalCeiling) {
  return {{{"none", PopupEvalCeiling::kNone}, {"gt", PopupEvalCeiling::kGt}, {"classical", PopupEvalCeiling::kClassical},
           {"segmenter", PopupEvalCeiling::kSegmenter}}};
}

/// Where the ceiling's height comes from.
enum class PopupEvalCeilingHeight { kImage, kGt };
constexpr std::array<EnumName<PopupEvalCeilingHeight>, 2> enum_names(PopupEvalCeilingHeight) {
  return {{{"image", PopupEvalCeilingHeight::kImage}, {"gt", PopupEvalCeilingHeight::kGt}}};
}

struct PopupEvalOptions {
  PopupEvalGround ground = PopupEvalGround::kGt;
  SegmentOptions segment;      // backend options when ground != gt (backend is set from ground)
  int max_frames = 0;          // 0 = all frames
  int min_plane_overlap = 500; // pixels for a plane normal match
  std::string overlay_dir;     // if set, overlay_<stem>.png for every overlay_every-th frame
  int overlay_every = 10;
  bool use_vp = true;          // also measure the VP rotation
  // Ceiling evidence for the pop-up: none | gt (GT ceiling masks from depth
  // and pose) | classical (segment/ceiling_segmentation.h); its height:
  // image (popup estimate_ceiling_height) | gt (the dataset's, FloorAlignment).
  PopupEvalCeiling ceiling = PopupEvalCeiling::kNone;
  PopupEvalCeilingHeight ceiling_height = PopupEvalCeilingHeight::kImage;
  // GT ceiling mask: pixels within this of the ceiling plane. Not the
  // floor's 3 cm: the band of wall within 3 cm of the ceiling is 4 px at
  // 4 m, which moves the mask's boundary (and edges on it) down the wall,
  // and at the ceiling's grazing view that puts ICL's walls popped from it
  // 12 cm too far (docs/popup.md, "Ceiling segmentation").
  // ICL's depth is rendered: its ceiling is flat to well under 1 cm.
  double ceiling_mask_tol = 0.01;
  // GT floor masks without the band of wall (an occluder's first 3 cm) at
  // each foot (eval trim_floor_mask_at_feet).
  bool trim_gt_feet = true;
  CeilingEdgeOptions ceiling_edges;
  PopupOptions popup;
  LineDetectorOptions lines;
  EdgeSelectionOptions edges;
  VanishingPointOptions vp;
  FloorOptions floor;
  RansacPlaneOptions gt_planes;
};

struct PopupEvalReport {
  std::string dataset;
  PopupEvalGround ground = PopupEvalGround::kGt;
  int frames = 0;
  DepthErrorStats depth;          // ground + wall pixels
  DepthErrorStats ceiling_depth;  // ceiling pixels (with ceiling evidence)
  DepthErrorStats all_depth;      // ground + wall + ceiling pixels
  int ceiling_frames = 0;         // frames popped with a ceiling
  int ceiling_walls = 0;          // good walls popped from a ceiling edge
  double ceiling_height_error_mean = 0;  // |used - GT| over ceiling_frames [m] (when the GT has one)
  double ceiling_mask_iou = -1;   // mean IoU of the ceiling masks vs GT (classical; -1 = not measured)
  PopupEvalCeiling ceiling = PopupEvalCeiling::kNone;
  int planes_matched = 0, planes_unmatched = 0;
  double normal_error_mean_deg = 0, normal_error_median_deg = 0;
  double ground_normal_error_mean_deg = 0, wall_normal_error_mean_deg = 0;
  int walls_total = 0;            // popped walls (good ones)
  int walls_snapped = 0;          // of these, normals snapped to the VP Manhattan frame
  int frames_without_walls = 0;
  int vp_ok = 0;
  double vp_gravity_median_deg = 0, vp_gravity_mean_deg = 0;
  // Full rotation (gravity and yaw), the dataset's Manhattan yaw fitted
  // once over the frames (manhattan_rotation_errors_fitted_yaw).
  double vp_rotation_median_deg = 0, vp_rotation_mean_deg = 0;
  double popup_ms_mean = 0;       // lines + edges + pop-up, per frame (wall clock)
  std::vector<std::string> notes;
  std::string to_text() const;
};

/// Runs the evaluation over a sequence folder (TUM, ICL or plain folder with
/// depth and poses, io/sequence.h). camera: a preset or calibration file.
PopupEvalReport evaluate_popup_sequence(const std::string& dataset_dir, const std::string& camera,
                                        const PopupEvalOptions& opt);

struct VpSyntheticReport {
  int frames = 0, ok = 0;
  double gravity_median_deg = 0, rotation_median_deg = 0, gravity_max_deg = 0;
  std::string to_text() const;
};
/// VP rotation error on n synthetic Manhattan frames (0.5 px noise, 10 %
/// outliers, seeds 1..n).
VpSyntheticReport evaluate_vp_synthetic(int n, const VanishingPointOptions& opt = {});

}  // namespace popslam
