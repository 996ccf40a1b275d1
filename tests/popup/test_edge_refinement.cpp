// Ground edges checked against the floor mask before popping up: moved onto
// the mask's floor boundary (a line a few pixels up the wall, e.g. a
// skirting board's top) or onto the skirting's lower line when the image
// lines show it, and cut to the columns with floor below them (an occluder
// standing in front of the wall's foot).
#include <gtest/gtest.h>

#include <cmath>

#include "popslam/popup/popup.h"

namespace popslam {
namespace {

const Camera kCam(500, 500, 319.5, 239.5, 640, 480);
constexpr double kDeg = M_PI / 180.0;

LineSegment project_segment(const SE3& T, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const SE3 Tcw = T.inverse();
  return LineSegment{*kCam.project(Tcw * a), *kCam.project(Tcw * b)};
}

// Distance along the ray (camera z = 1 units) to the first hit of the box
// [lo, hi], or infinity.
double box_hit(const Eigen::Vector3d& c, const Eigen::Vector3d& r, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  double tmin = 0, tmax = 1e30;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(r(k)) < 1e-15) {
      if (c(k) < lo(k) || c(k) > hi(k)) return 1e30;
      continue;
    }
    double a = (lo(k) - c(k)) / r(k), b = (hi(k) - c(k)) / r(k);
    if (a > b) std::swap(a, b);
    tmin = std::max(tmin, a);
    tmax = std::min(tmax, b);
    if (tmin > tmax) return 1e30;
  }
  return tmin;
}

// Ray-cast floor mask of a wall y = yw with an optional box in front of it;
// box_pixels (optional) marks where the box is the first surface.
cv::Mat floor_mask(const SE3& T, double yw, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                   cv::Mat* box_pixels = nullptr) {
  cv::Mat mask(kCam.height(), kCam.width(), CV_8U, cv::Scalar(0));
  if (box_pixels) *box_pixels = cv::Mat(mask.size(), CV_8U, cv::Scalar(0));
  const Eigen::Vector3d c = T.translation();
  for (int v = 0; v < kCam.height(); ++v)
    for (int u = 0; u < kCam.width(); ++u) {
      const Eigen::Vector3d r = T.rotation() * kCam.ray({double(u), double(v)});
      const double t_floor = r.z() < 0 ? -c.z() / r.z() : 1e30;
      const double t_wall = r.y() > 0 ? (yw - c.y()) / r.y() : 1e30;
      const double t_box = box_hit(c, r, lo, hi);
      if (t_floor < std::min(t_wall, t_box)) mask.at<std::uint8_t>(v, u) = 255;
      if (box_pixels && t_box < std::min(t_floor, t_wall)) box_pixels->at<std::uint8_t>(v, u) = 255;
    }
  return mask;
}

TEST(EdgeRefinement, EdgeAboveTheFloorContactMovesOntoTheMaskBoundary) {
  const SE3 T = pose_from_roll_pitch_height(1 * kDeg, 8 * kDeg, 1.1);
  const double yw = 3.0, skirting = 0.03;
  const cv::Mat mask = floor_mask(T, yw, Eigen::Vector3d::Constant(1e3), Eigen::Vector3d::Constant(1e3));
  // The detected line: the skirting's top, 3 cm up the wall (~5 px above the
  // floor contact at 3 m).
  const LineSegment top = project_segment(T, {-1.2, yw, skirting}, {1.2, yw, skirting});
  PopupOptions off;
  off.refine_edges_to_mask = false;
  const PopupModel m0 = pop_up(kCam, T, {top}, mask, off);
  const PopupModel m1 = pop_up(kCam, T, {top}, mask, PopupOptions{});
  ASSERT_EQ(m0.planes.size(), 2u);
  ASSERT_EQ(m1.planes.size(), 2u);
  const Plane truth(Eigen::Vector3d(0, 1, 0), -yw);
  const auto offset_error = [&](const PoppedPlane& w) {
    return std::abs(w.plane_world.oriented_towards(truth.normal()).offset() - truth.offset());
  };
  // Unrefined: the wall lands where the floor meets the line's ray,
  // yw * h / (h - skirting) - yw ~ 8 cm behind.
  const double h = 1.1;
  EXPECT_NEAR(offset_error(m0.planes[1]), yw * h / (h - skirting) - yw, 0.01);
  // Refined: the mask boundary is known to half a pixel (between two rows)
  // plus half a pixel of row rounding; one pixel at the wall's foot moves
  // the floor point by z^2 / (fy h) (~1.6 cm at 3 m, the camera's pitch makes
  // it smaller).
  EXPECT_LT(offset_error(m1.planes[1]), yw * yw / (500.0 * h));
  EXPECT_LT(offset_error(m1.planes[1]), 0.25 * offset_error(m0.planes[1]));
  // The stored edge is the refined one (re-pop-up uses it).
  EXPECT_GT(m1.planes[1].ground_edge.p0.y(), top.left_to_right().p0.y() + 3.0);
}

