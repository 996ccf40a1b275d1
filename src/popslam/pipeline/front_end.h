#pragma once
// The single-image front end of each keyframe (Pop-up SLAM Sec. III): line
// segments first (the vanishing points need them before the pose), then, at
// the predicted pose, the ground mask (Sec. III-A), the ground-wall edges
// (Sec. III-B) and the pop-up plane model (Sec. III-C).
#include <memory>

#include <opencv2/core.hpp>

#include "popslam/geometry/camera.h"
#include "popslam/lines/edge_selection.h"
#include "popslam/lines/line_segment.h"
#include "popslam/pipeline/frame_input.h"
#include "popslam/pipeline/slam_options.h"
#include "popslam/popup/popup_model.h"
#include "popslam/segment/ground_segmenter.h"

namespace popslam {

/// A frame's colour image (a grey one expanded) and its grey version.
struct FrameImages {
  cv::Mat bgr, gray;
};
/// Throws popslam::Error for an image that is neither 8-bit BGR nor grey.
FrameImages frame_images(const FrameInput& f);

/// The pop-up of one keyframe at its predicted pose.
struct FrontEndResult {
  cv::Mat mask;  // CV_8U 255 = ground; empty without ground
  EdgeSelection edges;
  PopupModel model;
  std::size_t warnings = 0;  // pop-up warnings (logged at debug level)
  double ms_segmentation = 0, ms_edges = 0, ms_popup = 0;
};

class FrontEnd {
 public:
  FrontEnd(const Camera& cam, const SlamOptions& opt);

  LineSegments detect_lines(const cv::Mat& gray) const;
  /// Ground mask (the frame's own when given and use_masks_when_given, else
  /// the segmenter's with the prediction's horizon), edges and pop-up at T_pred.
  FrontEndResult pop_up(int k, const FrameInput& f, const FrameImages& img, const LineSegments& lines, const SE3& T_pred);
  /// The fraction of the image the ground mask covers at pose T (the same
  /// mask as pop_up's).
  double floor_fraction(const FrameInput& f, const FrameImages& img, const SE3& T);

 private:
  cv::Mat ground_mask(const FrameInput& f, const FrameImages& img, const SE3& T);

  Camera cam_;
  const SlamOptions& opt_;
  std::unique_ptr<GroundSegmenter> segmenter_;
  // The SLAM's pop-up: walls are not snapped to the Manhattan frame (the
  // SLAM keeps the edge normals; snapping moved the ATE both ways).
  PopupOptions popup_;
};

}  // namespace popslam
