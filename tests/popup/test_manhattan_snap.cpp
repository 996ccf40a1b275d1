// Wall normals snapped to the vanishing-point Manhattan frame: on synthetic
// Manhattan rooms with a perturbed ground edge, the snapped normal error
// falls from the edge's error to the VP's.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>

#include "popslam/popup/popup.h"
#include "popslam/popup/synthetic_manhattan.h"
#include "popslam/popup/vanishing_points.h"

namespace popslam {
namespace {

const Camera kCam(500, 500, 319.5, 239.5, 640, 480);
constexpr double kDeg = M_PI / 180.0;

double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), std::abs(a.dot(b)));  // sign-invariant
}

struct VisibleWall {
  Plane truth;      // world plane of the room wall the camera faces
  LineSegment edge; // its exact floor edge in the image
};

// The room wall the optical axis points at (the synthetic room is
// [-s, s]^2) and the image of a 1.6 m piece of its floor line around the
// axis; nullopt when that piece is not fully in the image.
std::optional<VisibleWall> faced_wall(const SyntheticManhattanFrame& f, const SyntheticManhattanOptions& so) {
  const SE3& T = f.T_world_cam;
  const Eigen::Vector3d c = T.translation(), z = T.rotation() * Eigen::Vector3d::UnitZ();
  const int axis = std::abs(z.x()) > std::abs(z.y()) ? 0 : 1;
  const double sign = z(axis) > 0 ? 1 : -1;
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  n(axis) = sign;
  const double lambda = (sign * so.room_half_size - c(axis)) / z(axis);
  Eigen::Vector3d mid = c + lambda * z;
  mid.z() = 0;
  Eigen::Vector3d along = Eigen::Vector3d::UnitZ().cross(n);
  const SE3 Tcw = T.inverse();
  const auto a = kCam.project(Tcw * (mid - 0.8 * along)), b = kCam.project(Tcw * (mid + 0.8 * along));
  if (!a || !b || !kCam.in_image(*a) || !kCam.in_image(*b)) return std::nullopt;
  return VisibleWall{Plane(n, -so.room_half_size), LineSegment{*a, *b}};
}

TEST(ManhattanSnap, PerturbedEdgeNormalFallsToTheVanishingPointError) {
  SyntheticManhattanOptions so;  // 0.5 px line noise, 10 % outliers
  int tested = 0;
  for (std::uint32_t seed = 1; seed <= 40 && tested < 10; ++seed) {
    so.seed = seed;
    const auto f = make_synthetic_manhattan_frame(kCam, so);
    const auto wall = faced_wall(f, so);
    if (!wall) continue;
    const auto vp = estimate_manhattan_rotation(kCam, f.segments);
    ASSERT_TRUE(vp.ok) << vp.message;
    // Endpoints moved 3 px in opposite vertical directions: the edge turns
    // (degrees of normal error), its midpoint stays.
    LineSegment e = wall->edge.left_to_right();
    e.p0.y() += 3;
    e.p1.y() -= 3;
    const PopupOptions opt;
    const auto w = pop_up_wall(kCam, f.T_world_cam, e, opt);
    ASSERT_TRUE(w.has_value());
    const double edge_err = angle_between(w->plane_world.normal(), wall->truth.normal());
    ASSERT_GT(edge_err, 1.0 * kDeg) << "seed " << seed << ": the perturbation must matter";
    ASSERT_LT(edge_err, opt.manhattan_snap_deg * kDeg) << "seed " << seed;
    PoppedPlane s = *w;
    const std::vector<Eigen::Vector3d> dirs = {vp.R_world_cam.row(0).transpose(), vp.R_world_cam.row(1).transpose()};
    ASSERT_TRUE(snap_wall_to_manhattan(kCam, f.T_world_cam, dirs, opt.manhattan_snap_deg, opt, s));
    EXPECT_FALSE(s.manhattan_dir_cam.isZero());
    const double snap_err = angle_between(s.plane_world.normal(), wall->truth.normal());
    // The snapped normal is a VP axis seen with the exact pose: its error is
    // at most the VP frame's rotation error (up to round-off), far below the
    // edge's.
    const double vp_err = manhattan_rotation_error(vp.R_world_cam, f.T_world_cam.rotation());
    EXPECT_LE(snap_err, vp_err + 1e-9) << "seed " << seed;
    EXPECT_LT(snap_err, 0.5 * edge_err) << "seed " << seed;
    // Still vertical and through the edge's floor midpoint: the offset error
    // is that of the perturbed midpoint plus the normal error times the
    // midpoint's distance from the true wall's foot (~ cm at 4 m range).
    EXPECT_NEAR(s.plane_world.normal().z(), 0.0, 1e-12);
    const Eigen::Vector3d mid = 0.5 * (w->polygon_world[0] + w->polygon_world[1]);
    EXPECT_NEAR(s.plane_world.signed_distance(mid), 0.0, 1e-9);
    EXPECT_LT(std::abs(wall->truth.signed_distance(mid)), 0.05) << "seed " << seed;
    // The polygon's foot lies on the snapped plane.
    EXPECT_NEAR(s.plane_world.signed_distance(s.polygon_world[0]), 0.0, 1e-9);
    EXPECT_NEAR(s.plane_world.signed_distance(s.polygon_world[1]), 0.0, 1e-9);
    ++tested;
  }
  EXPECT_GE(tested, 5) << "too few seeds with a visible wall edge";
}

