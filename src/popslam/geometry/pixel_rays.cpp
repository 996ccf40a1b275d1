#include "popslam/geometry/pixel_rays.h"

#include <string>

#include "popslam/core/error.h"

namespace popslam {

PixelRays::PixelRays(const Camera& cam) : w_(cam.width()), rays_(static_cast<std::size_t>(cam.width()) * cam.height()) {
  for (int v = 0; v < cam.height(); ++v)
    for (int u = 0; u < w_; ++u) rays_[static_cast<std::size_t>(v) * w_ + u] = cam.ray(Eigen::Vector2d(u, v));
}

void require_metric_depth(const cv::Mat& depth, const Camera& cam, const char* who) {
  if (depth.type() != CV_32FC1) throw Error(std::string(who) + ": depth must be CV_32FC1 metres");
  if (depth.cols != cam.width() || depth.rows != cam.height())
    throw Error(std::string(who) + ": depth size differs from the camera's");
  if (!(cam.fy() > 0)) throw Error(std::string(who) + ": needs the standard camera (fy > 0), see to_standard_convention");
}

}  // namespace popslam
