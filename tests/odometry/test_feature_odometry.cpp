// Feature odometry on real images: TUM fr3/cabinet keyframe pairs with the
// ground-truth depth as the "pop-up" depth, scored against ground truth.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "popslam/io/calibration.h"
#include "popslam/io/image_io.h"
#include "popslam/io/sequence.h"
#include "popslam/odometry/feature_matching.h"
#include "popslam/odometry/feature_odometry.h"

namespace popslam {
namespace {

const std::string kCabinet = std::string(POPSLAM_SHARED_DIR) + "/data/tum_fr3_cabinet_keyframes";

std::vector<double> gt_depths(const FeatureFrame& f, const cv::Mat& depth) {
  std::vector<double> z(f.points.size(), 0.0);
  for (std::size_t i = 0; i < z.size(); ++i) {
    const int u = static_cast<int>(std::lround(f.points[i].x)), v = static_cast<int>(std::lround(f.points[i].y));
    if (u >= 0 && v >= 0 && u < depth.cols && v < depth.rows) z[i] = depth.at<float>(v, u);
  }
  return z;
}

class FeatureOdometryPnp : public ::testing::TestWithParam<PnpMethod> {};

TEST_P(FeatureOdometryPnp, CabinetConsecutiveKeyframesWithTrueDepth) {
  const Sequence seq = read_sequence(kCabinet);
  const Camera cam = load_camera("tum-fr3");
  FeatureOdometryOptions opt;
  opt.pnp = GetParam();
  int ok = 0, n = 0;
  std::vector<double> et, er;
  for (std::size_t k = 0; k + 1 < seq.frames.size(); k += 3) {
    const auto& a = seq.frames[k];
    const auto& b = seq.frames[k + 1];
    const FeatureFrame fa = extract_features(load_rgb(a.rgb_path), opt);
    const FeatureFrame fb = extract_features(load_rgb(b.rgb_path), opt);
    const OdometryEstimate e = estimate_odometry(cam, fa, gt_depths(fa, load_depth(a.depth_path)), fb, opt);
    ++n;
    if (!e.ok) continue;
    ++ok;
    const SE3 gt = a.T_world_cam_gt->inverse() * *b.T_world_cam_gt;
    const Eigen::Matrix<double, 6, 1> err = (gt.inverse() * e.T_prev_cur).log();
    et.push_back(err.head<3>().norm());
    er.push_back(err.tail<3>().norm() * 180 / M_PI);
  }
  ASSERT_GT(n, 15);
  std::sort(et.begin(), et.end());
  std::sort(er.begin(), er.end());
  std::printf("cabinet odometry (%s): %d / %d pairs, median error %.4f m %.3f deg, max %.4f m %.3f deg\n", enum_name(opt.pnp), ok, n,
              et[et.size() / 2], er[er.size() / 2], et.back(), er.back());
  // Bounds from the data: keyframes are ~0.14 m / ~5 deg apart; the Kinect
  // depth of fr3 has ~1-2 cm noise at 1-2 m, ORB keypoints ~1 px: the median
  // relative pose error of PnP on ~100 inliers is then ~1 cm / ~0.5 deg; a
  // broken estimator (wrong frame, inverse, scale) is off by the motion itself.
  EXPECT_GE(ok, n * 3 / 4);
  EXPECT_LT(et[et.size() / 2], 0.03);
  EXPECT_LT(er[er.size() / 2], 1.0);
}
INSTANTIATE_TEST_SUITE_P(Methods, FeatureOdometryPnp,
                         ::testing::Values(PnpMethod::kEpnp, PnpMethod::kLoAp3p, PnpMethod::kLoP3p),
                         [](const auto& info) {
                           return info.param == PnpMethod::kEpnp     ? std::string("EPnP")
                                  : info.param == PnpMethod::kLoAp3p ? std::string("LoAp3p")
                                                                     : std::string("LoP3p");
                         });

// Search by projection (guided_radius_px) on the consecutive pairs of the
// cabinet keyframes, GT depth as the pop-up depth: the descriptor matching
// alone keeps ~10 % of the GT-consistent pairs, the search from the PnP's
// pose finds several times more, so the poses rest on about twice the
// inliers and are more accurate. Wrong poses must not come with it. Pair
// 0-1 is left out: keyframe 0's GT depth disagrees with its GT pose (the
// pop-up at that pose puts 3.5 % of the floor's features within 3 % of the
// GT depth, 81 % over all keyframes), so its GT motion is no reference.
TEST(FeatureOdometry, SearchByProjectionGivesMorePosesAndMoreInliers) {
  const Sequence seq = read_sequence(kCabinet);
  const Camera cam = load_camera("tum-fr3");
  FeatureOdometryOptions plain;
  plain.guided_radius_px = 0;
  const FeatureOdometryOptions guided;  // the defaults search by projection
  struct Tally {
    int ok = 0, wrong = 0;
    long inliers = 0;
    std::vector<double> err;
  } tp, tg;
  auto score = [](Tally& t, const OdometryEstimate& e, const SE3& gt) {
    if (!e.ok) return;
    ++t.ok;
    t.inliers += e.inliers;
    const double et = (gt.inverse() * e.T_prev_cur).log().head<3>().norm();
    t.err.push_back(et);
    if (et > 0.1) ++t.wrong;  // the keyframes are ~0.14 m apart: such a pose is useless
  };
  int n = 0;
  for (std::size_t k = 1; k + 1 < seq.frames.size(); ++k, ++n) {
    const auto& a = seq.frames[k];
    const auto& b = seq.frames[k + 1];
    const FeatureFrame fa = extract_features(load_rgb(a.rgb_path), plain);
    const FeatureFrame fb = extract_features(load_rgb(b.rgb_path), plain);
    const std::vector<double> za = gt_depths(fa, load_depth(a.depth_path));
    const auto matches = match_features(fa, fb, plain);
    const SE3 gt = a.T_world_cam_gt->inverse() * *b.T_world_cam_gt;
    score(tp, estimate_odometry(cam, fa, za, fb, matches, plain), gt);
    const OdometryEstimate eg = estimate_odometry(cam, fa, za, fb, matches, guided);
    if (eg.ok && eg.guided) {
      EXPECT_GE(eg.guided_matches, eg.inliers);
    }
    score(tg, eg, gt);
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
  };
  std::printf("cabinet pairs: plain %d / %d (%.1f inliers, median %.4f m, %d > 0.1 m), by projection %d (%.1f inliers, "
              "median %.4f m, %d > 0.1 m)\n",
              tp.ok, n, double(tp.inliers) / std::max(tp.ok, 1), median(tp.err), tp.wrong, tg.ok,
              double(tg.inliers) / std::max(tg.ok, 1), median(tg.err), tg.wrong);
  ASSERT_EQ(n, 56);
  EXPECT_GE(tg.ok, tp.ok);
  EXPECT_GE(double(tg.inliers) / tg.ok, 1.5 * double(tp.inliers) / tp.ok);
  EXPECT_LE(median(tg.err), median(tp.err));
  EXPECT_LE(tg.wrong, tp.wrong);
}

// The rotation arbitration of the SLAM (vanishing points vs prediction) on
// real matches of consecutive cabinet keyframes: the ground-truth relative
// rotation explains more matches than the same rotation turned by 20 deg about
// the camera's vertical. The signal is weak on these low-texture images
// (measured: 59 % of the matches vs 40 %, true rotation ahead on 18 of 19
// pairs; 10 deg: 45 %, 15 of 19), because a yaw error is partly absorbed by a
// sideways translation and the matches cluster on the cabinet: enough to
// catch a gross vanishing-point failure, not to rank close rotations.
TEST(FeatureOdometry, EpipolarSupportPrefersTheTrueRotation) {
  const Sequence seq = read_sequence(kCabinet);
  const Camera cam = load_camera("tum-fr3");
  FeatureOdometryOptions opt;
  int pairs = 0, preferred = 0;
  double frac_true = 0, frac_wrong = 0;
  for (std::size_t k = 0; k + 1 < seq.frames.size(); k += 3) {
    const auto& a = seq.frames[k];
    const auto& b = seq.frames[k + 1];
    const FeatureFrame fa = extract_features(load_rgb(a.rgb_path), opt);
    const FeatureFrame fb = extract_features(load_rgb(b.rgb_path), opt);
    const std::vector<cv::DMatch> m = match_features(fa, fb, opt);
    if (m.size() < 30) continue;
    const Eigen::Matrix3d R = (b.T_world_cam_gt->inverse() * *a.T_world_cam_gt).rotation();  // R_cur_prev
    const Eigen::Matrix3d R_wrong = Eigen::AngleAxisd(20 * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix() * R;
    const int s_true = epipolar_support(cam, fa, fb, m, R, opt);
    const int s_wrong = epipolar_support(cam, fa, fb, m, R_wrong, opt);
    ++pairs;
    preferred += s_true > s_wrong;
    frac_true += static_cast<double>(s_true) / static_cast<double>(m.size());
    frac_wrong += static_cast<double>(s_wrong) / static_cast<double>(m.size());
  }
  ASSERT_GT(pairs, 10);
  std::printf("epipolar support: true rotation preferred on %d / %d pairs, mean support %.2f vs %.2f\n", preferred,
              pairs, frac_true / pairs, frac_wrong / pairs);
  EXPECT_GE(preferred, pairs * 4 / 5);
  EXPECT_LT(frac_wrong, 0.8 * frac_true);
}

TEST(FeatureOdometry, EpipolarSupportNeedsTwoMatches) {
  FeatureFrame f;
  f.points = {cv::Point2f(100, 100)};
  const std::vector<cv::DMatch> one = {cv::DMatch(0, 0, 0.f)};
  EXPECT_EQ(epipolar_support(load_camera("tum-fr3"), f, f, one, Eigen::Matrix3d::Identity(), FeatureOdometryOptions{}), 0);
  EXPECT_EQ(epipolar_support(load_camera("tum-fr3"), f, f, {}, Eigen::Matrix3d::Identity(), FeatureOdometryOptions{}), 0);
}

// The factor's sigma shrinks with sqrt(reference_inliers / inliers) only up
// to max_information_inliers; the pose itself does not depend on it.
TEST(FeatureOdometry, InformationStopsGrowingAtMaxInformationInliers) {
  const Sequence seq = read_sequence(kCabinet);
  const Camera cam = load_camera("tum-fr3");
  FeatureOdometryOptions opt;
  const FeatureFrame fa = extract_features(load_rgb(seq.frames[3].rgb_path), opt);
  const FeatureFrame fb = extract_features(load_rgb(seq.frames[4].rgb_path), opt);
  const std::vector<double> z = gt_depths(fa, load_depth(seq.frames[3].depth_path));
  opt.max_information_inliers = 0;
  const OdometryEstimate free = estimate_odometry(cam, fa, z, fb, opt);
  ASSERT_TRUE(free.ok) << free.failure;
  const int cap = free.inliers / 2;  // a cap the pair's inliers exceed
  ASSERT_GE(cap, opt.min_inliers);
  opt.max_information_inliers = cap;
  const OdometryEstimate capped = estimate_odometry(cam, fa, z, fb, opt);
  ASSERT_TRUE(capped.ok) << capped.failure;
  EXPECT_EQ(capped.inliers, free.inliers);
  EXPECT_TRUE(capped.T_prev_cur.translation().isApprox(free.T_prev_cur.translation(), 1e-12));
  const double st_free = opt.sigma_translation * std::sqrt(double(opt.reference_inliers) / free.inliers);
  const double st_cap = opt.sigma_translation * std::sqrt(double(opt.reference_inliers) / cap);
  EXPECT_NEAR(free.sqrt_info(0, 0), 1 / st_free, 1e-9);
  EXPECT_NEAR(capped.sqrt_info(0, 0), 1 / st_cap, 1e-9);
  const double sr_cap = opt.sigma_rotation_deg * M_PI / 180 * std::sqrt(double(opt.reference_inliers) / cap);
  EXPECT_NEAR(capped.sqrt_info(5, 5), 1 / sr_cap, 1e-9);
}

TEST(FeatureOdometry, NoTextureNoEstimate) {
  const cv::Mat flat(480, 640, CV_8UC3, cv::Scalar(128, 128, 128));
  FeatureOdometryOptions opt;
  const FeatureFrame f = extract_features(flat, opt);
  EXPECT_TRUE(f.points.empty());
  const OdometryEstimate e = estimate_odometry(load_camera("tum-fr3"), f, {}, f, opt);
  EXPECT_FALSE(e.ok);
  EXPECT_EQ(e.inliers, 0);
}

TEST(FeatureOdometry, PlaneDepthIsRayPlaneIntersection) {
  const Camera cam(500, 500, 320, 240, 640, 480);
  FeatureFrame f;
  f.points = {cv::Point2f(320, 400), cv::Point2f(100, 300), cv::Point2f(50, 50)};
  f.plane = {0, 0, -1};
  // Floor 1.5 m below a level camera (camera y down): plane y = 1.5.
  const std::vector<Plane> planes = {Plane(Eigen::Vector3d(0, 1, 0), -1.5)};
  const std::vector<double> z = plane_depths(cam, f, planes);
  EXPECT_NEAR(z[0], 1.5 * 500 / 160.0, 1e-9);  // y = (v - cy) z / fy = 1.5
  EXPECT_NEAR(z[1], 1.5 * 500 / 60.0, 1e-9);
  EXPECT_EQ(z[2], 0.0);
}

}  // namespace
}  // namespace popslam
