#include "popslam/segment/colour_oracle.h"

#include <opencv2/imgproc.hpp>

#include <vector>

#include "popslam/core/error.h"

namespace popslam {

cv::Mat oracle_labels(const cv::Mat& gt, const cv::Mat& valid) {
  if (gt.type() != CV_8UC1 || (!valid.empty() && (valid.type() != CV_8UC1 || valid.size() != gt.size())))
    throw Error("oracle_labels: gt and valid must be CV_8U masks of one size");
  cv::Mat out(gt.size(), CV_8UC1, cv::Scalar(0));
  out.setTo(255, gt > 127);
  if (!valid.empty()) out.setTo(128, valid <= 127);
  return out;
}

cv::Mat colour_oracle_mask(const cv::Mat& bgr, const cv::Mat& labels, int bins) {
  if (bins < 2 || bins > 64) throw Error("colour_oracle_mask: bins must be in [2, 64]");
  if (bgr.empty() || bgr.depth() != CV_8U || (bgr.channels() != 3 && bgr.channels() != 1))
    throw Error("colour_oracle_mask: image must be 8-bit grey or BGR");
  if (labels.type() != CV_8UC1 || labels.size() != bgr.size())
    throw Error("colour_oracle_mask: labels must be CV_8U of the image's size");
  cv::Mat colour, blurred, lab;
  if (bgr.channels() == 1)
    cv::cvtColor(bgr, colour, cv::COLOR_GRAY2BGR);
  else
    colour = bgr;
  cv::GaussianBlur(colour, blurred, {5, 5}, 0);
  cv::cvtColor(blurred, lab, cv::COLOR_BGR2Lab);
  const auto bin_of = [bins](const cv::Vec3b& p) {
    return ((p[0] * bins / 256) * bins + p[1] * bins / 256) * bins + p[2] * bins / 256;
  };
  // Each pixel's bin, once: the histograms and the labelling both read it.
  std::vector<int> bin(lab.total());
  std::vector<long> ground(static_cast<size_t>(bins) * bins * bins, 0), other(ground.size(), 0);
  for (int v = 0; v < lab.rows; ++v)
    for (int u = 0; u < lab.cols; ++u) {
      const int k = bin[static_cast<size_t>(v) * lab.cols + u] = bin_of(lab.at<cv::Vec3b>(v, u));
      const uchar l = labels.at<uchar>(v, u);
      if (l == 255) ++ground[k];
      if (l == 0) ++other[k];
    }
  cv::Mat out(bgr.size(), CV_8UC1, cv::Scalar(0));
  for (int v = 0; v < lab.rows; ++v)
    for (int u = 0; u < lab.cols; ++u) {
      const int k = bin[static_cast<size_t>(v) * lab.cols + u];
      if (ground[k] > other[k]) out.at<uchar>(v, u) = 255;
    }
  return out;
}

}  // namespace popslam
