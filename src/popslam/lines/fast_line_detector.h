#pragma once
// FLD, the Fast Line Detector of Lee et al. ("Outdoor place recognition in
// urban environments using straight lines", ICRA 2014), written here: Canny
// edges are walked into pixel chains, and each chain is cut into straight
// runs by growing a least-squares line while the next pixel stays within a
// distance of it.
//
// It gives the segments of OpenCV's ximgproc::FastLineDetector, to the bit,
// order and orientation included (every image of the corridor samples, TUM
// cabinet, ICL kt3 and synthetic loop60, docs/lines.md; test_line_detector
// checks real, noise and tiny images), so that everything tuned on that
// detector keeps its figures. It runs in under half the time: ximgproc
// spends three quarters of its time outside Canny, on small cv::Mat
// products and allocations and a cv::fitLine for every run it starts and
// every pixel it rejects, where this keeps five running sums (bench_lines).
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
