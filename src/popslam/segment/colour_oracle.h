#pragma once
// Oracles for judging a segmentation model rather than its seeds: what a
// model could reach on an image if it knew that image's own labels.
// Evaluation only (they need the ground truth): `popslam eval-segment --seg
// colour-oracle | classical-oracle`.
#include <opencv2/core.hpp>

namespace popslam {

/// Labels for the oracles: 255 ground (gt > 127 and valid), 0 other (valid,
/// not ground), 128 unknown (not valid). valid empty = every pixel.
cv::Mat oracle_labels(const cv::Mat& gt, const cv::Mat& valid = {});

/// The best per-pixel colour classifier the image allows: the image is
/// blurred (5x5 Gaussian, so that rendering or sensor noise does not spread
/// one surface over many bins), each pixel falls in one of bins^3 Lab bins
/// over the full 8-bit range, and a bin is ground when more of its labelled
/// pixels are ground than other. Finer bins fit the image's own labels
/// more closely (64, the default, is the most optimistic). No per-pixel
/// colour model beats it on that image's labelled pixels at its bins;
/// spatial reasoning (the classical DP) can.
/// Returns CV_8U, 255 = ground. Throws Error for bins outside [2, 64] or a
/// bgr / labels mismatch.
cv::Mat colour_oracle_mask(const cv::Mat& bgr, const cv::Mat& labels, int bins = 64);

}  // namespace popslam
