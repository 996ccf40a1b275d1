// The single-image pop-up on real data (issue targets: depth <= 5 cm, >= 90 %
// of pixels within 0.1 m, plane normals <= 2 deg, coverage >= 60 %), as
// `popslam popup-eval` measures it: TUM fr3/cabinet keyframes, all 58 frames,
// GT roll/pitch/height in the floor-aligned world.
#include <gtest/gtest.h>

#include "popslam/popup/popup_eval.h"

namespace popslam {
namespace {

const std::string kCabinet = POPSLAM_SHARED_DIR "/data/tum_fr3_cabinet_keyframes";
const std::string kIcl = POPSLAM_SHARED_DIR "/data/icl_office_kt3";

PopupEvalReport evaluate(const std::string& dataset, const std::string& camera, const std::string& ground) {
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
  expect_single_image_targets(evaluate(kCabinet, "tum-fr3", "gt"));
}

// The classical segmentation: measured 4.14 cm, 92.8 %, normals mean 1.90
// deg, coverage 81.4 %. Before: walls that show almost nothing of themselves
// (popup min_wall_image_fraction) were 90 deg off the GT (a cable at the
// image top, a floor-coloured blob on the cabinet top) and made the mean
// 3.58 deg; a 16 px edge (min_edge_length) 14 deg off; floor-coloured
// cabinet tops (clear_floor_on_object_tops) made the depth error 5.81 cm.
TEST(PopupEvalReal, CabinetWithClassicalSegmentation) {
  expect_single_image_targets(evaluate(kCabinet, "tum-fr3", "classical"));
}

// ICL office kt3 with GT floor masks: measured 6.67 cm, 95.1 % within
// 0.1 m, normals 0.51 deg, coverage 15.3 %. The floor is seen only in
// strips, walls are popped up only from their floor contacts and filing
// cabinets or desks stand in front of most of them: the 5 cm and 60 %
// coverage targets are not met. ICL's walls have skirting boards: without
// moving a foot onto the skirting's lower line (popup.contact_drop_px) the
// feet sit on the GT mask's boundary, which counts 3 cm of wall as floor,
// and the mean is 9.27 cm (92.9 %); 8 cm guards the mean between the two.
TEST(PopupEvalReal, IclWithGtFloorMasks) {
  const PopupEvalReport r = evaluate(kIcl, "icl", "gt");
  ASSERT_GE(r.frames, 100);
  EXPECT_LE(r.depth.mean_abs_error(), 0.08);
  EXPECT_GE(r.depth.fraction_within(), 0.90);
  EXPECT_LE(r.normal_error_mean_deg, 2.0);
  PopupEvalOptions no_drop;
  no_drop.ground = "gt";
  no_drop.use_vp = false;
  no_drop.popup.contact_drop_px = 0;
  const PopupEvalReport r0 = evaluate_popup_sequence(kIcl, "icl", no_drop);
  EXPECT_LT(r.depth.mean_abs_error(), 0.8 * r0.depth.mean_abs_error());  // measured 0.72
}

// ICL with GT floor and ceiling masks, the ceiling's height estimated in
// each image (walls showing both contacts): walls are also popped from
// their ceiling contacts, above the desks and cabinets that hide their
// feet. Measured: 6.18 cm, 94.5 % within 0.1 m, coverage 33.9 % (15.3 %
// without), normals 0.36 deg; height found in 90 of 100 frames, 0.99 cm off
// (7.59 cm, 91.9 % before feet moved onto skirting lines).
TEST(PopupEvalReal, IclWithGtCeilingMasksPopsWallsFromTheCeiling) {
  PopupEvalOptions opt;
  opt.ground = "gt";
  opt.use_vp = false;
  opt.ceiling = "gt";
  const PopupEvalReport r = evaluate_popup_sequence(kIcl, "icl", opt);
  const PopupEvalReport floor_only = evaluate(kIcl, "icl", "gt");
  ASSERT_GE(r.frames, 100);
  // Twice the coverage, and the added walls lower the mean error.
  EXPECT_GE(r.depth.coverage(), 2 * floor_only.depth.coverage());
  EXPECT_LT(r.depth.mean_abs_error(), floor_only.depth.mean_abs_error());
  EXPECT_GE(r.depth.fraction_within(), 0.90);
  EXPECT_LE(r.normal_error_mean_deg, 2.0);
  EXPECT_GE(r.ceiling_frames, 80);
  // The image's ceiling height against the GT's: a pixel of a ceiling edge
  // 4 m away is ~1 cm (0.9 m above the camera).
  EXPECT_LE(r.ceiling_height_error_mean, 0.02);
  EXPECT_GE(r.ceiling_depth.fraction_within(), 0.90);
  // Walls from the ceiling grow down the image to the furniture's outlines
  // (PopupOptions::grow_ceiling_walls): the coverage target counting
  // the ceiling's pixels (measured 65.6 %; 53.5 % without the growth, at
  // 94.9 % within 0.1 m either way).
  EXPECT_GE(r.all_depth.coverage(), 0.60);
  PopupEvalOptions no_grow = opt;
  no_grow.popup.grow_ceiling_walls = false;
  const PopupEvalReport ng = evaluate_popup_sequence(kIcl, "icl", no_grow);
  EXPECT_GE(r.depth.coverage(), 1.2 * ng.depth.coverage());  // measured 46.0 / 33.9 %
  EXPECT_GE(r.depth.fraction_within(), ng.depth.fraction_within() - 0.01);
}

}  // namespace
}  // namespace popslam
