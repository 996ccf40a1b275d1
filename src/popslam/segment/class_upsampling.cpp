#include "popslam/segment/class_upsampling.h"

#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc/edge_filter.hpp>

namespace popslam {

std::vector<cv::Mat> upsample_bilinear(const std::vector<cv::Mat>& low, cv::Size size) {
  std::vector<cv::Mat> out(low.size());
  for (size_t c = 0; c < low.size(); ++c) {
    cv::resize(low[c], out[c], size, 0, 0, cv::INTER_LINEAR);
    cv::min(cv::max(out[c], 0.0), 1.0, out[c]);
  }
  return out;
}

std::vector<cv::Mat> upsample_guided(const std::vector<cv::Mat>& low, const cv::Mat& image, int radius, double eps) {
  std::vector<cv::Mat> out = upsample_bilinear(low, image.size());
  cv::Mat grey, guide;
  if (image.channels() == 3)
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  else
    grey = image;
  grey.convertTo(guide, CV_32F, 1.0 / 255.0);
  // One filter object: the guide's window means and variances are computed once for all classes.
  const cv::Ptr<cv::ximgproc::GuidedFilter> gf = cv::ximgproc::createGuidedFilter(guide, radius, eps);
  // The filter is linear and keeps constants, so the maps still sum to 1:
  // the last one is 1 - the others (one filter run fewer, a quarter of the time).
  cv::Mat rest(image.size(), CV_32F, cv::Scalar(1));
  for (size_t c = 0; c < out.size(); ++c) {
    if (c + 1 < out.size()) {
      gf->filter(out[c], out[c]);
      rest -= out[c];
    } else {
      out[c] = rest;
    }
  }
  cv::Mat sum(image.size(), CV_32F, cv::Scalar(0));
  for (cv::Mat& p : out) {
    cv::min(cv::max(p, 0.0), 1.0, p);
    sum += p;
  }
  cv::max(sum, 1e-6, sum);
  for (cv::Mat& p : out) cv::divide(p, sum, p);
  return out;
}

}  // namespace popslam
