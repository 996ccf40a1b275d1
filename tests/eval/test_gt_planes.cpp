// Ground-truth planes from GT depth: the RANSAC plane fit
// (geometry/plane_ransac.h), the floor of a sequence (io/floor_alignment.h)
// and the per-pixel GT masks and labels built on them (eval/gt_planes.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <random>
#include <sstream>

#include "popslam/core/yaml_config.h"
#include "popslam/eval/gt_planes.h"
#include "popslam/geometry/plane_ransac.h"
#include "popslam/io/calibration.h"
#include "popslam/io/floor_alignment.h"
#include "popslam/io/image_io.h"
#include "popslam/io/sequence.h"
#include "../io/test_util.h"

using namespace popslam;
using popslam::test::LogCapture;
using popslam::test::shared_data;

namespace {

void print_floor(const char* name, const FloorAlignment& fa) {
  const Eigen::Vector3d n = fa.floor_world.normal();
  const auto [lo, hi] = std::minmax_element(fa.camera_heights.begin(), fa.camera_heights.end());
  std::printf("%s floor: normal (%.4f %.4f %.4f) offset %.4f m, axis %c%c off by %.3f deg, support %d, rms %.4f m, "
              "camera heights %.3f-%.3f m\n",
              name, n.x(), n.y(), n.z(), fa.floor_world.offset(), fa.up_sign > 0 ? '+' : '-', "xyz"[fa.up_axis],
              fa.axis_angle_deg, fa.support, fa.rms, *lo, *hi);
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::min(1.0, std::abs(a.normalized().dot(b.normalized())))) * 180.0 / M_PI;
}

// Depth of a world plane seen by cam at T_world_cam (ray/plane intersection).
cv::Mat render_plane_depth(const Camera& cam, const SE3& T_world_cam, const Plane& plane_world) {
  const Plane pc = plane_world.transformed_to(T_world_cam);
  cv::Mat d = cv::Mat::zeros(cam.height(), cam.width(), CV_32F);
  for (int v = 0; v < cam.height(); ++v)
    for (int u = 0; u < cam.width(); ++u) {
      const Eigen::Vector3d r = cam.ray(Eigen::Vector2d(u, v));
      const double den = pc.normal().dot(r);
      if (std::abs(den) < 1e-9) continue;
      const double z = -pc.offset() / den;  // n.(z r) + d = 0
      if (z > 0 && z < 10) d.at<float>(v, u) = static_cast<float>(z);
    }
  return d;
}

}  // namespace

TEST(GtPlanes, RansacRecoversTwoPlanesDeterministically) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, 0.005);
  std::uniform_real_distribution<double> U(-2, 2);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 3000; ++i) pts.emplace_back(U(rng), U(rng), -1.0 + noise(rng));      // z = -1
  for (int i = 0; i < 1500; ++i) pts.emplace_back(2.0 + noise(rng), U(rng), U(rng));        // x = 2
  for (int i = 0; i < 500; ++i) pts.emplace_back(U(rng), U(rng), U(rng));                   // clutter
  RansacPlaneOptions opt;
  opt.min_inliers = 400;
  opt.max_planes = 4;
  opt.inlier_threshold = 0.02;  // 4 sigma of the 5 mm noise
  const auto planes = fit_planes_ransac(pts, opt);
  ASSERT_GE(planes.size(), 2u);
  // Largest first, oriented towards the origin (d >= 0).
  EXPECT_LT(angle_deg(planes[0].plane.normal(), Eigen::Vector3d::UnitZ()), 0.5);
  EXPECT_NEAR(planes[0].plane.offset(), 1.0, 0.005);
  EXPECT_NEAR(planes[0].plane.normal().z(), 1.0, 1e-4);
  EXPECT_LT(angle_deg(planes[1].plane.normal(), Eigen::Vector3d::UnitX()), 0.5);
  EXPECT_NEAR(planes[1].plane.offset(), 2.0, 0.005);
  EXPECT_NEAR(planes[1].plane.normal().x(), -1.0, 1e-4);
  // Clutter falls into a 2 cm slab with probability 0.04/4 = 1 %: ~5 points.
  EXPECT_GE(planes[0].num_inliers, 2990);
  EXPECT_LE(planes[0].num_inliers, 3030);
  EXPECT_EQ(planes[0].num_inliers, static_cast<int>(planes[0].inliers.size()));
  EXPECT_NEAR(planes[0].rms, 0.005, 0.001);
  // A clutter-only third plane would need 400 of 500 random points: none.
  EXPECT_EQ(planes.size(), 2u);
  const auto again = fit_planes_ransac(pts, opt);
  ASSERT_EQ(again.size(), planes.size());
  for (std::size_t k = 0; k < planes.size(); ++k) {
    EXPECT_EQ(again[k].plane.coeffs(), planes[k].plane.coeffs());
    EXPECT_EQ(again[k].inliers, planes[k].inliers);
  }
}

