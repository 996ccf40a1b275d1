// Empirical check of the pose/intrinsics conventions on real data: the GT
// depth of frame i, back-projected with the camera, mapped to the world with
// T_world_cam(i) and into frame j with T_world_cam(j)^-1, must land where
// frame j's GT depth sees the same depth.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "popslam/io/calibration.h"
#include "popslam/io/image_io.h"
#include "popslam/io/sequence.h"
#include "test_util.h"

using namespace popslam;
using popslam::test::LogCapture;
using popslam::test::shared_data;

namespace {

struct Consistency {
  double median_rel_err = 1e9;  // median |z_pred - z_j| / z_j
  int pixels = 0;               // overlapping pixels compared
};

Consistency reprojection(const cv::Mat& Di, const cv::Mat& Dj, const Camera& cam, const SE3& T_w_i, const SE3& T_w_j) {
  const SE3 T_j_i = T_w_j.inverse() * T_w_i;
  std::vector<double> errs;
  for (int v = 0; v < Di.rows; v += 4)
    for (int u = 0; u < Di.cols; u += 4) {
      const float z = Di.at<float>(v, u);
      if (!(z > 0)) continue;
      const Eigen::Vector3d p = T_j_i * cam.back_project(Eigen::Vector2d(u, v), z);
      const auto uv = cam.project(p);
      if (!uv || !cam.in_image(*uv, 1)) continue;
      const float zj = Dj.at<float>(static_cast<int>(std::lround(uv->y())), static_cast<int>(std::lround(uv->x())));
      if (!(zj > 0)) continue;
      errs.push_back(std::abs(p.z() - zj) / zj);
    }
  Consistency c;
  c.pixels = static_cast<int>(errs.size());
  if (errs.empty()) return c;
  std::nth_element(errs.begin(), errs.begin() + errs.size() / 2, errs.end());
  c.median_rel_err = errs[errs.size() / 2];
  return c;
}

Consistency pair(const Sequence& seq, const Camera& cam, std::size_t i, std::size_t j) {
  return reprojection(load_depth(seq.frames[i].depth_path), load_depth(seq.frames[j].depth_path), cam,
                      *seq.frames[i].T_world_cam_gt, *seq.frames[j].T_world_cam_gt);
}

}  // namespace

TEST(Convention, IclStatedPosesNeedNegativeFyAndConversionKeepsConsistency) {
  LogCapture quiet;
  Sequence seq = read_sequence(shared_data("icl_office_kt3"));
  Camera cam = load_camera("icl");
  ASSERT_LT(cam.fy(), 0);
  const Camera wrong_sign(cam.fx(), -cam.fy(), cam.cx(), cam.cy(), cam.width(), cam.height());
  // Frame indices into seq.frames (frame k has stamp k + 1); pairs 60-90
  // frames apart move the camera 7-15 cm and rotate it enough that a wrong
  // convention shows.
  const std::pair<std::size_t, std::size_t> pairs[] = {{0, 60}, {15, 75}, {30, 90}, {0, 90}};
  std::vector<double> stated;
  for (const auto& [i, j] : pairs) {
    const Consistency ok = pair(seq, cam, i, j);
    const Consistency bad = pair(seq, wrong_sign, i, j);
    // Measured 0.47-0.50 %: the noise floor of ICL's noisy depth variant.
    EXPECT_LT(ok.median_rel_err, 0.01) << i << "-" << j;
    EXPECT_GT(ok.pixels, 5000);
    // Ignoring the sign of fy (measured 1.3-4.3 %) is clearly worse.
    EXPECT_GT(bad.median_rel_err, 2.5 * ok.median_rel_err) << i << "-" << j;
    std::printf("ICL frames %zu-%zu: fy<0 stated %.4f (%d px), fy>0 %.4f\n", i + 1, j + 1, ok.median_rel_err,
                ok.pixels, bad.median_rel_err);
    stated.push_back(ok.median_rel_err);
  }

  const Sequence original = seq;
  to_standard_convention(cam, seq);
  EXPECT_GT(cam.fy(), 0);
  EXPECT_EQ(cam.fy(), 480.0);
  EXPECT_TRUE(cam.is_standard());
  for (std::size_t k = 0; k < seq.frames.size(); ++k) {
    const SE3& T = *seq.frames[k].T_world_cam_gt;
    const SE3& T0 = *original.frames[k].T_world_cam_gt;
    EXPECT_NEAR(T.rotation().determinant(), 1.0, 1e-9);  // still a rotation
    const Eigen::Matrix4d F4 = Eigen::Vector4d(1, -1, 1, 1).asDiagonal();
    EXPECT_TRUE(T.matrix().isApprox(F4 * T0.matrix() * F4, 1e-12));
  }
  for (std::size_t p = 0; p < std::size(pairs); ++p) {
    const Consistency c = pair(seq, cam, pairs[p].first, pairs[p].second);
    EXPECT_LT(c.median_rel_err, 0.01);
    // Conversion is exact algebra: the same points compare (up to rounding).
    EXPECT_NEAR(c.median_rel_err, stated[p], 1e-6);
  }
  // Converting twice is a no-op (fy > 0 now).
  const Sequence once = seq;
  to_standard_convention(cam, seq);
  EXPECT_TRUE(seq.frames[5].T_world_cam_gt->matrix().isApprox(once.frames[5].T_world_cam_gt->matrix()));
}