TEST(EdgeRefinement, LineFarFromTheMaskBoundaryIsLeftAlone) {
  const SE3 T = pose_from_roll_pitch_height(0, 8 * kDeg, 1.1);
  const cv::Mat mask = floor_mask(T, 3.0, Eigen::Vector3d::Constant(1e3), Eigen::Vector3d::Constant(1e3));
  // 40 cm up the wall: tens of pixels above the boundary, beyond refine_edge_px.
  const LineSegment high = project_segment(T, {-1.2, 3.0, 0.4}, {1.2, 3.0, 0.4});
  PopupOptions opt;
  opt.require_floor_below = false;  // only the refinement is under test
  const PopupModel m = pop_up(kCam, T, {high}, mask, opt);
  ASSERT_EQ(m.planes.size(), 2u);
  EXPECT_LT((m.planes[1].ground_edge.p0 - high.left_to_right().p0).norm(), 1e-12);
  EXPECT_LT((m.planes[1].ground_edge.p1 - high.left_to_right().p1).norm(), 1e-12);
}

TEST(EdgeTrimming, EdgeIsCutWhereAnOccluderHidesTheWallsFoot) {
  // Wall y = 4; a 0.8 m box at y in [2, 2.5], x in [0.3, 2] hides the right
  // part of the wall's foot (the ray to it passes the box at 0.55 m height).
  const SE3 T = pose_from_roll_pitch_height(0, 10 * kDeg, 1.1);
  const Eigen::Vector3d lo(0.3, 2.0, 0.0), hi(2.0, 2.5, 0.8);
  cv::Mat box;
  const cv::Mat mask = floor_mask(T, 4.0, lo, hi, &box);
  const LineSegment foot = project_segment(T, {-1.5, 4.0, 0}, {1.5, 4.0, 0});
  // The camera is at x = y = 0: the line of sight to the foot (x, 4, 0)
  // enters the box through its side x = 0.3 (y in [2, 2.5], low enough
  // there) from x = 0.3 * 4 / 2.5 = 0.48 on.
  const double u_hidden = kCam.project(T.inverse() * Eigen::Vector3d(0.48, 4.0, 0))->x();
  PopupOptions off;
  off.trim_edges_to_floor = false;
  off.refine_edges_to_mask = false;
  PopupOptions on = off;
  on.trim_edges_to_floor = true;
  const PopupModel m0 = pop_up(kCam, T, {foot}, mask, off);
  const PopupModel m1 = pop_up(kCam, T, {foot}, mask, on);
  ASSERT_EQ(m0.planes.size(), 2u);
  ASSERT_EQ(m1.planes.size(), 2u);
  // Trimmed at the occluder (within the floor_run_px rows the floor test
  // needs and a pixel of rounding), the left end untouched.
  EXPECT_NEAR(m1.planes[1].ground_edge.p1.x(), u_hidden, on.floor_run_px + 1.0);
  EXPECT_LT((m1.planes[1].ground_edge.p0 - foot.left_to_right().p0).norm(), 1e-9);
  // The wall plane is the same (same line), but it no longer covers the box.
  EXPECT_LT(m1.planes[1].plane_world.error(m0.planes[1].plane_world).norm(), 1e-9);
  const auto wall_on_box = [&](const PopupModel& m) {
    return cv::countNonZero((m.labels == static_cast<int>(PlaneLabel::kWall)) & box);
  };
  const int box_px = cv::countNonZero(box);
  EXPECT_GT(wall_on_box(m0), box_px / 10);  // untrimmed: a big part of the box is "wall"
  // Trimmed: at most the few columns of the rounding above.
  EXPECT_LT(wall_on_box(m1), 0.02 * box_px);
}

