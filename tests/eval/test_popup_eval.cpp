// The single-image pop-up on real data (issue targets: depth <= 5 cm, >= 90 %
// of pixels within 0.1 m, plane normals <= 2 deg, coverage >= 60 %), as
// `popslam popup-eval` measures it: TUM fr3/cabinet keyframes, all 58 frames,
// GT roll/pitch/height in the floor-aligned world.
#include <gtest/gtest.h>

#include "popslam/eval/popup_eval.h"

namespace popslam {
namespace {

const std::string kCabinet = POPSLAM_SHARED_DIR "/data/tum_fr3_cabinet_keyframes";
const std::string kIcl = POPSLAM_SHARED_DIR "/data/icl_office_kt3";

PopupEvalReport evaluate(const std::string& dataset, const std::string& camera, PopupEvalGround ground) {
  PopupEvalOptions opt;
  opt.ground = ground;
  opt.use_vp = false;
  return evaluate_popup_sequence(dataset, camera, opt);
}

// Issue 4's single-image targets, on all 58 cabinet keyframes.
void expect_single_image_targets(const PopupEvalReport& r) {
  ASSERT_EQ(r.frames, 58);
  EXPECT_LE(r.depth.mean_abs_error(), 0.05);
  EXPECT_GE(r.depth.fraction_within(), 0.90);
  EXPECT_LE(r.normal_error_mean_deg, 2.0);
  EXPECT_GE(r.depth.coverage(), 0.60);
}

// Ground-truth floor masks: the pop-up's own error. Measured 2.30 cm,
// 99.2 %, 1.28 deg (median 1.27), coverage 70.6 %.
TEST(PopupEvalReal, CabinetWithGtFloorMasksMeetsTheSingleImageTargets) {
  expect_single_image_targets(evaluate(kCabinet, "tum-fr3", PopupEvalGround::kGt));
}

// The classical segmentation: measured 4.14 cm, 92.8 %, normals mean 1.90
// deg, coverage 81.4 %. Without these rules: walls that show almost nothing
// of themselves (popup min_wall_image_fraction) were 90 deg off the GT (a
// cable at the image top, a floor-coloured blob on the cabinet top) and made
// the mean 3.58 deg; a 16 px edge (min_edge_length) 14 deg off; floor-coloured
// cabinet tops (clear_floor_on_object_tops) made the depth error 5.81 cm.
TEST(PopupEvalReal, CabinetWithClassicalSegmentation) {
  expect_single_image_targets(evaluate(kCabinet, "tum-fr3", PopupEvalGround::kClassical));
}

// ICL office kt3 with GT floor masks: measured 3.80 cm, 98.6 % within
// 0.1 m, normals 0.79 deg, coverage 15.1 %: the single-image depth
// targets hold; the 60 % coverage does not (the floor is seen only in
// strips, filing cabinets and desks stand before most walls' feet). The GT
// masks leave out the band of wall (its first 3 cm) at each foot
// (trim_floor_mask_at_feet): with it the feet sat on the band's boundary
// and the walls stood ~7 cm too far (6.67 cm, 95.1 %). ICL's skirting
// boards are 8 px tall at 4 m: refine_edge_px 12 reaches the contact from
// their top line (8 px: 7.30 cm, 73.9 %).
TEST(PopupEvalReal, IclWithGtFloorMasks) {
  const PopupEvalReport r = evaluate(kIcl, "icl", PopupEvalGround::kGt);
  ASSERT_GE(r.frames, 100);
  EXPECT_LE(r.depth.mean_abs_error(), 0.05);
  EXPECT_GE(r.depth.fraction_within(), 0.90);
  EXPECT_LE(r.normal_error_mean_deg, 2.0);
}

// ICL with GT floor and ceiling masks, the ceiling's height estimated in
// each image (walls showing both contacts): walls are also popped from
// their ceiling contacts, above the desks and cabinets that hide their
// feet, and grow down the image to the furniture's outlines. Measured:
// 3.34 cm, 98.9 % within 0.1 m, normals 0.60 deg, coverage 47.6 % (15.1 %
// without the ceiling), 68.0 % counting the ceiling's pixels (2.91 cm); the
// height found in 94 of 100 frames, 0.55 cm off: every single-image target
// of the issue holds.
TEST(PopupEvalReal, IclWithGtCeilingMasksPopsWallsFromTheCeiling) {
  PopupEvalOptions opt;
  opt.ground = PopupEvalGround::kGt;
  opt.use_vp = false;
  opt.ceiling = PopupEvalCeiling::kGt;
  const PopupEvalReport r = evaluate_popup_sequence(kIcl, "icl", opt);
  const PopupEvalReport floor_only = evaluate(kIcl, "icl", PopupEvalGround::kGt);
  ASSERT_GE(r.frames, 100);
  // Three times the coverage (measured 3.2x) at the targets.
  EXPECT_GE(r.depth.coverage(), 3 * floor_only.depth.coverage());
  EXPECT_LE(r.depth.mean_abs_error(), 0.05);
  EXPECT_GE(r.depth.fraction_within(), 0.90);
  EXPECT_LE(r.normal_error_mean_deg, 2.0);
  EXPECT_GE(r.all_depth.coverage(), 0.60);
  EXPECT_GE(r.ceiling_frames, 80);
  // The image's ceiling height against the GT's: a pixel of a ceiling edge
  // 4 m away is ~1 cm (0.9 m above the camera).
  EXPECT_LE(r.ceiling_height_error_mean, 0.02);
  EXPECT_GE(r.ceiling_depth.fraction_within(), 0.90);
  // The growth (PopupOptions::grow_ceiling_walls) adds the coverage at the
  // same accuracy: measured 47.6 / 34.7 % (68.0 / 55.2 % with the ceiling),
  // 98.9 % within 0.1 m either way.
  PopupEvalOptions no_grow = opt;
  no_grow.popup.grow_ceiling_walls = false;
  const PopupEvalReport ng = evaluate_popup_sequence(kIcl, "icl", no_grow);
  EXPECT_GE(r.depth.coverage(), 1.2 * ng.depth.coverage());
  EXPECT_GE(r.depth.fraction_within(), ng.depth.fraction_within() - 0.01);
}

}  // namespace
}  // namespace popslam