TEST(GtPlanes, SyntheticFloorDepthMaskAndLabels) {
  const Camera cam = load_camera("tum-fr3");
  // Camera 1.2 m above a z = 0 floor, pitched 40 deg down, x right level.
  const double pitch = 40 * M_PI / 180;
  Eigen::Matrix3d R;  // columns: camera x, y, z axes in world
  R.col(0) = Eigen::Vector3d(1, 0, 0);
  R.col(2) = Eigen::Vector3d(0, std::cos(pitch), -std::sin(pitch));
  R.col(1) = R.col(2).cross(R.col(0));
  const SE3 T(R, Eigen::Vector3d(0.3, -0.2, 1.2));
  const Plane floor(Eigen::Vector3d::UnitZ(), 0.0);
  const cv::Mat depth = render_plane_depth(cam, T, floor);
  const int valid = cv::countNonZero(depth > 0);
  ASSERT_GT(valid, 100000);

  const auto planes = fit_planes_ransac(depth, cam);
  ASSERT_EQ(planes.size(), 1u);
  const Plane in_world = planes[0].plane.transformed_from(T).oriented_towards(Eigen::Vector3d::UnitZ());
  EXPECT_LT(angle_deg(in_world.normal(), Eigen::Vector3d::UnitZ()), 0.01);  // noise-free: float depth only
  EXPECT_NEAR(in_world.offset(), 0.0, 1e-4);
  EXPECT_EQ(cv::countNonZero(planes[0].mask), valid);

  const cv::Mat mask = gt_floor_mask(depth, cam, T, floor, 0.03);
  EXPECT_EQ(cv::countNonZero(mask), valid);
  // A floor 10 cm higher is missed entirely (beyond the 3 cm tolerance).
  EXPECT_EQ(cv::countNonZero(gt_floor_mask(depth, cam, T, Plane(Eigen::Vector3d::UnitZ(), -0.1), 0.03)), 0);

  const PlaneLabels L = gt_plane_labels(depth, cam);
  ASSERT_EQ(L.planes_cam.size(), 1u);
  EXPECT_EQ(cv::countNonZero(L.labels == 0), valid);
  EXPECT_EQ(cv::countNonZero(L.labels == -1), depth.rows * depth.cols - valid);
  // Camera-frame normal towards the camera, distance 1.2 m.
  EXPECT_NEAR(L.planes_cam[0].offset(), 1.2, 1e-4);
  EXPECT_LT(angle_deg(L.planes_cam[0].normal(), R.transpose() * Eigen::Vector3d::UnitZ()), 0.01);
}

