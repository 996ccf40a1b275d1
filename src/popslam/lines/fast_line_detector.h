#pragma once
// FLD, the Fast Line Detector of Lee et al. ("Outdoor place recognition in
// urban environments using straight lines", ICRA 2014), written here: Canny
// edges are walked into pixel chains, and each chain is cut into straight
// runs by growing a least-squares line while the next pixel stays within a
// distance of it.
//
// It gives the segments of OpenCV's ximgproc::FastLineDetector, to the bit
// (test_line_detector: every segment of the corridor samples and TUM cabinet
// keyframes), so that everything tuned on that detector keeps its figures.
// It runs in well under half the time: ximgproc spends three quarters of its
// time outside Canny, building small cv::Mat products and calling
// cv::fitLine once per pixel it tests, where this keeps five running sums
// (bench_lines, docs/lines.md).
#include <opencv2/core.hpp>

#include "popslam/lines/line_segment.h"

namespace popslam {

struct FastLineParams {
  double canny_low = 50.0, canny_high = 50.0;  // Canny hysteresis thresholds
  int canny_aperture = 3;                      // Sobel aperture: 3, 5 or 7
  int min_length = 10;                         // a run spans more pixels than this, and a segment is this long
  double tolerance_px = 1.414;                 // max distance of a run's pixels from its line
};

/// Segments of an 8-bit single-channel image in pixel coordinates (pixel
/// centres at integers), in the order their chains are met in a raster scan.
/// Deterministic; an image smaller than 3x3 gives none; another type throws
/// popslam::Error. As ximgproc, drops segments with both ends within 5 px of
/// the same image border.
LineSegments detect_fast_lines(const cv::Mat& gray, const FastLineParams& p);

}  // namespace popslam