TEST(EdgeRefinement, SkirtingsLowerLineIsTheFloorContact) {
  // Wall y = 3 with a 5 cm skirting board: the selected edge is its top
  // line (7 px above the contact here), the image lines also hold its lower
  // line, the contact, over part of the columns. The mask is a GT-style one
  // that counts the wall's first 3 cm as floor (a height tolerance), so its
  // boundary lies above the contact.
  const SE3 T = pose_from_roll_pitch_height(1 * kDeg, 8 * kDeg, 1.1);
  const double yw = 3.0, h = 1.1, band = 0.03;
  cv::Mat mask(kCam.height(), kCam.width(), CV_8U, cv::Scalar(0));
  for (int v = 0; v < kCam.height(); ++v)
    for (int u = 0; u < kCam.width(); ++u) {
      const Eigen::Vector3d c = T.translation(), r = T.rotation() * kCam.ray({double(u), double(v)});
      const double t_floor = r.z() < 0 ? -c.z() / r.z() : 1e30, t_wall = r.y() > 0 ? (yw - c.y()) / r.y() : 1e30;
      if (t_floor < t_wall || (c + t_wall * r).z() < band) mask.at<std::uint8_t>(v, u) = 255;
    }
  const LineSegment top = project_segment(T, {-1.2, yw, 0.05}, {1.2, yw, 0.05});
  const LineSegment contact = project_segment(T, {-0.5, yw, 0.0}, {0.6, yw, 0.0});
  const Plane truth(Eigen::Vector3d(0, 1, 0), -yw);
  const auto offset_error = [&](const PopupModel& m) {
    EXPECT_EQ(m.planes.size(), 2u);
    return m.planes.size() < 2 ? 1e9
                               : std::abs(m.planes[1].plane_world.oriented_towards(truth.normal()).offset() - truth.offset());
  };
  PopupOptions opt;
  opt.snap_walls_to_manhattan = false;  // only the foot is under test
  PopupOptions off = opt;
  off.contact_drop_px = 0;
  // Without the drop the mask refinement puts the foot 3 cm up the wall:
  // yw * h / (h - band) - yw, 8.4 cm behind, to a pixel (1.6 cm here).
  const double refined = offset_error(pop_up(kCam, T, {top}, mask, off, {top, contact}));
  EXPECT_NEAR(refined, yw * h / (h - band) - yw, yw * yw / (500.0 * h));
  // With it the foot is the contact line, exact up to the line's position.
  const PopupModel dropped = pop_up(kCam, T, {top}, mask, opt, {top, contact});
  EXPECT_LT(offset_error(dropped), 0.005);
  // It keeps the selected edge's columns.
  EXPECT_NEAR(dropped.planes[1].ground_edge.p0.x(), top.left_to_right().p0.x(), 1e-9);
  EXPECT_NEAR(dropped.planes[1].ground_edge.p1.x(), top.left_to_right().p1.x(), 1e-9);
  // Not dropped: a lower line beyond contact_drop_px (a line 30 cm in front
  // of the wall on the floor is ~20 px lower), one running past the edge's
  // columns, one without floor below it.
  const LineSegment far_below = project_segment(T, {-0.5, yw - 0.3, 0.0}, {0.6, yw - 0.3, 0.0});
  const LineSegment wider = project_segment(T, {-1.5, yw, 0.0}, {1.5, yw, 0.0});
  for (const LineSegment& other : {far_below, wider})
    EXPECT_NEAR(offset_error(pop_up(kCam, T, {top}, mask, opt, {top, other})), refined, 1e-9);
  cv::Mat no_floor = mask.clone();
  no_floor.setTo(0);
  no_floor(cv::Rect(0, 0, kCam.width(), 5)).setTo(255);  // floor only far from both lines
  PopupOptions no_floor_opt = opt;
  no_floor_opt.require_floor_below = false;
  no_floor_opt.refine_edges_to_mask = false;
  const PopupModel kept = pop_up(kCam, T, {top}, no_floor, no_floor_opt, {top, contact});
  ASSERT_EQ(kept.planes.size(), 2u);
  EXPECT_LT((kept.planes[1].ground_edge.p0 - top.left_to_right().p0).norm(), 1e-9);
}

}  // namespace
}  // namespace popslam
