#include "popslam/core/option_checks.h"
#include "popslam/lines/line_detector.h"

#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc/fast_line_detector.hpp>

#include "popslam/core/error.h"
#include "popslam/lines/fast_line_detector.h"

namespace popslam {

void LineDetectorOptions::check() const {
  if (!(border_margin >= 0) || !(min_length >= 0) || !(equalize_below >= 0))
    throw Error("lines: border_margin, min_length and equalize_below must be >= 0");
  if (fld_length_threshold < 0 || !(fld_distance_threshold > 0))
    throw Error("lines: fld_length_threshold must be >= 0 and fld_distance_threshold > 0");
  if (fld_canny_aperture != 0 && fld_canny_aperture != 3 && fld_canny_aperture != 5 &&
      fld_canny_aperture != 7)
    throw Error("lines.fld_canny_aperture must be 0, 3, 5 or 7");
  require_each("lines", {{"fld_canny_th1", fld_canny_th1}, {"fld_canny_th2", fld_canny_th2}},
               [](double t) { return t >= 0; }, ">= 0");  // Canny's hysteresis thresholds are gradient magnitudes
  if (method == LineMethod::kFld && fld_do_merge)
    throw Error("lines.fld_do_merge is for fld_ximgproc only (fld does not merge)");
  if (method == LineMethod::kFld && fld_canny_aperture == 0)
    throw Error("lines.fld_canny_aperture 0 (the image is an edge map) is for fld_ximgproc only; fld takes 3, 5 or 7");
}

namespace {

// Both endpoints within margin of the same border: the segment runs along
// the image frame.
bool hugs_border(const LineSegment& s, int w, int h, double m) {
  const auto near = [&](auto f) { return f(s.p0) && f(s.p1); };
  return near([&](const Eigen::Vector2d& p) { return p.x() < m; }) ||
         near([&](const Eigen::Vector2d& p) { return p.x() > w - 1 - m; }) ||
         near([&](const Eigen::Vector2d& p) { return p.y() < m; }) ||
         near([&](const Eigen::Vector2d& p) { return p.y() > h - 1 - m; });
}

}  // namespace

LineSegments detect_lines(const cv::Mat& image, const LineDetectorOptions& opt, const cv::Rect& roi_in) {
  opt.check();
  if (image.empty()) return {};
  if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3))
    throw Error("detect_lines: expected an 8-bit grey or BGR image");
  cv::Mat gray;
  if (image.channels() == 3)
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  else
    gray = image;
  if (opt.equalize_below > 0 && cv::mean(gray)[0] < opt.equalize_below) {
    cv::Mat eq;
    cv::equalizeHist(gray, eq);
    gray = eq;
  }

  cv::Rect roi(0, 0, gray.cols, gray.rows);
  if (roi_in.area() > 0) roi &= roi_in;
  if (roi.width < 2 || roi.height < 2) return {};
  // FLD drops every segment with both ends within 5 px of one border, so an
  // image under 6 px in a dimension has none (and ximgproc's would throw).
  if (opt.method != LineMethod::kLsd && (roi.width < 6 || roi.height < 6)) return {};
  const cv::Mat sub = gray(roi);
  std::vector<cv::Vec4f> raw;
  if (opt.method == LineMethod::kLsd) {
    // Created per call: the detector is cheap to build and not thread-safe.
    cv::Ptr<cv::LineSegmentDetector> lsd = cv::createLineSegmentDetector(
        opt.lsd_refine == LsdRefine::kAdv   ? cv::LSD_REFINE_ADV
        : opt.lsd_refine == LsdRefine::kStd ? cv::LSD_REFINE_STD
                                            : cv::LSD_REFINE_NONE);
    lsd->detect(sub, raw);
  } else if (opt.method == LineMethod::kFld) {
    const FastLineParams fp{opt.fld_canny_th1, opt.fld_canny_th2, opt.fld_canny_aperture, opt.fld_length_threshold,
                            opt.fld_distance_threshold};
    for (const LineSegment& s : detect_fast_lines(sub, fp))
      raw.emplace_back(float(s.p0.x()), float(s.p0.y()), float(s.p1.x()), float(s.p1.y()));
  } else {
    cv::Ptr<cv::ximgproc::FastLineDetector> fld = cv::ximgproc::createFastLineDetector(
        opt.fld_length_threshold, static_cast<float>(opt.fld_distance_threshold),
        opt.fld_canny_th1, opt.fld_canny_th2, opt.fld_canny_aperture, opt.fld_do_merge);
    fld->detect(sub, raw);
  }

  LineSegments out;
  out.reserve(raw.size());
  for (const cv::Vec4f& r : raw) {
    LineSegment s{{r[0] + roi.x, r[1] + roi.y}, {r[2] + roi.x, r[3] + roi.y}};
    if (!s.p0.allFinite() || !s.p1.allFinite()) continue;
    if (s.length() < opt.min_length || s.length() <= 0) continue;
    if (hugs_border(s, gray.cols, gray.rows, opt.border_margin)) continue;
    out.push_back(s);
  }
  return out;
}

}  // namespace popslam
