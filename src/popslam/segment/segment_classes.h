#pragma once
// The classes of a multi-class segmentation (SegmentationResult::labels) and
// the steps every multi-class backend shares: per-class probabilities at the
// network's resolution -> image resolution (class_upsampling.h) -> labels,
// floor mask and ceiling mask (segmentation_from_classes).
#include <opencv2/core.hpp>
#include <vector>

#include "popslam/geometry/camera.h"
#include "popslam/geometry/se3.h"

namespace popslam {

struct SegmentationResult;

/// Label values; also the channel order of class probabilities.
enum SegmentClass : unsigned char { kClassOther = 0, kClassFloor = 1, kClassWall = 2, kClassCeiling = 3 };
constexpr int kNumSegmentClasses = 4;

/// Fills mask (floor_mask when given, else floor probability > threshold),
/// labels (floor exactly where the mask is, elsewhere the most likely of
/// other / wall / ceiling, ties to the lower class), class_probability
/// (CV_32FC4), probability (the floor channel, unchanged) and ceiling_mask
/// (labels == ceiling) of r from kNumSegmentClasses CV_32F probabilities of
/// one size; sets r.ok. floor_mask (CV_8U of that size) is for a floor mask
/// made otherwise, e.g. the colour-model fusion of the learned backend.
void segmentation_from_classes(const std::vector<cv::Mat>& probs, double threshold, SegmentationResult& r,
                               const cv::Mat& floor_mask = cv::Mat());

/// CV_8U 255 where a pixel's ray is at most margin_deg above the horizon of
/// the floor plane (floor possible), 0 above: up_cam . ray / |ray| <=
/// sin(margin) with up_cam = R_world_cam^T e_z (z-up world). cam is scaled to
/// size when only the size differs; distortion is ignored (standard images).
cv::Mat floor_possible_mask(const Camera& cam, const SE3& T_world_cam, cv::Size size, double margin_deg);

/// Sets the floor probability to 0 where possible is 0 and gives its mass to
/// the other classes in proportion (all of it to "other" where they had none),
/// so that the probabilities still sum to 1.
void remove_floor(std::vector<cv::Mat>& probs, const cv::Mat& possible);

}  // namespace popslam
