// Wall and ceiling ground truth from depth (add_depth_class_gt) and their
// IoU (score_classes, the summary and the labelled-folder classes_<id>.png),
// on a synthetic box room whose every pixel's surface is known.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "popslam/eval/segmentation_eval.h"
#include "popslam/segment/segment_classes.h"

using namespace popslam;
namespace fs = std::filesystem;

namespace {

// A level camera 1.2 m above the floor of a room 2 m wide (x = +-1), 2.5 m
// high, whose far wall is 5 m ahead (y = 5); 320x240, f = 300. Depth is
// exact; labels are the surface each ray meets first.
struct BoxRoom {
  Camera cam{300, 300, 159.5, 119.5, 320, 240};
  SE3 T_up_cam;
  cv::Mat depth = cv::Mat(240, 320, CV_32F, cv::Scalar(0));
  cv::Mat labels = cv::Mat(240, 320, CV_8UC1, cv::Scalar(kClassOther));
  BoxRoom() {
    Eigen::Matrix3d R;  // camera x right, y down, z forward -> world x, -z, y
    R << 1, 0, 0, 0, 0, 1, 0, -1, 0;
    T_up_cam = SE3(Eigen::Quaterniond(R), Eigen::Vector3d(0, 0, 1.2));
    for (int v = 0; v < 240; ++v)
      for (int u = 0; u < 320; ++u) {
        const Eigen::Vector3d d = R * cam.ray(Eigen::Vector2d(u, v));  // camera z = 1: t is the depth
        double t = 5.0 / d.y();
        uchar c = kClassWall;
        const auto hit = [&](double tt, uchar cc) {
          if (tt > 0 && tt < t) t = tt, c = cc;
        };
        if (d.x() != 0) hit((d.x() > 0 ? 1.0 : -1.0) / d.x(), kClassWall);
        if (d.z() < 0) hit(-1.2 / d.z(), kClassFloor);
        if (d.z() > 0) hit(1.3 / d.z(), kClassCeiling);
        depth.at<float>(v, u) = static_cast<float>(t);
        labels.at<uchar>(v, u) = c;
      }
  }
  SegmentationSample sample() const {
    SegmentationSample s;
    s.gt = labels == kClassFloor;
    s.valid = depth > 0;
    return s;
  }
};

}  // namespace

TEST(ClassGt, BoxRoomWallsAndCeiling) {
  const BoxRoom room;
  SegmentationSample s = room.sample();
  DepthGtOptions o;
  o.k_sigma = 0;  // exact depth: the fixed 3 cm tolerance only
  add_depth_class_gt(s, room.depth, room.cam, room.T_up_cam, 2.5, o);
  ASSERT_FALSE(s.gt_wall.empty());
  ASSERT_FALSE(s.gt_ceiling.empty());
  // Exact depth, pixels near two planes given to the nearer: only the
  // pixels whose centre ray meets the other plane within rounding of an
  // edge can differ (measured: 9 of 6396 ceiling, 9 of 62724 wall pixels);
  // 0.99 is far above what a missing side wall would give (~0.6).
  EXPECT_GT(mask_iou(s.gt_ceiling, room.labels == kClassCeiling), 0.99);
  EXPECT_GT(mask_iou(s.gt_wall, room.labels == kClassWall), 0.99);
  EXPECT_EQ(cv::countNonZero(s.gt_wall & s.gt), 0);
  EXPECT_EQ(cv::countNonZero(s.gt_wall & s.gt_ceiling), 0);
  // No ceiling height: no ceiling GT, and the ceiling plane is horizontal,
  // not a wall: of the ceiling only its pixels within 3 cm of a side wall
  // (near the camera a 3 cm band is several pixels wide; measured 202) count
  // as wall, < 5 %.
  SegmentationSample n = room.sample();
  add_depth_class_gt(n, room.depth, room.cam, room.T_up_cam, std::nullopt, o);
  EXPECT_TRUE(n.gt_ceiling.empty());
  EXPECT_LT(cv::countNonZero(n.gt_wall & (room.labels == kClassCeiling)), 0.05 * cv::countNonZero(room.labels == kClassCeiling));
  // Walls must hold min_wall_fraction of the pixels: at 0.5 none does.
  o.min_wall_fraction = 0.5;
  add_depth_class_gt(n, room.depth, room.cam, room.T_up_cam, std::nullopt, o);
  EXPECT_EQ(cv::countNonZero(n.gt_wall), 0);
}

