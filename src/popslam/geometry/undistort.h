#pragma once
// Image undistortion for cameras with plumb-bob distortion (geometry/camera.h).
#include <opencv2/core/mat.hpp>

#include "popslam/geometry/camera.h"

namespace popslam {

/// The image as seen by camera.undistorted() (same K, no distortion): each
/// output pixel samples the input where camera.distort() sends its ray,
/// bilinearly, black outside the input. Recomputes the maps each call (no
/// cache, no state). Returns a copy when the camera has no distortion.
/// Throws InputError when the image is empty or its size differs from the
/// camera's, or the camera fails check().
cv::Mat undistort_image(const cv::Mat& image, const Camera& camera);

}  // namespace popslam
