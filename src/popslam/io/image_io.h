#pragma once
// Image loading with errors that name the file. Depth follows TUM RGB-D:
// 16-bit single-channel PNG, metres = raw / scale (5000), raw 0 = no depth.
#include <opencv2/core.hpp>
#include <optional>
#include <string>

namespace popslam {

constexpr double kTumDepthScale = 5000.0;  // raw 16-bit units per metre

/// 8-bit BGR image (grey files are expanded). InputError if the file is
/// missing or is not a decodable image.
cv::Mat load_rgb(const std::string& path);
/// 8-bit single-channel image (colour files converted to grey).
cv::Mat load_gray(const std::string& path);
/// CV_32F depth in metres, 0 = missing. The file must be a 16-bit
/// single-channel image (InputError naming the file otherwise).
cv::Mat load_depth(const std::string& path, double scale = kTumDepthScale);
/// Writes CV_32F metres as 16-bit PNG round(m * scale); 0, negative, NaN and
/// inf become 0 (missing); values beyond 65535/scale clamp to 65535.
void write_depth_png(const std::string& path, const cv::Mat& depth_m, double scale = kTumDepthScale);
/// Binary ground mask, CV_8U 255 = ground, 0 = not (Pop-up SLAM label
/// format). The file must be 8-bit; any non-zero value counts as ground.
cv::Mat load_mask(const std::string& path);
/// Width and height from a PNG or JPEG file's header (nothing decoded);
/// nullopt for other formats or an unreadable header.
std::optional<cv::Size> image_file_size(const std::string& path);
/// False for a PNG without its IEND chunk or a JPEG without an end-of-image
/// marker after its first scan: a file cut short, which OpenCV decodes as
/// whole (the missing rows grey). True for complete files, other formats and
/// files that cannot be read (load_* report those).
bool image_file_complete(const std::string& path);
/// load_rgb of a file read once, empty where image_file_complete is false.
cv::Mat load_rgb_if_complete(const std::string& path);

}  // namespace popslam
