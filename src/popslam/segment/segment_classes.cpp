#include "popslam/segment/segment_classes.h"

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "popslam/segment/ground_segmenter.h"

namespace popslam {

void segmentation_from_classes(const std::vector<cv::Mat>& probs, double threshold, SegmentationResult& r,
                               const cv::Mat& floor_mask) {
  CV_Assert(probs.size() == kNumSegmentClasses);
  const cv::Size size = probs[0].size();
  CV_Assert(floor_mask.empty() || (floor_mask.type() == CV_8UC1 && floor_mask.size() == size));
  r.probability = probs[kClassFloor];
  if (floor_mask.empty())
    cv::compare(r.probability, threshold, r.mask, cv::CMP_GT);
  else
    r.mask = floor_mask;
  // A floor mask is not always the argmax (a threshold, a fusion): the
  // labels follow the mask, the other classes compete for the rest.
  r.labels.create(size, CV_8UC1);
  for (int v = 0; v < size.height; ++v) {
    std::array<const float*, kNumSegmentClasses> p;
    for (int c = 0; c < kNumSegmentClasses; ++c) p[c] = probs[c].ptr<float>(v);
    const uchar* m = r.mask.ptr<uchar>(v);
    uchar* out = r.labels.ptr<uchar>(v);
    for (int u = 0; u < size.width; ++u) {
      int best = kClassOther;
      for (int c : {kClassWall, kClassCeiling})
        if (p[c][u] > p[best][u]) best = c;
      out[u] = static_cast<uchar>(m[u] ? kClassFloor : best);
    }
  }
  cv::merge(probs, r.class_probability);
  cv::compare(r.labels, kClassCeiling, r.ceiling_mask, cv::CMP_EQ);
  r.ok = true;
}

cv::Mat floor_possible_mask(const Camera& cam, const SE3& T_world_cam, cv::Size size, double margin_deg) {
  const double sx = static_cast<double>(size.width) / cam.width(), sy = static_cast<double>(size.height) / cam.height();
  const double fx = cam.fx() * sx, fy = cam.fy() * sy, cx = (cam.cx() + 0.5) * sx - 0.5, cy = (cam.cy() + 0.5) * sy - 0.5;
  const Eigen::Vector3d up = T_world_cam.rotation().transpose() * Eigen::Vector3d::UnitZ();
  const double s = std::sin(margin_deg * M_PI / 180.0);
  cv::Mat m(size, CV_8UC1);
  for (int v = 0; v < size.height; ++v) {
    const double y = (v - cy) / fy;
    uchar* out = m.ptr<uchar>(v);
    for (int u = 0; u < size.width; ++u) {
      const double x = (u - cx) / fx;
      const double dot = up.x() * x + up.y() * y + up.z();
      out[u] = dot <= s * std::sqrt(x * x + y * y + 1.0) ? 255 : 0;
    }
  }
  return m;
}

void remove_floor(std::vector<cv::Mat>& probs, const cv::Mat& possible) {
  CV_Assert(probs.size() == kNumSegmentClasses && possible.size() == probs[0].size());
  for (int v = 0; v < possible.rows; ++v) {
    const uchar* ok = possible.ptr<uchar>(v);
    float* f = probs[kClassFloor].ptr<float>(v);
    for (int u = 0; u < possible.cols; ++u) {
      if (ok[u] || f[u] == 0.f) continue;
      float rest = 0;
      for (int c = 0; c < kNumSegmentClasses; ++c)
        if (c != kClassFloor) rest += probs[c].ptr<float>(v)[u];
      if (rest > 1e-6f) {
        const float k = (rest + f[u]) / rest;
        for (int c = 0; c < kNumSegmentClasses; ++c)
          if (c != kClassFloor) probs[c].ptr<float>(v)[u] *= k;
      } else {
        probs[kClassOther].ptr<float>(v)[u] += f[u];
      }
      f[u] = 0.f;
    }
  }
}

}  // namespace popslam