TEST(GtPlanes, FootBandOfAWallIsTrimmedFromTheFloorMask) {
  // A camera 1.2 m up, pitched 20 deg down, looking along +y at a wall
  // y = 3; a 0.75 m table top at y in [1.2, 1.6], |x| < 0.4 with floor
  // seen under it. Depth ray-cast without noise.
  const Camera cam = load_camera("tum-fr3");
  const double pitch = 20 * M_PI / 180;
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(1, 0, 0);
  R.col(2) = Eigen::Vector3d(0, std::cos(pitch), -std::sin(pitch));
  R.col(1) = R.col(2).cross(R.col(0));
  const SE3 T(R, Eigen::Vector3d(0, 0, 1.2));
  cv::Mat depth(cam.height(), cam.width(), CV_32F, cv::Scalar(0));
  cv::Mat floor_truth(cam.height(), cam.width(), CV_8U, cv::Scalar(0));
  for (int v = 0; v < cam.height(); ++v)
    for (int u = 0; u < cam.width(); ++u) {
      const Eigen::Vector3d rc = cam.ray(Eigen::Vector2d(u, v)), r = R * rc, c = T.translation();
      double best = 1e9;
      bool floor_hit = false;
      if (r.z() < 0) {
        const double t = -c.z() / r.z();
        if ((c + t * r).y() <= 3) best = t, floor_hit = true;
      }
      if (r.y() > 0 && (3 - c.y()) / r.y() < best) best = (3 - c.y()) / r.y(), floor_hit = false;
      if (r.z() < 0) {
        const double t = (0.75 - c.z()) / r.z();
        const Eigen::Vector3d p = c + t * r;
        if (t < best && p.y() >= 1.2 && p.y() <= 1.6 && std::abs(p.x()) < 0.4) best = t, floor_hit = false;
      }
      depth.at<float>(v, u) = static_cast<float>(best * rc.z());
      floor_truth.at<std::uint8_t>(v, u) = floor_hit ? 255 : 0;
    }
  const Plane floor(Eigen::Vector3d::UnitZ(), 0.0);
  cv::Mat mask = gt_floor_mask(depth, cam, T, floor, 0.03);
  // The wall's first 3 cm are inside the tolerance: the band.
  const int band = cv::countNonZero(mask & ~floor_truth);
  EXPECT_GT(band, 4 * cam.width() / 2);  // a few rows across the wall's columns
  EXPECT_EQ(cv::countNonZero(~mask & floor_truth), 0);
  trim_floor_mask_at_feet(mask, depth, cam, floor.transformed_to(T));
  // No wall pixel is left; the floor keeps all but the pixels whose centre
  // ray meets the floor within float rounding of the wall's foot, and the
  // floor under the table top (0.75 m: not a foot) is kept.
  EXPECT_EQ(cv::countNonZero(mask & ~floor_truth), 0);
  EXPECT_LE(cv::countNonZero(~mask & floor_truth), cam.width() / 20);
  const Eigen::Vector2d under = *cam.project(T.inverse() * Eigen::Vector3d(0, 1.5, 0));
  ASSERT_TRUE(floor_truth.at<std::uint8_t>(static_cast<int>(under.y()), static_cast<int>(under.x())));
  EXPECT_TRUE(mask.at<std::uint8_t>(static_cast<int>(under.y()), static_cast<int>(under.x())));
  // A floor plane a degree off the depth (as a TUM GT pose can put it)
  // clears no run of real floor: each pixel's own GT point is checked too.
  // The plane falls away from the camera (1 deg about x, through the
  // camera's foot point): its rays meet it beyond the true floor, so by the
  // plane alone the floor near the wall would lie beyond the wall's foot.
  {
    cv::Mat m2 = gt_floor_mask(depth, cam, T, floor, 0.03);
    const Eigen::Vector3d up = Eigen::AngleAxisd(-1.0 * M_PI / 180, Eigen::Vector3d::UnitX()) * Eigen::Vector3d::UnitZ();
    const Plane tilted(up, 0.0);
    trim_floor_mask_at_feet(m2, depth, cam, tilted.transformed_to(T));
    EXPECT_EQ(cv::countNonZero(m2 & ~floor_truth), 0);
    // What the noise margin may take: floor within twice the axial noise
    // (1.6 cm at 3.2 m) of the wall's foot, 1.6 cm of floor per row there
    // (1.2 m high, 3 m away, f 540 px): two rows across the image, plus one
    // for the rounding of the row that holds the foot.
    EXPECT_LE(cv::countNonZero(~m2 & floor_truth), 3 * cam.width());
  }
  // A floor plane given with its normal away from the camera is the same floor.
  cv::Mat flipped = gt_floor_mask(depth, cam, T, floor, 0.03);
  trim_floor_mask_at_feet(flipped, depth, cam, Plane(Eigen::Vector4d(-floor.transformed_to(T).coeffs())));
  EXPECT_EQ(cv::countNonZero(flipped != mask), 0);
  cv::Mat wrong(10, 10, CV_8U);
  EXPECT_THROW(trim_floor_mask_at_feet(wrong, depth, cam, floor.transformed_to(T)), Error);
}

