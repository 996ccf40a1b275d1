#pragma once
// Class probabilities of a network (at its output resolution) brought back to
// the image resolution. Bilinear interpolation blurs every class boundary
// over about one network pixel (4 image pixels for 160x120 -> 640x480), so a
// floor-wall edge, where pop-up planes hinge, lands up to that far off.
// Guided upsampling (He et al., "Guided Image Filtering", PAMI 2013) fits,
// in each (2 radius + 1)^2 window, the bilinear probability as an affine
// function of the full-resolution grey image: where the image has an edge the
// probability steps with it; eps (grey units in [0, 1], squared) sets how
// strong an edge must be to be followed (flat regions are only smoothed).
#include <opencv2/core.hpp>
#include <vector>

namespace popslam {

/// Each CV_32F map resized to size (bilinear, as the onnx backend always did).
std::vector<cv::Mat> upsample_bilinear(const std::vector<cv::Mat>& low, cv::Size size);

/// Bilinear, then each map guided-filtered (cv::ximgproc) with the grey image
/// of `image` (BGR or grey 8-bit, the target size) as guide; clipped to
/// [0, 1] and renormalised to sum 1 per pixel. The maps must sum to 1 per
/// pixel (class probabilities): the filter is linear, so they still do, and
/// the last map is computed as 1 - the others.
std::vector<cv::Mat> upsample_guided(const std::vector<cv::Mat>& low, const cv::Mat& image, int radius, double eps);

}  // namespace popslam
