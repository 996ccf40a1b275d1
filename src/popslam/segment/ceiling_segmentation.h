#pragma once
// Ceiling segmentation by the floor segmenter on the image turned upside
// down: a training-free floor method (region grown from the image bottom,
// bounded by the horizon) finds the ceiling, a region grown from the top,
// bounded by the same horizon. The camera and pose are mirrored to match
// (rows v -> rows - 1 - v, world z -> -z), so the horizon is where it was.
#include <opencv2/core.hpp>

#include "popslam/segment/ground_segmenter.h"

namespace popslam {

/// Hints for the upside-down image: cy -> rows - 1 - cy, and the rotation
/// M R S (M = diag(1, 1, -1) in the world, S = diag(1, -1, 1) in the
/// camera), a proper rotation whose "floor" is the ceiling. The height is
/// kept (the horizon does not depend on it).
SegmentationHints mirrored_hints(const SegmentationHints& hints);

/// Ceiling mask (255 = ceiling) of a BGR image by `floor` (a backend that
/// reads the image, e.g. classical; a mask folder would return floor masks).
SegmentationResult segment_ceiling(GroundSegmenter& floor, const cv::Mat& bgr, const SegmentationHints& hints = {});

}  // namespace popslam