TEST(GtPlanes, IclFloorIsMinusYAfterConversion) {
  LogCapture quiet;
  Sequence seq = read_sequence(shared_data("icl_office_kt3"));
  Camera cam = load_camera("icl");
  EXPECT_THROW(estimate_floor(seq, cam), Error);  // fy < 0 refused
  to_standard_convention(cam, seq);
  const FloorAlignment fa = estimate_floor(seq, cam);
  print_floor("ICL kt3 (converted)", fa);
  // Measured: normal -y' within 0.04 deg, floor at y' = +1.494.
  EXPECT_EQ(fa.up_axis, 1);
  EXPECT_EQ(fa.up_sign, -1);
  EXPECT_LT(fa.axis_angle_deg, 1.0);
  // n = -y', so -y' + d = 0 at the floor: d = +1.494.
  EXPECT_NEAR(fa.floor_world.normal().y(), -1.0, 1e-4);
  EXPECT_NEAR(fa.floor_world.offset(), 1.494, 0.02);
  EXPECT_LT(fa.rms, 0.02);
  ASSERT_EQ(fa.camera_heights.size(), seq.frames.size());
  for (std::size_t i = 0; i < seq.frames.size(); ++i) {
    // Measured 1.494-1.513 m.
    EXPECT_GT(fa.camera_heights[i], 1.4);
    EXPECT_LT(fa.camera_heights[i], 1.6);
    const SE3 Tf = fa.T_floor_world * *seq.frames[i].T_world_cam_gt;
    EXPECT_NEAR(Tf.translation().z(), fa.camera_heights[i], 1e-9);
  }
  const Eigen::Vector3d n_f = fa.T_floor_world.rotation() * fa.floor_world.normal();
  EXPECT_NEAR(n_f.z(), 1.0, 1e-12);
  // Frame 1 (index 0) sees floor at the image bottom: measured 13348 pixels.
  const cv::Mat m = gt_floor_mask(load_depth(seq.frames[0].depth_path), cam, *seq.frames[0].T_world_cam_gt, fa.floor_world);
  EXPECT_GT(cv::countNonZero(m), 5000);
  // Floor pixels are in the lower image half (camera upright).
  EXPECT_EQ(cv::countNonZero(m(cv::Rect(0, 0, m.cols, m.rows / 2))), 0);
  // ICL poses are exact: the per-frame re-fit changes almost nothing
  // (measured 13339 vs 13348 px).
  const cv::Mat mr = gt_floor_mask_refined(load_depth(seq.frames[0].depth_path), cam, *seq.frames[0].T_world_cam_gt,
                                           fa.floor_world);
  EXPECT_LT(cv::countNonZero(mr ^ m), 0.02 * cv::countNonZero(m));
  // The ceiling: measured 2.390 m above the floor (a z histogram of the
  // fused GT points peaks in its 2.35-2.40 m bin), 0.9 m above the cameras.
  ASSERT_TRUE(fa.ceiling_height.has_value());
  EXPECT_GT(*fa.ceiling_height, 2.35);
  EXPECT_LT(*fa.ceiling_height, 2.42);
}

