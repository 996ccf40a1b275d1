#pragma once
// A frame handed to the SLAM (value in).
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "popslam/geometry/se3.h"

namespace popslam {

/// One keyframe handed to the system (value in).
struct FrameInput {
  double timestamp = 0;
  std::string stem;          // rgb file name without extension (output names)
  cv::Mat rgb;               // 8-bit BGR
  cv::Mat ground_mask;       // optional CV_8U 255 = ground (masks backend)
  std::optional<SE3> T_world_cam_gt;  // start.from = gt on the first keyframe; SlamStats::motion_error_vs_gt; debug logs
  std::optional<SE3> T_odom_cam;      // odometry.source = file: this frame's pose in the odometry's own world frame
};

}  // namespace popslam