TEST(Convention, CabinetKeyframesConsistentWithFr3Preset) {
  Sequence seq = read_sequence(shared_data("tum_fr3_cabinet_keyframes"));
  Camera cam = load_camera("tum-fr3");
  to_standard_convention(cam, seq);  // no-op: fy > 0
  EXPECT_EQ(cam.fy(), 539.2);
  const Camera flipped(cam.fx(), -cam.fy(), cam.cx(), cam.cy(), cam.width(), cam.height());
  for (std::size_t i : {1, 16, 31, 46}) {
    const Consistency ok = pair(seq, cam, i, i + 1);
    const Consistency bad = pair(seq, flipped, i, i + 1);
    // Measured 0.33-0.94 % for keyframes 11-17 cm apart (Kinect depth noise
    // plus 4-decimal poses); a flipped fy gives 5.6-13 %.
    EXPECT_LT(ok.median_rel_err, 0.015) << i;
    EXPECT_GT(ok.pixels, 5000);
    EXPECT_GT(bad.median_rel_err, 4 * ok.median_rel_err) << i;
    std::printf("cabinet keyframes %zu-%zu: fr3 %.4f (%d px), fy flipped %.4f\n", i, i + 1, ok.median_rel_err,
                ok.pixels, bad.median_rel_err);
  }
  // All 57 consecutive pairs: measured median of the per-pair medians 0.9 %,
  // worst 3.4 % for keyframes 0-1 (keyframe 0's GT pose is off: its floor
  // also sits 10 cm above the others', see test_gt_planes).
  std::vector<double> med;
  std::vector<cv::Mat> depth;
  for (const auto& f : seq.frames) depth.push_back(load_depth(f.depth_path));
  for (std::size_t i = 0; i + 1 < seq.frames.size(); ++i)
    med.push_back(reprojection(depth[i], depth[i + 1], cam, *seq.frames[i].T_world_cam_gt,
                               *seq.frames[i + 1].T_world_cam_gt)
                      .median_rel_err);
  std::vector<double> sorted = med;
  std::sort(sorted.begin(), sorted.end());
  const double median_of_medians = sorted[sorted.size() / 2];
  std::printf("cabinet consecutive keyframes: median %.4f, max %.4f (pair %td)\n", median_of_medians, sorted.back(),
              std::max_element(med.begin(), med.end()) - med.begin());
  EXPECT_LT(median_of_medians, 0.012);
  EXPECT_LT(sorted.back(), 0.05);
}
