#include "popslam/geometry/undistort.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "popslam/core/error.h"

namespace popslam {

cv::Mat undistort_image(const cv::Mat& image, const Camera& camera) {
  camera.check("undistort_image");
  if (image.empty()) throw InputError("undistort_image", 0, "empty image");
  if (image.cols != camera.width() || image.rows != camera.height())
    throw InputError("undistort_image", 0,
                     "image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                         " but the camera is " + std::to_string(camera.width()) + "x" +
                         std::to_string(camera.height()));
  if (camera.distortion().is_zero()) return image.clone();

  const Distortion& d = camera.distortion();
  const cv::Matx33d K(camera.fx(), 0, camera.cx(), 0, camera.fy(), camera.cy(), 0, 0, 1);
  const cv::Matx<double, 1, 5> D(d.k1, d.k2, d.p1, d.p2, d.k3);
  // New camera matrix = K: the output is exactly camera.undistorted().
  cv::Mat map_x, map_y;
  cv::initUndistortRectifyMap(K, D, cv::noArray(), K, image.size(), CV_32FC1, map_x, map_y);
  cv::Mat out;
  cv::remap(image, out, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(0));
  return out;
}

}  // namespace popslam
