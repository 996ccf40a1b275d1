#pragma once
// Back-projecting a whole depth image: the camera ray of every pixel,
// computed once (distortion-aware), and the check that a depth image fits
// the camera.
#include <Eigen/Core>
#include <cstddef>
#include <opencv2/core.hpp>
#include <vector>

#include "popslam/geometry/camera.h"

namespace popslam {

/// Pixel -> camera point with the ray of every pixel cached.
class PixelRays {
 public:
  explicit PixelRays(const Camera& cam);
  /// Camera point of pixel (u, v) at depth z (camera z coordinate).
  Eigen::Vector3d at(int u, int v, double z) const { return rays_[static_cast<std::size_t>(v) * w_ + u] * z; }

 private:
  int w_;
  std::vector<Eigen::Vector3d> rays_;
};

/// Throws popslam::Error naming who unless depth is CV_32FC1 metres of the
/// camera's size and the camera is the standard one (fy > 0, see
/// to_standard_convention in io/sequence.h).
void require_metric_depth(const cv::Mat& depth, const Camera& cam, const char* who);

}  // namespace popslam
