#pragma once
// Line segment detection for the ground-wall boundary (Pop-up SLAM Sec. III-B,
// "we first extract all the line segments using LSD [von Gioi 2008]").
//
// Three detectors, selected by LineDetectorOptions::method:
//  - "fld": the Fast Line Detector written here (fast_line_detector.h), the
//    segments of ximgproc's to the bit in under half its time;
//  - "fld_ximgproc": cv::ximgproc::createFastLineDetector itself (also
//    offers fld_do_merge and an edge-map input);
//  - "lsd": cv::createLineSegmentDetector (OpenCV defaults; refinement
//    selectable, LSD_REFINE_ADV in the original release), 10x slower.
// Dark images (mean < equalize_below) are histogram-equalised first, as the
// original code does. Segments with both endpoints within border_margin of
// the same image border are dropped (they trace the image frame, not walls).
#include <array>
#include <opencv2/core.hpp>

#include "popslam/core/enum_names.h"
#include "popslam/lines/line_segment.h"

namespace popslam {

/// Which detector detect_lines runs (see above).
enum class LineMethod { kFld, kFldXimgproc, kLsd };
constexpr std::array<EnumName<LineMethod>, 3> enum_names(LineMethod) {
  return {{{"fld", LineMethod::kFld}, {"fld_ximgproc", LineMethod::kFldXimgproc}, {"lsd", LineMethod::kLsd}}};
}

/// LSD's refinement (cv::LSD_REFINE_*).
enum class LsdRefine { kNone, kStd, kAdv };
constexpr std::array<EnumName<LsdRefine>, 3> enum_names(LsdRefine) {
  return {{{"none", LsdRefine::kNone}, {"std", LsdRefine::kStd}, {"adv", LsdRefine::kAdv}}};
}

struct LineDetectorOptions {
  LineMethod method = LineMethod::kFld;  // 10x faster than lsd at similar quality (bench_lines)
  LsdRefine lsd_refine = LsdRefine::kStd;  // adv misses long low-contrast lines (corridor rgb_0185)
  double border_margin = 10.0;
  double min_length = 0.0;
  double equalize_below = 90.0;
  int fld_length_threshold = 10;
  double fld_distance_threshold = 1.414;
  double fld_canny_th1 = 50.0;
  double fld_canny_th2 = 50.0;
  int fld_canny_aperture = 3;
  bool fld_do_merge = false;

  template <class V>
  void visit(V& v) {
    v("method", method, "line detector: fld (Fast Line Detector, fast_line_detector.h) | fld_ximgproc (OpenCV's, same segments, slower) | lsd (OpenCV LSD)");
    v("lsd_refine", lsd_refine, "LSD refinement: none | std | adv (LSD_REFINE_*; the original release used adv)");
    v("border_margin", border_margin, "drop segments with both endpoints within this distance of the same image border [px]");
    v("min_length", min_length, "drop segments shorter than this [px] (0 = keep all)");
    v("equalize_below", equalize_below, "histogram-equalise grey images whose mean intensity is below this [0..255] (0 = never)");
    v("fld_length_threshold", fld_length_threshold, "FLD: minimum segment length [px]");
    v("fld_distance_threshold", fld_distance_threshold, "FLD: max point-to-line distance when fitting [px]");
    v("fld_canny_th1", fld_canny_th1, "FLD: first Canny hysteresis threshold");
    v("fld_canny_th2", fld_canny_th2, "FLD: second Canny hysteresis threshold");
    v("fld_canny_aperture", fld_canny_aperture, "FLD: Canny Sobel aperture (3, 5 or 7; fld_ximgproc also 0 = the image is an edge map)");
    v("fld_do_merge", fld_do_merge, "fld_ximgproc only: merge collinear segments");
  }
  /// Throws popslam::Error on an out-of-range value.
  void check() const;
};

/// Detects line segments in an 8-bit image (grey, or BGR converted to grey).
/// An empty image or one without lines gives an empty list (never throws for
/// image content); throws popslam::Error for an unsupported image type.
/// With a non-empty roi, only image(roi) is searched (e.g. the band around
/// the ground boundary, see boundary_roi() in edge_selection.h); segments are
/// returned in full-image coordinates and the border filter still refers to
/// the full image.
LineSegments detect_lines(const cv::Mat& image, const LineDetectorOptions& opt = {}, const cv::Rect& roi = {});

}  // namespace popslam