TEST(GtPlanes, CabinetWorldIsAlreadyFloorAligned) {
  Sequence seq = read_sequence(shared_data("tum_fr3_cabinet_keyframes"));
  Camera cam = load_camera("tum-fr3");
  const FloorAlignment fa = estimate_floor(seq, cam);
  print_floor("TUM cabinet", fa);
  // Measured: normal 0.65 deg from +z, floor at z = -0.018 m.
  EXPECT_EQ(fa.up_axis, 2);
  EXPECT_EQ(fa.up_sign, 1);
  EXPECT_LT(fa.axis_angle_deg, 2.0);
  EXPECT_LT(std::abs(fa.floor_world.offset()), 0.05);
  const Eigen::AngleAxisd aa(fa.T_floor_world.rotation());
  EXPECT_LT(aa.angle() * 180 / M_PI, 2.0);
  EXPECT_LT(fa.T_floor_world.translation().norm(), 0.05);
  // Measured 0.908-1.309 m (handheld camera).
  for (double h : fa.camera_heights) {
    EXPECT_GT(h, 0.85);
    EXPECT_LT(h, 1.4);
  }
  EXPECT_FALSE(fa.ceiling_height.has_value());  // the camera looks down at the cabinet
  int looking_down = 0;
  for (std::size_t i = 5; i < seq.frames.size(); i += 10) {
    const SE3 Tf = fa.T_floor_world * *seq.frames[i].T_world_cam_gt;
    if (Tf.rotation().col(2).z() > -0.3) continue;  // optical axis not pointing down
    ++looking_down;
    const cv::Mat m = gt_floor_mask(load_depth(seq.frames[i].depth_path), cam, *seq.frames[i].T_world_cam_gt,
                                    fa.floor_world);
    // Measured 101k-212k of 307k pixels on these frames.
    EXPECT_GT(cv::countNonZero(m), 50000) << i;
  }
  EXPECT_GE(looking_down, 4);

  // Keyframe 0's GT pose puts its floor 10 cm off the fused one: the plain
  // mask keeps only a corner (measured 31613 px), the per-frame re-fit
  // recovers the floor (measured 185445 of 307200 px).
  const cv::Mat d0 = load_depth(seq.frames[0].depth_path);
  const SE3& T0 = *seq.frames[0].T_world_cam_gt;
  const int plain = cv::countNonZero(gt_floor_mask(d0, cam, T0, fa.floor_world));
  Plane refit;
  const int refined = cv::countNonZero(gt_floor_mask_refined(d0, cam, T0, fa.floor_world, 0.03, 0.15, &refit));
  EXPECT_LT(plain, 60000);
  EXPECT_GT(refined, 150000);
  std::printf("cabinet keyframe 0 floor mask: plain %d px, refined %d px\n", plain, refined);
  const Plane refit_world = refit.transformed_from(T0);
  EXPECT_LT(angle_deg(refit_world.normal(), fa.floor_world.normal()), 5.0);
  EXPECT_GT(std::abs(refit_world.offset() - fa.floor_world.offset()), 0.05);
}

TEST(GtPlanes, OptionsYamlRoundTripAndCheck) {
  FloorOptions o;
  EXPECT_EQ(o.ransac.max_planes, 12);  // floor default differs from the per-frame default (6)
  EXPECT_EQ(RansacPlaneOptions{}.max_planes, 6);
  o.ransac.seed = 42;
  o.merge_distance = 0.2;
  std::ostringstream os;
  YamlWriter w(os);
  o.visit(w);
  FloorOptions back;
  YamlReader r(YAML::Load(os.str()), "floor.yaml");
  back.visit(r);
  r.finish();
  EXPECT_EQ(back.ransac.seed, 42);
  EXPECT_EQ(back.ransac.max_planes, 12);
  EXPECT_DOUBLE_EQ(back.merge_distance, 0.2);
  back.check();
  back.ransac.inlier_threshold = 0;
  EXPECT_THROW(back.check(), Error);
}
