#include "popslam/segment/ceiling_segmentation.h"

#include <Eigen/Core>

namespace popslam {

SegmentationHints mirrored_hints(const SegmentationHints& h) {
  SegmentationHints m = h;
  if (h.camera) {
    const Camera& c = *h.camera;
    m.camera = Camera(c.fx(), c.fy(), c.cx(), c.height() - 1.0 - c.cy(), c.width(), c.height(), c.distortion());
  }
  if (h.T_world_cam) {
    const Eigen::Matrix3d M = Eigen::Vector3d(1, 1, -1).asDiagonal();
    const Eigen::Matrix3d S = Eigen::Vector3d(1, -1, 1).asDiagonal();
    const Eigen::Matrix3d R = M * h.T_world_cam->rotation() * S;
    m.T_world_cam = SE3(R, h.T_world_cam->translation());
  }
  return m;
}

SegmentationResult segment_ceiling(GroundSegmenter& floor, const cv::Mat& bgr, const SegmentationHints& hints) {
  if (bgr.empty()) return floor.segment(bgr, hints);  // the backend's own warning
  cv::Mat flipped;
  cv::flip(bgr, flipped, 0);
  SegmentationResult r = floor.segment(flipped, mirrored_hints(hints));
  if (r.ok) {
    for (cv::Mat* m : {&r.mask, &r.probability, &r.labels, &r.ceiling_mask, &r.class_probability})
      if (!m->empty()) cv::flip(*m, *m, 0);
  }
  return r;
}

}  // namespace popslam