TEST(ClassGt, ScoresAndSummary) {
  const BoxRoom room;
  SegmentationSample s = room.sample();
  s.gt_wall = room.labels == kClassWall;
  s.gt_ceiling = room.labels == kClassCeiling;
  SegmentationResult r;
  r.labels = room.labels.clone();
  r.ceiling_mask = room.labels == kClassCeiling;
  FrameSegmentationScore f;
  score_classes(r, s, f);
  ASSERT_TRUE(f.wall_iou && f.ceiling_iou);
  EXPECT_DOUBLE_EQ(*f.wall_iou, 1.0);
  EXPECT_DOUBLE_EQ(*f.ceiling_iou, 1.0);
  // Everything called wall: IoU = |GT wall| / |image|.
  r.labels.setTo(kClassWall);
  r.ceiling_mask.setTo(0);
  score_classes(r, s, f);
  EXPECT_DOUBLE_EQ(*f.wall_iou, cv::countNonZero(s.gt_wall) / 76800.0);
  EXPECT_DOUBLE_EQ(*f.ceiling_iou, 0.0);
  // No labels (a floor-only backend), or no such GT pixel: not scored.
  FrameSegmentationScore none;
  score_classes(SegmentationResult{}, s, none);
  EXPECT_FALSE(none.wall_iou || none.ceiling_iou);
  s.gt_ceiling.setTo(0);
  FrameSegmentationScore no_ceiling;
  score_classes(r, s, no_ceiling);
  EXPECT_TRUE(no_ceiling.wall_iou);
  EXPECT_FALSE(no_ceiling.ceiling_iou);
  // Means over the frames that have the class.
  FrameSegmentationScore a, b;
  a.wall_iou = 0.5;
  a.ceiling_iou = 0.8;
  b.wall_iou = 0.7;
  const SegmentationScore sum = summarize_segmentation({a, b, FrameSegmentationScore{}});
  EXPECT_EQ(sum.wall_frames, 2);
  EXPECT_DOUBLE_EQ(sum.mean_wall_iou, 0.6);
  EXPECT_EQ(sum.ceiling_frames, 1);
  EXPECT_DOUBLE_EQ(sum.mean_ceiling_iou, 0.8);
  const std::string text = segmentation_report(sum, "x", false);
  EXPECT_NE(text.find("wall_iou 0.6000\nwall_frames 2\nceiling_iou 0.8000\nceiling_frames 1\n"), std::string::npos)
      << text;
  EXPECT_NE(segmentation_report(summarize_segmentation({FrameSegmentationScore{}}), "x", false).find("wall_iou n/a"),
            std::string::npos);
}

TEST(ClassGt, LabelledFolderClassesFile) {
  const fs::path d = fs::temp_directory_path() / "popslam_test_class_gt";
  fs::remove_all(d);
  fs::create_directories(d);
  cv::imwrite((d / "rgb_0001.png").string(), cv::Mat(20, 20, CV_8UC3, cv::Scalar(90, 90, 90)));
  cv::Mat floor(20, 20, CV_8UC1, cv::Scalar(0)), classes(20, 20, CV_8UC1, cv::Scalar(kClassWall));
  floor(cv::Rect(0, 10, 20, 10)) = 255;
  classes(cv::Rect(0, 10, 20, 10)) = kClassFloor;
  classes(cv::Rect(0, 0, 20, 3)) = kClassCeiling;
  classes(cv::Rect(0, 3, 20, 2)) = 255;  // ignored
  cv::imwrite((d / "label_0001.png").string(), floor);
  cv::imwrite((d / "classes_0001.png").string(), classes);
  const auto samples = load_labelled_samples(d.string());
  ASSERT_EQ(samples.size(), 1u);
  const SegmentationSample& s = samples[0];
  EXPECT_EQ(cv::countNonZero(s.gt_wall), 20 * 5);
  EXPECT_EQ(cv::countNonZero(s.gt_ceiling), 20 * 3);
  EXPECT_EQ(cv::countNonZero(s.class_valid), 400 - 40);
  // A prediction of wall on rows 0..9: the 40 ignored pixels do not count,
  // the 60 ceiling ones are false walls: IoU 100 / 160.
  SegmentationResult r;
  r.labels = cv::Mat(20, 20, CV_8UC1, cv::Scalar(kClassFloor));
  r.labels(cv::Rect(0, 0, 20, 10)) = kClassWall;
  FrameSegmentationScore f;
  score_classes(r, s, f);
  ASSERT_TRUE(f.wall_iou);
  EXPECT_DOUBLE_EQ(*f.wall_iou, 100.0 / 160.0);
  EXPECT_DOUBLE_EQ(*f.ceiling_iou, 0.0);
}
