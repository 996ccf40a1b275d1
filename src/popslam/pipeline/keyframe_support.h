#pragma once
// Which map landmark each pixel of a keyframe showed (its own pop-up labels,
// run-length encoded: ~a few kB per keyframe instead of a 600 kB index image)
// and the depth/labels of those pixels on the optimised landmark planes at
// the final pose. The map's convex-hull extents overlap and over-grow once
// poses drift (a hull spans every observation); a keyframe's own support
// keeps each plane where the image showed it.
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "popslam/geometry/camera.h"
#include "popslam/geometry/se3.h"
#include "popslam/mapping/landmark_map.h"
#include "popslam/popup/plane_render.h"

namespace popslam {

struct KeyframeSupport {
  struct Run {
    std::uint16_t v, u0, length;
    std::int32_t landmark;
  };
  int rows = 0, cols = 0;
  std::vector<Run> runs;
};

/// Runs of equal landmark id per row of index (CV_16S, values index into
/// landmark_of; -1 or an index mapping to -1 = no landmark).
KeyframeSupport encode_support(const cv::Mat& index, const std::vector<int>& landmark_of);

/// Depth (camera z, 0 = none), labels and plane_index (landmark id) of the
/// support's pixels on the landmarks' planes at T_world_cam; pixels whose ray
/// misses the plane within (near_clip, max_depth] stay empty.
PlaneRender render_support(const Camera& cam, const SE3& T_world_cam, const std::vector<Landmark>& landmarks,
                           const KeyframeSupport& support, double max_depth, double near_clip);

}  // namespace popslam
