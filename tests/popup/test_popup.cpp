// Pop-up from an arbitrary pose on synthetic scenes with exact answers.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <opencv2/imgproc.hpp>

#include "popslam/core/error.h"
#include "popslam/popup/plane_render.h"
#include "popslam/popup/popup.h"

namespace popslam {
namespace {

const Camera kCam(500, 500, 319.5, 239.5, 640, 480);
constexpr double kDeg = M_PI / 180.0;

// The image of a floor segment between world points a and b (z = 0).
LineSegment project_floor_segment(const SE3& T, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const SE3 Tcw = T.inverse();
  return LineSegment{*kCam.project(Tcw * a), *kCam.project(Tcw * b)};
}

// Camera z of the ray through (u, v) hitting a world plane, by direct solve.
double depth_on_world_plane(const SE3& T, const Plane& pw, double u, double v) {
  const Eigen::Vector3d r = T.rotation() * kCam.ray({u, v});
  const double lambda = -pw.signed_distance(T.translation()) / pw.normal().dot(r);
  return lambda;  // ray.z == 1, so lambda is the camera z
}

bool all_finite(const cv::Mat& m) { return cv::checkRange(m, true, nullptr, -1e30, 1e30); }

TEST(PopupPose, RollPitchHeightRoundTripAndConvention) {
  const SE3 T = pose_from_roll_pitch_height(4 * kDeg, 12 * kDeg, 1.3, 33 * kDeg);
  const auto rph = roll_pitch_height(T);
  EXPECT_NEAR(rph.roll, 4 * kDeg, 1e-12);
  EXPECT_NEAR(rph.pitch, 12 * kDeg, 1e-12);
  EXPECT_NEAR(rph.height, 1.3, 1e-12);
  // pitch > 0 looks down: the optical axis has a negative world z.
  EXPECT_LT((T.rotation() * Eigen::Vector3d::UnitZ()).z(), 0);
  // roll > 0 lowers the camera's right side: camera x has negative world z.
  EXPECT_LT((T.rotation() * Eigen::Vector3d::UnitX()).z(), 0);
  // The level camera at height 1 maps camera y to -z_world (reference §1.2).
  const SE3 L = pose_from_roll_pitch_height(0, 0, 1.0);
  EXPECT_NEAR((L.rotation() * Eigen::Vector3d::UnitY() - Eigen::Vector3d(0, 0, -1)).norm(), 0, 1e-15);
}

TEST(PopupWall, RecoversWallPlaneFromItsGroundEdge) {
  const SE3 T = pose_from_roll_pitch_height(3 * kDeg, 10 * kDeg, 1.2, 20 * kDeg);
  // Wall y_w = 4 (as seen from a camera at the origin).
  const LineSegment e = project_floor_segment(T, {-1, 4, 0}, {1.5, 4, 0});
  const auto w = pop_up_wall(kCam, T, e, PopupOptions{});
  ASSERT_TRUE(w.has_value());
  const Plane truth(Eigen::Vector3d(0, 1, 0), -4.0);
  // Exact up to round-off: the edge is the exact image of the floor line.
  EXPECT_LT(w->plane_world.error(truth).norm(), 1e-9);
  // Normal points away from the camera (the camera is on its negative side).
  EXPECT_LT(w->plane_world.signed_distance(T.translation()), 0);
  EXPECT_NEAR(w->distance_to_camera, 4.0, 1e-9);
  EXPECT_TRUE(w->good);
  // plane_cam is plane_world seen from the camera (eq. 1).
  EXPECT_LT(w->plane_cam.error(truth.transformed_to(T)).norm(), 1e-9);
  ASSERT_EQ(w->polygon_world.size(), 4u);
  EXPECT_NEAR(w->polygon_world[2].z(), 3.0, 1e-12);  // default wall height
}

TEST(PopupWall, FarWallIsNotGoodAndEdgeAboveHorizonIsRejected) {
  const SE3 T = pose_from_roll_pitch_height(0, 5 * kDeg, 1.0);
  const auto far = pop_up_wall(kCam, T, project_floor_segment(T, {-1, 12, 0}, {1, 12, 0}), PopupOptions{});
  ASSERT_TRUE(far.has_value());
  EXPECT_FALSE(far->good);  // 12 m > plane_cam_dist_thre = 10 m
  // A segment above the horizon (v small) does not meet the floor.
  const LineSegment sky{{100, 5}, {400, 5}};
  EXPECT_FALSE(pop_up_wall(kCam, T, sky, PopupOptions{}).has_value());
}

// A wall of which the image shows a strip of 15 rows above its edge (the
// edge near the image top) is not good; the same edge lower in the image,
// with 300 rows of wall above it, is.
TEST(PopupWall, WallShowingAlmostNothingOfItselfIsNotGood) {
  const SE3 T = pose_from_roll_pitch_height(0, 40 * kDeg, 1.1);  // horizon far above the image
  const PopupOptions opt;
  const double min_px = opt.min_wall_image_fraction * kCam.width() * kCam.height();  // 2458 px
  const PopupModel top = pop_up(kCam, T, {LineSegment{{200, 15}, {300, 15}}}, cv::Mat(), opt);
  ASSERT_EQ(top.planes.size(), 2u);
  EXPECT_FALSE(top.planes[1].good);  // ~100 x 15 px visible
  bool warned = false;
  for (const auto& w : top.warnings) warned |= w.find("too little of the image") != std::string::npos;
  EXPECT_TRUE(warned);
  EXPECT_EQ(cv::countNonZero(top.labels == static_cast<int>(PlaneLabel::kWall)), 0);
  const PopupModel low = pop_up(kCam, T, {LineSegment{{200, 300}, {300, 300}}}, cv::Mat(), opt);
  ASSERT_EQ(low.planes.size(), 2u);
  EXPECT_TRUE(low.planes[1].good);
  EXPECT_GT(cv::countNonZero(low.labels == static_cast<int>(PlaneLabel::kWall)), min_px);
  PopupOptions off = opt;
  off.min_wall_image_fraction = 0;
  EXPECT_TRUE(pop_up(kCam, T, {LineSegment{{200, 15}, {300, 15}}}, cv::Mat(), off).planes[1].good);
}

class PopupScene : public ::testing::Test {
 protected:
  SE3 T = pose_from_roll_pitch_height(2 * kDeg, 8 * kDeg, 1.1, 0);
  Plane wall_w{Eigen::Vector3d(0, 1, 0), -3.0};
  LineSegments edges{project_floor_segment(T, {-1.5, 3, 0}, {1.5, 3, 0})};
};

TEST_F(PopupScene, DenseDepthIsTheRayPlaneIntersection) {
  const PopupModel m = pop_up(kCam, T, edges, cv::Mat(), PopupOptions{});
  ASSERT_TRUE(m.has_ground());
  ASSERT_EQ(m.planes.size(), 2u);
  EXPECT_TRUE(m.warnings.empty());
  const LineSegment e = m.planes[1].ground_edge;
  const double um = 0.5 * (e.p0.x() + e.p1.x());
  const double vm = 0.5 * (e.p0.y() + e.p1.y());
  const int u = static_cast<int>(std::lround(um));
  // Above the edge: wall; below: ground. Depth is float: 1e-5 relative.
  const int v_wall = static_cast<int>(vm) - 40, v_gnd = static_cast<int>(vm) + 40;
  EXPECT_EQ(m.labels.at<std::uint8_t>(v_wall, u), static_cast<int>(PlaneLabel::kWall));
  EXPECT_EQ(m.plane_index.at<std::int16_t>(v_wall, u), 1);
  EXPECT_NEAR(m.depth.at<float>(v_wall, u), depth_on_world_plane(T, wall_w, u, v_wall), 1e-5 * 3);
  EXPECT_EQ(m.labels.at<std::uint8_t>(v_gnd, u), static_cast<int>(PlaneLabel::kGround));
  EXPECT_NEAR(m.depth.at<float>(v_gnd, u), depth_on_world_plane(T, Plane(Eigen::Vector4d(0, 0, 1, 0)), u, v_gnd),
              1e-5 * 3);
  // Left of the wall's left vertical and above the horizon: nothing.
  EXPECT_EQ(m.labels.at<std::uint8_t>(5, 2), 0);
  EXPECT_EQ(m.depth.at<float>(5, 2), 0.0f);
  EXPECT_TRUE(all_finite(m.depth));
  EXPECT_TRUE(all_finite(m.depth_sigma));
  // Every labelled pixel has a depth and vice versa.
  EXPECT_EQ(cv::countNonZero(m.labels), cv::countNonZero(m.depth));
}

TEST_F(PopupScene, WallColumnsFollowProjectedWorldVerticals) {
  // With roll the world vertical is not the image vertical: the wall region
  // at the height of the wall top must stay inside the projected verticals.
  T = pose_from_roll_pitch_height(10 * kDeg, 5 * kDeg, 1.1, 0);
  edges = {project_floor_segment(T, {-1, 3, 0}, {1, 3, 0})};
  const PopupModel m = pop_up(kCam, T, edges, cv::Mat(), PopupOptions{});
  const SE3 Tcw = T.inverse();
  const Eigen::Vector2d top_left = *kCam.project(Tcw * Eigen::Vector3d(-1, 3, 2.0));
  const Eigen::Vector2d top_right = *kCam.project(Tcw * Eigen::Vector3d(1, 3, 2.0));
  const Eigen::Vector2d mid = 0.5 * (top_left + top_right);
  EXPECT_EQ(m.labels.at<std::uint8_t>(std::lround(mid.y()), std::lround(mid.x())), 2);
  // 3 px outside the projected vertical edge at that height: not the wall.
  const Eigen::Vector2d out = top_left + 3.0 * (top_left - top_right).normalized();
  EXPECT_NE(m.plane_index.at<std::int16_t>(std::lround(out.y()), std::lround(out.x())), 1);
}

TEST_F(PopupScene, CeilingTakesPixelsAboveTheWallTop) {
  PopupOptions opt;
  opt.use_ceiling = true;
  opt.ceiling_height = 2.5;
  T = pose_from_roll_pitch_height(0, -10 * kDeg, 1.1, 0);  // looking up a little
  edges = {project_floor_segment(T, {-3, 3, 0}, {3, 3, 0})};
  const PopupModel m = pop_up(kCam, T, edges, cv::Mat(), opt);
  ASSERT_EQ(m.planes.back().label, PlaneLabel::kCeiling);
  const Eigen::Vector2d top = *kCam.project(T.inverse() * Eigen::Vector3d(0, 3, 2.5));
  const int u = std::lround(top.x());
  const int v_above = std::lround(top.y()) - 10, v_below = std::lround(top.y()) + 10;
  ASSERT_GE(v_above, 0);
  EXPECT_EQ(m.labels.at<std::uint8_t>(v_above, u), 3);
  EXPECT_NEAR(m.depth.at<float>(v_above, u), depth_on_world_plane(T, Plane(Eigen::Vector4d(0, 0, 1, -2.5)), u, v_above),
              3e-5);
  EXPECT_EQ(m.labels.at<std::uint8_t>(v_below, u), 2);
}

TEST_F(PopupScene, RePopUpMatchesAFreshPopUpAtTheNewPose) {
  const PopupModel m = pop_up(kCam, T, edges, cv::Mat(), PopupOptions{});
  const SE3 T2 = pose_from_roll_pitch_height(-3 * kDeg, 14 * kDeg, 0.9, 0.3);
  const auto re = re_pop_up(m.planes, kCam, T2, PopupOptions{});
  ASSERT_EQ(re.size(), m.planes.size());
  const auto fresh = pop_up_wall(kCam, T2, m.planes[1].ground_edge, PopupOptions{});
  ASSERT_TRUE(fresh.has_value());
  EXPECT_LT(re[1].plane_cam.error(fresh->plane_cam).norm(), 1e-12);
  EXPECT_LT(re[0].plane_cam.error(ground_plane_cam(T2)).norm(), 1e-12);
  // The 2D edge is kept, so a changed pose changes the wall.
  EXPECT_GT(re[1].plane_cam.error(m.planes[1].plane_cam).norm(), 1e-3);
}

TEST_F(PopupScene, DepthFromPlanesReproducesThePopUpDepth) {
  PopupOptions opt;
  opt.ground_from_mask = false;
  const PopupModel m = pop_up(kCam, T, edges, cv::Mat(), opt);
  const PlaneRender r = depth_from_planes(kCam, T, m.planes, opt.max_depth, opt.near_clip);
  cv::Mat diff;
  cv::absdiff(r.depth, m.depth, diff);
  double mx = 0;
  cv::minMaxLoc(diff, nullptr, &mx);
  EXPECT_EQ(mx, 0.0);  // same planes, same rasteriser
  EXPECT_EQ(cv::countNonZero(r.labels != m.labels), 0);
}

TEST_F(PopupScene, PopUpIntoReusedBuffersEqualsAFreshPopUp) {
  PopupModel reused = pop_up(kCam, T, {}, cv::Mat(480, 640, CV_8U, cv::Scalar(255)), PopupOptions{});
  const float* before = reused.depth.ptr<float>();
  pop_up_into(kCam, T, edges, cv::Mat(), PopupOptions{}, reused);
  const PopupModel fresh = pop_up(kCam, T, edges, cv::Mat(), PopupOptions{});
  EXPECT_EQ(reused.depth.ptr<float>(), before);  // same buffer
  EXPECT_EQ(reused.planes.size(), fresh.planes.size());
  EXPECT_EQ(cv::countNonZero(reused.depth != fresh.depth), 0);
  EXPECT_EQ(cv::countNonZero(reused.labels != fresh.labels), 0);
  EXPECT_EQ(cv::countNonZero(reused.depth_sigma != fresh.depth_sigma), 0);
  EXPECT_EQ(reused.warnings.size(), fresh.warnings.size());
}

TEST_F(PopupScene, GroundSigmaFromPixelNoiseGrowsWithDepthSquared) {
  PopupOptions opt;
  opt.sigma_roll_deg = opt.sigma_pitch_deg = opt.sigma_height = 0;
  opt.sigma_px = 1.0;
  cv::Mat mask(480, 640, CV_8U, cv::Scalar(255));
  const PopupModel m = pop_up(kCam, T, {}, mask, opt);
  // Ground: z = -d / (n.r) so dz/du = z^2 n_u / d: sigma / z^2 is one constant.
  std::vector<double> ratio;
  for (int v = 300; v < 480; v += 30) {
    const float z = m.depth.at<float>(v, 320);
    ASSERT_GT(z, 0);
    ratio.push_back(m.depth_sigma.at<float>(v, 320) / (z * z));
  }
  for (double q : ratio) EXPECT_NEAR(q / ratio.front(), 1.0, 1e-4);  // float maps
  // Closed form: sigma = z^2 / h * sigma_px * |n_y| / fy with roll ~ 0 terms.
  const Eigen::Vector3d n = ground_plane_cam(T).normal();
  const double h = 1.1;
  const double expect = 1.0 / h * std::hypot(n.x() / 500.0, n.y() / 500.0);
  EXPECT_NEAR(ratio.front() / expect, 1.0, 1e-4);
}

TEST_F(PopupScene, GroundSigmaFromHeightNoiseIsLinearInDepth) {
  PopupOptions opt;
  opt.sigma_roll_deg = opt.sigma_pitch_deg = opt.sigma_px = 0;
  opt.sigma_height = 0.05;
  cv::Mat mask(480, 640, CV_8U, cv::Scalar(255));
  const PopupModel m = pop_up(kCam, T, {}, mask, opt);
  for (int v = 300; v < 480; v += 60) {
    const float z = m.depth.at<float>(v, 100);
    // Scaling the height scales every floor point: sigma_z = z sigma_h / h.
    // Numeric Jacobian (central differences) vs closed form: 1e-4 relative.
    EXPECT_NEAR(m.depth_sigma.at<float>(v, 100), z * 0.05 / 1.1, 1e-4 * z);
  }
}

// Ray-cast ground-truth floor mask of a scene: a box [x0,x1] x [y0,y1] x
// [0,hb] standing on the floor in front of a wall y = yw (height 3 m).
cv::Mat box_scene_floor_mask(const SE3& T, double x0, double x1, double y0, double y1, double hb, double yw) {
  cv::Mat mask(kCam.height(), kCam.width(), CV_8U, cv::Scalar(0));
  const Eigen::Vector3d c = T.translation();
  for (int v = 0; v < kCam.height(); ++v)
    for (int u = 0; u < kCam.width(); ++u) {
      const Eigen::Vector3d r = T.rotation() * kCam.ray({double(u), double(v)});
      if (!(r.z() < 0)) continue;
      const double t_floor = -c.z() / r.z();
      double t_hit = 1e30;
      // Box faces: slab intersection of the ray with the axis-aligned box.
      double tmin = 0, tmax = 1e30;
      bool hit = true;
      const double lo[3] = {x0, y0, 0}, hi[3] = {x1, y1, hb};
      for (int k = 0; k < 3 && hit; ++k) {
        if (std::abs(r(k)) < 1e-15) {
          hit = c(k) >= lo[k] && c(k) <= hi[k];
          continue;
        }
        double a = (lo[k] - c(k)) / r(k), b = (hi[k] - c(k)) / r(k);
        if (a > b) std::swap(a, b);
        tmin = std::max(tmin, a);
        tmax = std::min(tmax, b);
        hit = tmin <= tmax;
      }
      if (hit) t_hit = tmin;
      if (r.y() > 0) t_hit = std::min(t_hit, (yw - c.y()) / r.y());
      if (t_floor < t_hit) mask.at<std::uint8_t>(v, u) = 255;
    }
  return mask;
}

TEST(PopupObjects, BoxFaceIsBoundedAndTheWallBehindKeepsItsDepth) {
  // Camera 1.2 m high looking down 15 deg at a 0.5 m box 2 m away, wall at 6 m
  // (floor visible between the box top and the wall: y in [4.29, 6]).
  const SE3 T = pose_from_roll_pitch_height(0, 15 * kDeg, 1.2);
  const double hb = 0.5, yb = 2.0, yb1 = 2.5, yw = 6.0;
  const cv::Mat mask = box_scene_floor_mask(T, -0.6, 0.6, yb, yb1, hb, yw);
  const LineSegments edges{project_floor_segment(T, {-0.6, yb, 0}, {0.6, yb, 0}),
                           project_floor_segment(T, {-3, yw, 0}, {3, yw, 0})};
  const PopupModel m = pop_up(kCam, T, edges, mask, PopupOptions{});
  ASSERT_EQ(m.planes.size(), 3u);
  // planes sorted by the edge's left end: the back wall (x = -3) comes first.
  const int box = m.planes[1].ground_edge.p0.x() > m.planes[2].ground_edge.p0.x() ? 1 : 2;
  const int wall = 3 - box;
  // The floor reappears above the box's top back edge (y = 2.5, z = 0.5): on
  // the front plane y = 2 that ray is at z = 1.2 - 0.7 * 2 / 2.5 = 0.64 m, an
  // upper bound of the face top (it includes the top face); the lowest
  // columns (near the box's sides, seen obliquely) give a little less.
  EXPECT_GT(m.planes[box].top_height, hb - 0.02);
  EXPECT_LT(m.planes[box].top_height, 0.65);
  EXPECT_EQ(m.planes[wall].top_height, 0.0);  // nothing above the wall: full height
  // The box front face at mid height: the box plane.
  const Eigen::Vector2d face = *kCam.project(T.inverse() * Eigen::Vector3d(0, yb, 0.25));
  EXPECT_EQ(m.plane_index.at<std::int16_t>(std::lround(face.y()), std::lround(face.x())), box);
  // The wall 1 m above the floor, right behind the box (hidden by a 3 m box
  // "wall" before): the back wall plane and its depth (float: 1e-5 relative).
  const Eigen::Vector2d back = *kCam.project(T.inverse() * Eigen::Vector3d(0, yw, 1.0));
  const int u = std::lround(back.x()), v = std::lround(back.y());
  EXPECT_EQ(m.plane_index.at<std::int16_t>(v, u), wall);
  EXPECT_NEAR(m.depth.at<float>(v, u), depth_on_world_plane(T, Plane(Eigen::Vector3d(0, 1, 0), -yw), u, v), 4e-5 * 4);
  // Re-pop-up keeps the object's height.
  const auto re = re_pop_up(m.planes, kCam, pose_from_roll_pitch_height(0, 14 * kDeg, 1.25), PopupOptions{});
  EXPECT_EQ(re[box].top_height, m.planes[box].top_height);
  EXPECT_NEAR(re[box].polygon_world[2].z(), m.planes[box].top_height, 1e-12);
  // The option off: the old 3 m wall hides the back wall there.
  PopupOptions off;
  off.bound_walls_by_floor = false;
  const PopupModel m0 = pop_up(kCam, T, edges, mask, off);
  EXPECT_EQ(m0.plane_index.at<std::int16_t>(v, u), box);
}

TEST(PopupObjects, TopEdgeLineOnTheFaceBoundsIt) {
  // Wall at 4 m: no floor is visible beyond the 0.5 m box (the floor test
  // cannot bound it), but the image line of its top front edge can.
  const SE3 T = pose_from_roll_pitch_height(0, 15 * kDeg, 1.2);
  const cv::Mat mask = box_scene_floor_mask(T, -0.6, 0.6, 2.0, 2.5, 0.5, 4.0);
  const LineSegments edges{project_floor_segment(T, {-0.6, 2.0, 0}, {0.6, 2.0, 0})};
  const SE3 Tcw = T.inverse();
  const LineSegment top{*kCam.project(Tcw * Eigen::Vector3d(-0.6, 2.0, 0.5)),
                        *kCam.project(Tcw * Eigen::Vector3d(0.6, 2.0, 0.5))};
  // A line on the face that is not horizontal in 3D (rises 0.3 m over 1.2 m).
  const LineSegment slanted{*kCam.project(Tcw * Eigen::Vector3d(-0.6, 2.0, 0.3)),
                            *kCam.project(Tcw * Eigen::Vector3d(0.6, 2.0, 0.6))};
  EXPECT_EQ(pop_up(kCam, T, edges, mask, PopupOptions{}).planes[1].top_height, 0.0);
  EXPECT_EQ(pop_up(kCam, T, edges, mask, PopupOptions{}, {slanted}).planes[1].top_height, 0.0);
  const PopupModel m = pop_up(kCam, T, edges, mask, PopupOptions{}, {slanted, top});
  // Exact: the line is the image of the face's top edge (round-off only).
  EXPECT_NEAR(m.planes[1].top_height, 0.5, 1e-9);
  const Eigen::Vector2d above = *kCam.project(Tcw * Eigen::Vector3d(0, 2.0, 0.6));
  EXPECT_NE(m.plane_index.at<std::int16_t>(std::lround(above.y()), std::lround(above.x())), 1);
  const Eigen::Vector2d below = *kCam.project(Tcw * Eigen::Vector3d(0, 2.0, 0.4));
  EXPECT_EQ(m.plane_index.at<std::int16_t>(std::lround(below.y()), std::lround(below.x())), 1);
}

TEST(PopupObjects, RoomWallRunningBorderToBorderIsNotCutByALine) {
  // A room wall 2 m ahead whose foot runs out of the image on both sides
  // (x from -3 to 3 m: u from -430 to 1069 px), with a horizontal line along
  // it at 0.3 m (a baseboard's top, a rail): the wall shows no end, so the
  // line is no object's top (corridor sample rgb_0185 was cut so, issue 37).
  const SE3 T = pose_from_roll_pitch_height(0, 15 * kDeg, 1.2);
  const SE3 Tcw = T.inverse();
  const LineSegments edges{project_floor_segment(T, {-3, 2.0, 0}, {3, 2.0, 0})};
  const LineSegment rail{*kCam.project(Tcw * Eigen::Vector3d(-3, 2.0, 0.3)),
                         *kCam.project(Tcw * Eigen::Vector3d(3, 2.0, 0.3))};
  ASSERT_LT(edges[0].u_min(), 0);
  ASSERT_GT(edges[0].u_max(), kCam.width());
  const PopupModel m = pop_up(kCam, T, edges, cv::Mat(), PopupOptions{}, {rail});
  ASSERT_EQ(m.planes.size(), 2u);
  EXPECT_EQ(m.planes[1].top_height, 0.0);
  // The rule is what keeps it: without it the line cuts the wall (exact:
  // the line is the image of a 3D horizontal line on the wall).
  PopupOptions off;
  off.border_walls_need_corner = false;
  EXPECT_NEAR(pop_up(kCam, T, edges, cv::Mat(), off, {rail}).planes[1].top_height, 0.3, 1e-9);
  // A face with an end in the image (from x = -0.6 m: u = 169 px) is cut
  // by the line as before.
  const LineSegments face{project_floor_segment(T, {-0.6, 2.0, 0}, {3, 2.0, 0})};
  EXPECT_NEAR(pop_up(kCam, T, face, cv::Mat(), PopupOptions{}, {rail}).planes[1].top_height, 0.3, 1e-9);
}

TEST(PopupObjects, FloorColouredObjectTopIsNotGround) {
  // The 0.5 m box of TopEdgeLineOnTheFaceBoundsIt, its top (y in [2, 2.5])
  // in the mask as if it were floor (a shiny top reflecting the floor). With
  // the image lines of its front and back top edges the top is not ground;
  // the floor beside the box stays ground.
  const SE3 T = pose_from_roll_pitch_height(0, 15 * kDeg, 1.2);
  const SE3 Tcw = T.inverse();
  const auto px = [&](double x, double y, double z) { return *kCam.project(Tcw * Eigen::Vector3d(x, y, z)); };
  cv::Mat mask = box_scene_floor_mask(T, -0.6, 0.6, 2.0, 2.5, 0.5, 4.0);
  std::vector<cv::Point> top_px;
  for (const auto& q : {px(-0.6, 2.0, 0.5), px(0.6, 2.0, 0.5), px(0.6, 2.5, 0.5), px(-0.6, 2.5, 0.5)})
    top_px.emplace_back(std::lround(q.x()), std::lround(q.y()));
  cv::fillConvexPoly(mask, top_px, cv::Scalar(255));
  const LineSegments edges{project_floor_segment(T, {-0.6, 2.0, 0}, {0.6, 2.0, 0})};
  const LineSegment front{px(-0.6, 2.0, 0.5), px(0.6, 2.0, 0.5)}, back{px(-0.6, 2.5, 0.5), px(0.6, 2.5, 0.5)};
  const Eigen::Vector2d on_top = px(0, 2.25, 0.5), beside = px(1.5, 3.0, 0);
  const auto index_at = [](const PopupModel& m, const Eigen::Vector2d& q) {
    return m.plane_index.at<std::int16_t>(std::lround(q.y()), std::lround(q.x()));
  };
  const PopupModel m = pop_up(kCam, T, edges, mask, PopupOptions{}, {front, back});
  ASSERT_EQ(m.planes.size(), 2u);
  // Cut where the (floor-coloured) top starts in the mask: a mask row is
  // ~4 mm of face height at 2 m.
  ASSERT_NEAR(m.planes[1].top_height, 0.5, 0.01);
  EXPECT_NE(index_at(m, on_top), 0);
  EXPECT_EQ(index_at(m, beside), 0);
  // Without the far edge nothing tells the top from floor seen behind the box.
  EXPECT_EQ(index_at(pop_up(kCam, T, edges, mask, PopupOptions{}, {front}), on_top), 0);
  PopupOptions off;
  off.clear_floor_on_object_tops = false;
  EXPECT_EQ(index_at(pop_up(kCam, T, edges, mask, off, {front, back}), on_top), 0);
}

TEST(PopupObjects, FacesAtAConvexCornerShareTheirTop) {
  // The 0.5 m box seen over its front-right corner (0.6, 2): front face y = 2
  // and side face x = 0.6. Only the front face's top edge is an image line.
  const SE3 T0 = pose_from_roll_pitch_height(0, 20 * kDeg, 1.2, 33.7 * kDeg);
  const SE3 T(T0.rotation(), Eigen::Vector3d(1.8, 0.2, 1.2));
  const SE3 Tcw = T.inverse();
  const auto px = [&](double x, double y, double z) { return *kCam.project(Tcw * Eigen::Vector3d(x, y, z)); };
  const LineSegments edges{project_floor_segment(T, {-0.6, 2.0, 0}, {0.6, 2.0, 0}),
                           project_floor_segment(T, {0.6, 2.0, 0}, {0.6, 2.5, 0})};
  const LineSegment front_top{px(-0.6, 2.0, 0.5), px(0.6, 2.0, 0.5)};
  const PopupModel m = pop_up(kCam, T, edges, cv::Mat(), PopupOptions{}, {front_top});
  ASSERT_EQ(m.planes.size(), 3u);
  ASSERT_TRUE(m.planes[1].good && m.planes[2].good);
  EXPECT_NEAR(m.planes[1].top_height, 0.5, 1e-9);
  EXPECT_NEAR(m.planes[2].top_height, 0.5, 1e-9);
  // One object: one top group (the SLAM ties their top variables), kept by
  // re-pop-up.
  EXPECT_GE(m.planes[1].top_group, 0);
  EXPECT_EQ(m.planes[1].top_group, m.planes[2].top_group);
  EXPECT_EQ(m.planes[0].top_group, -1);  // the ground
  const auto re = re_pop_up(m.planes, kCam, T, PopupOptions{});
  EXPECT_EQ(re[2].top_group, m.planes[2].top_group);
  // A face's own higher top (a line above it) gives way to the lower one.
  const LineSegment side_high{px(0.6, 2.0, 0.8), px(0.6, 2.5, 0.8)};
  const PopupModel h = pop_up(kCam, T, edges, cv::Mat(), PopupOptions{}, {front_top, side_high});
  EXPECT_NEAR(h.planes[2].top_height, 0.5, 1e-9);
  PopupOptions off;
  off.share_tops_at_corners = false;
  EXPECT_EQ(pop_up(kCam, T, edges, cv::Mat(), off, {front_top}).planes[2].top_height, 0.0);
  // A room's concave corner (walls y = 4 and x = 2 seen from inside): a cut
  // of one wall (a line 0.8 m up on it) does not pass to the other.
  const SE3 R0 = pose_from_roll_pitch_height(0, 10 * kDeg, 1.2, -20 * kDeg);
  const SE3 R(R0.rotation(), Eigen::Vector3d(0, 0, 1.2));
  const auto rpx = [&](double x, double y, double z) { return *kCam.project(R.inverse() * Eigen::Vector3d(x, y, z)); };
  const LineSegments room{project_floor_segment(R, {0, 4, 0}, {2, 4, 0}), project_floor_segment(R, {2, 4, 0}, {2, 1.5, 0})};
  const PopupModel c = pop_up(kCam, R, room, cv::Mat(), PopupOptions{}, {LineSegment{rpx(0, 4, 0.8), rpx(2, 4, 0.8)}});
  ASSERT_EQ(c.planes.size(), 3u);
  int cut = 0, full = 0;
  for (int i = 1; i < 3; ++i) (c.planes[i].top_height > 0 ? cut : full) += 1;
  EXPECT_EQ(cut, 1);
  EXPECT_EQ(full, 1);
  // The cut wall is a group of its own; the full wall has no top.
  for (int i = 1; i < 3; ++i) EXPECT_EQ(c.planes[i].top_group >= 0, c.planes[i].top_height > 0);
}

TEST(PopupObjects, TopPlateOverhangingTheFaceGivesTheUpperTop) {
  // A cabinet's front: drawers up to the top plate's lower edge (0.48 m), the
  // plate's front up to its top (0.55 m; TUM cabinet keyframes 15-17: 0.485
  // against the 0.557 m other views measure). Both are covered lines on the
  // face; with top_line_lip_band the face is cut at the plate's top. A line further up (0.75 m: the
  // far edge of the top, floor behind) is beyond the band (the SLAM's 0.08).
  const SE3 T = pose_from_roll_pitch_height(0, 20 * kDeg, 1.1);
  const SE3 Tcw = T.inverse();
  const auto line_at = [&](double z) {
    return LineSegment{*kCam.project(Tcw * Eigen::Vector3d(-0.6, 2.0, z)), *kCam.project(Tcw * Eigen::Vector3d(0.6, 2.0, z))};
  };
  const LineSegments edges{project_floor_segment(T, {-0.6, 2.0, 0}, {0.6, 2.0, 0})};
  const LineSegments lines{line_at(0.48), line_at(0.55), line_at(0.75)};
  PopupOptions band;
  band.top_line_lip_band = 0.08;  // the SLAM's
  const PopupModel m = pop_up(kCam, T, edges, cv::Mat(), band, lines);
  ASSERT_EQ(m.planes.size(), 2u);
  // Exact: the lines are the images of 3D horizontal lines on the face.
  EXPECT_NEAR(m.planes[1].top_height, 0.55, 1e-9);
  // The single-image default cuts at the lowest.
  EXPECT_NEAR(pop_up(kCam, T, edges, cv::Mat(), PopupOptions{}, lines).planes[1].top_height, 0.48, 1e-9);
  // Without the plate's top line the lowest stays.
  EXPECT_NEAR(pop_up(kCam, T, edges, cv::Mat(), band, {line_at(0.48), line_at(0.75)}).planes[1].top_height, 0.48, 1e-9);
  // A short line just above the top (a tray's foot, 0.52 m, a third of the
  // face) is no plate top: covered only with the top's own pieces.
  const LineSegment tray{*kCam.project(Tcw * Eigen::Vector3d(-0.2, 2.0, 0.52)),
                         *kCam.project(Tcw * Eigen::Vector3d(0.2, 2.0, 0.52))};
  EXPECT_NEAR(pop_up(kCam, T, edges, cv::Mat(), band, {line_at(0.5), tray}).planes[1].top_height, 0.5, 1e-9);
}

TEST(PopupObjects, TopLineRunningPastTheFaceIsJudgedOnItsPieceAboveIt) {
  // Camera 0.5 m high, the height of the box top: every top edge at that
  // height images onto the horizon, so one image line runs over the face and
  // past it (faces of equal height, synthetic room). Looking along +x,
  // 10 deg towards +y, at the box front face y = 2 nearly edge-on: the line's
  // left end is beyond the face's vanishing point, where its ray meets the
  // face plane behind the camera. Judged on the whole segment it gave no top.
  const SE3 T0 = pose_from_roll_pitch_height(0, 10 * kDeg, 0.5, -80 * kDeg);
  const SE3 T(T0.rotation(), Eigen::Vector3d(-3, 1.4, 0.5));
  const cv::Mat mask = box_scene_floor_mask(T, -0.6, 0.6, 2.0, 2.5, 0.5, 8.0);
  const LineSegments edges{project_floor_segment(T, {-0.6, 2.0, 0}, {0.6, 2.0, 0})};
  const double v_horizon = kCam.cy() - kCam.fy() * std::tan(10 * kDeg);
  const LineSegment horizon{{5, v_horizon}, {634, v_horizon}};
  EXPECT_EQ(pop_up(kCam, T, edges, mask, PopupOptions{}).planes.at(1).top_height, 0.0);
  const PopupModel m = pop_up(kCam, T, edges, mask, PopupOptions{}, {horizon});
  ASSERT_EQ(m.planes.size(), 2u);
  // Exact: the horizon's piece above the face is the image of its top edge.
  EXPECT_NEAR(m.planes[1].top_height, 0.5, 1e-9);
}

TEST(PopupObjects, EdgeWithoutFloorBelowIsNotAWallFoot) {
  // The box's top back edge borders the floor seen behind the box (floor
  // above it in the image, the box top below): an edge selector may return
  // it, but it is not where a wall meets the floor.
  const SE3 T = pose_from_roll_pitch_height(0, 15 * kDeg, 1.2);
  const cv::Mat mask = box_scene_floor_mask(T, -0.6, 0.6, 2.0, 2.5, 0.5, 6.0);
  const SE3 Tcw = T.inverse();
  const LineSegment back_top{*kCam.project(Tcw * Eigen::Vector3d(-0.6, 2.5, 0.5)),
                             *kCam.project(Tcw * Eigen::Vector3d(0.6, 2.5, 0.5))};
  const LineSegments edges{project_floor_segment(T, {-0.6, 2.0, 0}, {0.6, 2.0, 0}), back_top};
  const PopupModel m = pop_up(kCam, T, edges, mask, PopupOptions{});
  ASSERT_EQ(m.planes.size(), 2u);  // ground + the box face
  EXPECT_LT((m.planes[1].ground_edge.p0 - edges[0].left_to_right().p0).norm(), 1e-12);
  bool warned = false;
  for (const auto& w : m.warnings) warned |= w.find("no floor below") != std::string::npos;
  EXPECT_TRUE(warned);
  PopupOptions off;
  off.require_floor_below = false;
  EXPECT_EQ(pop_up(kCam, T, edges, mask, off).planes.size(), 3u);
}

// Ray-cast ceiling mask: the ceiling z = hc seen before the wall y = yw.
cv::Mat ceiling_scene_mask(const SE3& T, double hc, double yw) {
  cv::Mat mask(kCam.height(), kCam.width(), CV_8U, cv::Scalar(0));
  const Eigen::Vector3d c = T.translation();
  for (int v = 0; v < kCam.height(); ++v)
    for (int u = 0; u < kCam.width(); ++u) {
      const Eigen::Vector3d r = T.rotation() * kCam.ray({double(u), double(v)});
      if (!(r.z() > 0)) continue;
      const double t_ceiling = (hc - c.z()) / r.z();
      const double t_wall = r.y() > 0 ? (yw - c.y()) / r.y() : 1e30;
      if (t_ceiling < t_wall) mask.at<std::uint8_t>(v, u) = 255;
    }
  return mask;
}

// A wall at y = 4 under a 2.4 m ceiling, seen by a camera 1.5 m high looking
// down 10 deg; a 0.8 m desk at y in [3, 3.5] across the view hides the
// wall's floor contact, so only its ceiling contact can pop it up.
struct CeilingScene : ::testing::Test {
  const SE3 T = pose_from_roll_pitch_height(0, 10 * kDeg, 1.5);
  const double hc = 2.4, yw = 4.0;
  const SE3 Tcw = T.inverse();
  LineSegment ceiling_edge() const {
    return {*kCam.project(Tcw * Eigen::Vector3d(-1.5, yw, hc)), *kCam.project(Tcw * Eigen::Vector3d(1.5, yw, hc))};
  }
  Eigen::Vector2i pixel(const Eigen::Vector3d& p) const {
    const Eigen::Vector2d q = *kCam.project(Tcw * p);
    return {static_cast<int>(std::lround(q.x())), static_cast<int>(std::lround(q.y()))};
  }
  int wall_index(const PopupModel& m) const {
    for (std::size_t i = 0; i < m.planes.size(); ++i)
      if (m.planes[i].label == PlaneLabel::kWall && m.planes[i].edge_height > 0) return static_cast<int>(i);
    return -1;
  }
};

TEST_F(CeilingScene, WallPoppedFromItsCeilingEdgeEndsAtTheCamerasHeight) {
  const cv::Mat floor = box_scene_floor_mask(T, -3, 3, 3.0, 3.5, 0.8, yw);
  CeilingEvidence ce{ceiling_scene_mask(T, hc, yw), {ceiling_edge()}, hc, {}};
  const PopupModel m = pop_up(kCam, T, {}, floor, PopupOptions{}, {}, nullptr, &ce);
  const int w = wall_index(m);
  ASSERT_GE(w, 0);
  const PoppedPlane& p = m.planes[static_cast<std::size_t>(w)];
  // Exact geometry: the edge is the image of the wall's ceiling line.
  EXPECT_NEAR(std::abs(p.plane_world.normal().y()), 1.0, 1e-12);
  EXPECT_NEAR(p.plane_world.signed_distance(Eigen::Vector3d(0, yw, 1)), 0.0, 1e-9);
  EXPECT_LT(p.plane_world.signed_distance(T.translation()), 0.0);  // the normal points away, as a floor wall's
  // The desk hides its foot: it ends at the camera's height (1.5 m).
  EXPECT_NEAR(p.bottom_height, 1.5, 1e-12);
  const Eigen::Vector2i hi = pixel({0, yw, 2.0}), lo = pixel({0, yw, 1.2});
  EXPECT_EQ(m.plane_index.at<std::int16_t>(hi.y(), hi.x()), w);
  EXPECT_NEAR(m.depth.at<float>(hi.y(), hi.x()), depth_on_world_plane(T, Plane(Eigen::Vector3d(0, 1, 0), -yw), hi.x(), hi.y()),
              1e-5 * 5);  // float depth
  EXPECT_NE(m.plane_index.at<std::int16_t>(lo.y(), lo.x()), w);
  // The ceiling mask's pixels are the ceiling plane.
  const Eigen::Vector2i cp = pixel({0.3, 3.8, hc});  // 23 deg above the optical axis: row 24
  EXPECT_EQ(m.labels.at<std::uint8_t>(cp.y(), cp.x()), static_cast<std::uint8_t>(PlaneLabel::kCeiling));
  EXPECT_NEAR(m.depth.at<float>(cp.y(), cp.x()),
              depth_on_world_plane(T, Plane(Eigen::Vector3d(0, 0, 1), -hc), cp.x(), cp.y()), 1e-5 * 5);
  // Allowed 0.5 m below the camera, it reaches the pixel at 1.2 m.
  PopupOptions lower;
  lower.ceiling_wall_bottom = 0.5;
  const PopupModel m2 = pop_up(kCam, T, {}, floor, lower, {}, nullptr, &ce);
  EXPECT_EQ(m2.plane_index.at<std::int16_t>(lo.y(), lo.x()), wall_index(m2));
  // Re-pop-up at another pose: the edge back-projected onto the ceiling
  // again (not the floor), the bottom kept.
  const SE3 T2 = pose_from_roll_pitch_height(0, 9 * kDeg, 1.5);
  const auto re = re_pop_up(m.planes, kCam, T2, PopupOptions{});
  const PoppedPlane& r = re[static_cast<std::size_t>(w)];
  EXPECT_EQ(r.edge_height, hc);
  EXPECT_NEAR(r.polygon_world[0].z(), 1.5, 1e-12);
  const auto fresh = pop_up_wall(kCam, T2, p.ground_edge, PopupOptions{}, hc);
  ASSERT_TRUE(fresh.has_value());
  EXPECT_NEAR((r.plane_world.coeffs() - fresh->plane_world.coeffs()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(r.polygon_world[2].z(), hc, 1e-12);
}

// The ceiling scene ray-cast to a colour image: floor grey 90, the desk
// brown, the wall off-white and darker towards the floor (0.12 grey levels
// per row, as ceiling lights shade it: 25 levels over the wall's lower
// part, more than grow_colour_tol), the ceiling grey 210.
const cv::Vec3b kDeskFront(40, 70, 120), kDeskTop(50, 80, 130);
cv::Mat ceiling_scene_image(const SE3& T, double hc, double yw) {
  cv::Mat img(kCam.height(), kCam.width(), CV_8UC3);
  const Eigen::Vector3d c = T.translation();
  for (int v = 0; v < kCam.height(); ++v)
    for (int u = 0; u < kCam.width(); ++u) {
      const Eigen::Vector3d r = T.rotation() * kCam.ray({double(u), double(v)});
      double best = 1e30;
      cv::Vec3b colour(0, 0, 0);
      const auto hit = [&](double t, const cv::Vec3b& col, const std::function<bool(const Eigen::Vector3d&)>& inside) {
        if (t > 0 && t < best && inside(c + t * r)) best = t, colour = col;
      };
      const cv::Vec3b wall(cv::saturate_cast<uchar>(200 - 0.12 * v), cv::saturate_cast<uchar>(205 - 0.12 * v),
                           cv::saturate_cast<uchar>(210 - 0.12 * v));
      const auto on_desk = [](const Eigen::Vector3d& p) { return std::abs(p.x()) <= 3; };
      if (r.y() != 0) {
        hit((yw - c.y()) / r.y(), wall, [&](const Eigen::Vector3d& p) { return p.z() >= 0 && p.z() <= hc; });
        hit((3.0 - c.y()) / r.y(), kDeskFront, [&](const Eigen::Vector3d& p) { return on_desk(p) && p.z() >= 0 && p.z() <= 0.8; });
      }
      if (r.z() != 0) {
        hit((0.8 - c.z()) / r.z(), kDeskTop, [&](const Eigen::Vector3d& p) { return on_desk(p) && p.y() >= 3 && p.y() <= 3.5; });
        hit((hc - c.z()) / r.z(), {210, 210, 210}, [&](const Eigen::Vector3d& p) { return p.y() <= yw; });
        hit(-c.z() / r.z(), {90, 90, 90}, [&](const Eigen::Vector3d& p) { return p.y() <= yw; });
      }
      img.at<cv::Vec3b>(v, u) = colour;
    }
  return img;
}

TEST_F(CeilingScene, HiddenFootWallGrowsDownToTheDeskInTheImage) {
  const cv::Mat floor = box_scene_floor_mask(T, -3, 3, 3.0, 3.5, 0.8, yw);
  const cv::Mat image = ceiling_scene_image(T, hc, yw);
  CeilingEvidence ce{ceiling_scene_mask(T, hc, yw), {ceiling_edge()}, hc, image};
  const PopupModel m = pop_up(kCam, T, {}, floor, PopupOptions{}, {}, nullptr, &ce);
  const int w = wall_index(m);
  ASSERT_GE(w, 0);
  EXPECT_NEAR(m.planes[static_cast<std::size_t>(w)].bottom_height, 1.5, 1e-12);  // the polygon still ends there
  // Below the camera's height the wall is seen above the desk down to where
  // the desk top's far edge (y = 3.5, z = 0.8) hides it: z = 1.5 - 0.7 * 4 /
  // 3.5 = 0.7 m. Those pixels are the wall, at its exact depth.
  const Plane wall_w(Eigen::Vector3d(0, 1, 0), -yw);
  for (const double z : {1.2, 0.9, 0.75}) {
    const Eigen::Vector2i q = pixel({0.5, yw, z});
    EXPECT_EQ(m.plane_index.at<std::int16_t>(q.y(), q.x()), w) << "z " << z;
    EXPECT_NEAR(m.depth.at<float>(q.y(), q.x()), depth_on_world_plane(T, wall_w, q.x(), q.y()), 1e-5 * 5);
  }
  // It ends at the desk's outline: within the 2 rows the blurred edge
  // reaches above it, and never on the desk.
  const Eigen::Vector2i edge = pixel({0.5, 3.5, 0.8});
  int lowest = -1;
  for (int v = 0; v < kCam.height(); ++v)
    if (m.plane_index.at<std::int16_t>(v, edge.x()) == w) lowest = v;
  EXPECT_GE(lowest, edge.y() - 3);
  EXPECT_LT(lowest, edge.y());
  int on_desk = 0;
  for (int v = 0; v < kCam.height(); ++v)
    for (int u = 0; u < kCam.width(); ++u) {
      const cv::Vec3b c = image.at<cv::Vec3b>(v, u);
      on_desk += (c == kDeskFront || c == kDeskTop) && m.plane_index.at<std::int16_t>(v, u) == w;
    }
  EXPECT_EQ(on_desk, 0);
  // Off, or without the image: the wall ends at the camera's height.
  PopupOptions off;
  off.grow_ceiling_walls = false;
  const PopupModel m_off = pop_up(kCam, T, {}, floor, off, {}, nullptr, &ce);
  const Eigen::Vector2i lo = pixel({0.5, yw, 1.2});
  EXPECT_NE(m_off.plane_index.at<std::int16_t>(lo.y(), lo.x()), wall_index(m_off));
  // An image of another size or type is not used, with a warning.
  CeilingEvidence grey = ce;
  cv::cvtColor(image, grey.image, cv::COLOR_BGR2GRAY);
  const PopupModel m_grey = pop_up(kCam, T, {}, floor, PopupOptions{}, {}, nullptr, &grey);
  EXPECT_NE(m_grey.plane_index.at<std::int16_t>(lo.y(), lo.x()), wall_index(m_grey));
  bool warned = false;
  for (const auto& w : m_grey.warnings) warned |= w.find("do not grow") != std::string::npos;
  EXPECT_TRUE(warned);
  // Bad values are refused.
  PopupOptions bad;
  bad.grow_colour_tol = -1;
  EXPECT_THROW(pop_up(kCam, T, {}, floor, bad, {}, nullptr, &ce), Error);
  bad = PopupOptions{};
  bad.grow_ref_px = 0;
  EXPECT_THROW(pop_up(kCam, T, {}, floor, bad, {}, nullptr, &ce), Error);
  bad = PopupOptions{};
  bad.grow_follow = 1.5;
  EXPECT_THROW(pop_up(kCam, T, {}, floor, bad, {}, nullptr, &ce), Error);
}

TEST_F(CeilingScene, CeilingEdgeMovesOntoTheMasksBoundary) {
  // A line 2 px below the ceiling-wall junction (a shadow band's lower
  // edge): popped as it is, the wall stands too far; moved onto the
  // ceiling mask's boundary it is within a pixel's worth of the truth.
  const cv::Mat floor = box_scene_floor_mask(T, -3, 3, 3.0, 3.5, 0.8, yw);
  LineSegment low = ceiling_edge();
  low.p0.y() += 2;
  low.p1.y() += 2;
  CeilingEvidence ce{ceiling_scene_mask(T, hc, yw), {low}, hc, {}};
  const auto wall_offset = [&](const PopupOptions& o) {
    const PopupModel m = pop_up(kCam, T, {}, floor, o, {}, nullptr, &ce);
    const int w = wall_index(m);
    EXPECT_GE(w, 0);
    return w < 0 ? 1e9 : m.planes[static_cast<std::size_t>(w)].plane_world.signed_distance(Eigen::Vector3d(0, yw, 1));
  };
  PopupOptions off;
  off.refine_ceiling_edges_to_mask = false;
  // A pixel at the junction (4 m away, 0.9 m above the camera) moves the
  // wall by about 4^2 / 0.9 / 480 = 3.7 cm: 2 px are more than 1.5 px's
  // 5.5 cm (measured 6.5), and the mask places its boundary between two
  // rows, within half a pixel's 1.85 cm (measured 0.15).
  const double raw = std::abs(wall_offset(off)), refined = std::abs(wall_offset(PopupOptions{}));
  EXPECT_GT(raw, 0.055);
  EXPECT_LT(refined, 0.0185);
}

TEST_F(CeilingScene, FloorContactSeenOrPoppedDecidesTheWallsExtent) {
  // No desk (the box is out of view): the mask shows floor up to the wall.
  const cv::Mat floor = box_scene_floor_mask(T, 20, 21, 20, 21, 0.8, yw);
  CeilingEvidence ce{ceiling_scene_mask(T, hc, yw), {ceiling_edge()}, hc, {}};
  const PopupModel m = pop_up(kCam, T, {}, floor, PopupOptions{}, {}, nullptr, &ce);
  const int w = wall_index(m);
  ASSERT_GE(w, 0);
  EXPECT_EQ(m.planes[static_cast<std::size_t>(w)].bottom_height, 0.0);  // seen down to the floor
  // With the floor edge the wall is popped from the floor, ends at the
  // ceiling, and the ceiling edge adds no second copy of it.
  const LineSegments floor_edge{project_floor_segment(T, {-1.5, yw, 0}, {1.5, yw, 0})};
  const PopupModel both = pop_up(kCam, T, floor_edge, floor, PopupOptions{}, {}, nullptr, &ce);
  EXPECT_EQ(wall_index(both), -1);
  int walls = 0;
  for (const auto& p : both.planes) walls += p.label == PlaneLabel::kWall;
  ASSERT_EQ(walls, 1);
  EXPECT_NEAR(both.planes[1].polygon_world[2].z(), hc, 1e-12);
  // Height unknown: the floor wall and the ceiling edge above it give it.
  const auto h = estimate_ceiling_height(kCam, T, both.planes, ce.edges);
  ASSERT_TRUE(h.has_value());
  EXPECT_NEAR(*h, hc, 1e-9);
  CeilingEvidence unknown = ce;
  unknown.height = 0;
  const PopupModel est = pop_up(kCam, T, floor_edge, floor, PopupOptions{}, {}, nullptr, &unknown);
  ASSERT_EQ(est.planes.back().label, PlaneLabel::kCeiling);
  EXPECT_NEAR(-est.planes.back().plane_world.offset(), hc, 1e-9);
  // Without a wall to measure it on, there is no ceiling (and a warning).
  const PopupModel none = pop_up(kCam, T, {}, floor, PopupOptions{}, {}, nullptr, &unknown);
  for (const auto& p : none.planes) EXPECT_NE(p.label, PlaneLabel::kCeiling);
  EXPECT_EQ(wall_index(none), -1);
  EXPECT_FALSE(none.warnings.empty());
  // A ceiling below the camera is refused, never used.
  CeilingEvidence low = ce;
  low.height = 1.0;
  const PopupModel bad = pop_up(kCam, T, {}, floor, PopupOptions{}, {}, nullptr, &low);
  EXPECT_EQ(wall_index(bad), -1);
  EXPECT_TRUE(all_finite(bad.depth));
  CeilingEvidence nan_height = ce;
  nan_height.height = std::nan("");
  const PopupModel nan_model = pop_up(kCam, T, {}, floor, PopupOptions{}, {}, nullptr, &nan_height);
  EXPECT_EQ(wall_index(nan_model), -1);
  EXPECT_TRUE(all_finite(nan_model.depth));
  // A ceiling mask of another size is ignored (with a warning); the edges
  // still give the wall.
  CeilingEvidence small = ce;
  small.mask = cv::Mat(10, 10, CV_8U, cv::Scalar(255));
  const PopupModel sm = pop_up(kCam, T, {}, floor, PopupOptions{}, {}, nullptr, &small);
  EXPECT_GE(wall_index(sm), 0);
  bool warned = false;
  for (const auto& w : sm.warnings) warned |= w.find("ceiling mask") != std::string::npos;
  EXPECT_TRUE(warned);
  // Without its mask the ceiling is the fan from the camera to the walls'
  // tops (as the floor without a mask): exact where it is drawn.
  const Eigen::Vector2i cp = pixel({0.3, 3.8, hc});
  EXPECT_EQ(sm.labels.at<std::uint8_t>(cp.y(), cp.x()), static_cast<std::uint8_t>(PlaneLabel::kCeiling));
  EXPECT_NEAR(sm.depth.at<float>(cp.y(), cp.x()),
              depth_on_world_plane(T, Plane(Eigen::Vector3d(0, 0, 1), -hc), cp.x(), cp.y()), 1e-5 * 5);
}

TEST(PopupBadInput, DegenerateInputsGiveEmptyOrGroundOnlyModels) {
  const SE3 T = pose_from_roll_pitch_height(0, 10 * kDeg, 1.0);
  const LineSegments edges{project_floor_segment(T, {-1, 3, 0}, {1, 3, 0})};
  // No edges, no mask: ground plane only, nothing labelled.
  {
    const PopupModel m = pop_up(kCam, T, {}, cv::Mat(), PopupOptions{});
    EXPECT_EQ(m.planes.size(), 1u);
    EXPECT_TRUE(m.has_ground());
    EXPECT_FALSE(m.warnings.empty());
    EXPECT_EQ(cv::countNonZero(m.labels), 0);
  }
  // All-zero mask with edges: the wall and the floor fan.
  {
    const PopupModel m = pop_up(kCam, T, edges, cv::Mat::zeros(480, 640, CV_8U), PopupOptions{});
    EXPECT_EQ(m.planes.size(), 2u);
    EXPECT_GT(cv::countNonZero(m.labels), 0);
  }
  // Mask of another size: ignored with a warning.
  {
    const PopupModel m = pop_up(kCam, T, edges, cv::Mat(100, 100, CV_8U, cv::Scalar(255)), PopupOptions{});
    ASSERT_FALSE(m.warnings.empty());
    EXPECT_NE(m.warnings[0].find("does not match"), std::string::npos);
    EXPECT_EQ(m.planes.size(), 2u);
  }
  // Looking at the sky: no floor in view, empty model, finite maps.
  {
    const SE3 up = pose_from_roll_pitch_height(0, -80 * kDeg, 1.0);
    const PopupModel m = pop_up(kCam, up, edges, cv::Mat(480, 640, CV_8U, cv::Scalar(255)), PopupOptions{});
    EXPECT_TRUE(m.planes.empty());
    EXPECT_FALSE(m.warnings.empty());
    EXPECT_EQ(cv::countNonZero(m.depth), 0);
    EXPECT_TRUE(all_finite(m.depth_sigma));
  }
  // All walls behind the camera: their edges (seen by a camera turned
  // around) lie above the horizon here, so ground only.
  {
    const SE3 back = pose_from_roll_pitch_height(0, 10 * kDeg, 1.0, M_PI);
    const PopupModel m = pop_up(kCam, back, {LineSegment{{100, 50}, {500, 60}}}, cv::Mat(), PopupOptions{});
    EXPECT_EQ(m.planes.size(), 1u);
    EXPECT_FALSE(m.warnings.empty());
  }
  // Camera below the floor, NaN pose: empty.
  {
    EXPECT_TRUE(pop_up(kCam, pose_from_roll_pitch_height(0, 0.1, -1.0), edges, cv::Mat(), PopupOptions{}).planes.empty());
    SE3 nan_pose = T;
    nan_pose.translation().x() = std::nan("");
    const PopupModel m = pop_up(kCam, nan_pose, edges, cv::Mat(), PopupOptions{});
    EXPECT_TRUE(m.planes.empty());
    EXPECT_TRUE(all_finite(m.depth));
  }
  // Non-standard camera: a broken contract, not image content.
  EXPECT_THROW(pop_up(kCam.flip_y_convention(), T, edges, cv::Mat(), PopupOptions{}), Error);
  // Out-of-range options of the object and small-wall rules.
  for (const auto& bad : std::vector<std::function<void(PopupOptions&)>>{
           [](PopupOptions& o) { o.min_wall_image_fraction = -0.1; },
           [](PopupOptions& o) { o.min_wall_image_fraction = 1.0; },
           [](PopupOptions& o) { o.object_top_parallel_deg = 0; },
           [](PopupOptions& o) { o.object_top_min_overlap = 1.5; },
           [](PopupOptions& o) { o.object_top_max_depth = 0; },
           [](PopupOptions& o) { o.corner_min_angle_deg = 90; },
           [](PopupOptions& o) { o.corner_max_gap = std::nan(""); },
           [](PopupOptions& o) { o.contact_drop_px = -1; },
           [](PopupOptions& o) { o.contact_drop_angle_deg = 0; },
           [](PopupOptions& o) { o.contact_drop_angle_deg = 90; }}) {
    PopupOptions o;
    bad(o);
    EXPECT_THROW(o.check(), Error);
  }
}

}  // namespace
}  // namespace popslam