TEST(ManhattanSnap, WallOutsideTheGateKeepsItsEdgeNormal) {
  const SE3 T = pose_from_roll_pitch_height(0, 10 * kDeg, 1.2);
  // Manhattan axes = world x and y (camera frame directions), wall at 30 deg.
  const std::vector<Eigen::Vector3d> dirs = {T.rotation().transpose() * Eigen::Vector3d::UnitX(),
                                             T.rotation().transpose() * Eigen::Vector3d::UnitY()};
  const Eigen::Vector3d a(-1, 4, 0), b = a + 2.0 * Eigen::Vector3d(std::cos(30 * kDeg), std::sin(30 * kDeg), 0);
  const SE3 Tcw = T.inverse();
  const LineSegment e{*kCam.project(Tcw * a), *kCam.project(Tcw * b)};
  const PopupOptions opt;
  auto w = pop_up_wall(kCam, T, e, opt);
  ASSERT_TRUE(w.has_value());
  const PoppedPlane before = *w;
  EXPECT_FALSE(snap_wall_to_manhattan(kCam, T, dirs, opt.manhattan_snap_deg, opt, *w));
  EXPECT_TRUE(w->manhattan_dir_cam.isZero());
  EXPECT_EQ(w->plane_world.coeffs(), before.plane_world.coeffs());
  // With a 35 deg gate it snaps to the nearer axis (world y, 30 deg away).
  ASSERT_TRUE(snap_wall_to_manhattan(kCam, T, dirs, 35.0, opt, *w));
  EXPECT_NEAR(angle_between(w->plane_world.normal(), Eigen::Vector3d::UnitY()), 0.0, 1e-12);
}

TEST(ManhattanSnap, PopUpWithImageLinesSnapsAndRePopUpKeepsIt) {
  SyntheticManhattanOptions so;
  for (std::uint32_t seed = 1; seed <= 40; ++seed) {
    so.seed = seed;
    const auto f = make_synthetic_manhattan_frame(kCam, so);
    const auto wall = faced_wall(f, so);
    if (!wall) continue;
    LineSegment e = wall->edge.left_to_right();
    e.p0.y() += 3;
    e.p1.y() -= 3;
    const PopupModel m = pop_up(kCam, f.T_world_cam, {e}, cv::Mat(), PopupOptions{}, f.segments);
    ASSERT_EQ(m.planes.size(), 2u);
    const PoppedPlane& w = m.planes[1];
    EXPECT_FALSE(w.manhattan_dir_cam.isZero());
    const double err = angle_between(w.plane_world.normal(), wall->truth.normal());
    EXPECT_LT(err, 0.5 * kDeg);  // VP error on 0.5 px lines is ~0.1 deg (test_vanishing_points)
    // Off: the edge normal (degrees off).
    PopupOptions off;
    off.snap_walls_to_manhattan = false;
    const PopupModel m0 = pop_up(kCam, f.T_world_cam, {e}, cv::Mat(), off, f.segments);
    EXPECT_TRUE(m0.planes[1].manhattan_dir_cam.isZero());
    EXPECT_GT(angle_between(m0.planes[1].plane_world.normal(), wall->truth.normal()), 1.0 * kDeg);
    // Re-pop-up at the same pose reproduces the snapped wall.
    const auto re = re_pop_up(m.planes, kCam, f.T_world_cam, PopupOptions{});
    EXPECT_LT(re[1].plane_world.error(w.plane_world).norm(), 1e-9);
    EXPECT_FALSE(re[1].manhattan_dir_cam.isZero());
    return;
  }
  FAIL() << "no seed with a visible wall edge";
}

}  // namespace
}  // namespace popslam
