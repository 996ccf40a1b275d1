#include "popslam/pipeline/front_end.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <opencv2/imgproc.hpp>

#include "popslam/core/error.h"
#include "popslam/core/timing.h"
#include "popslam/lines/line_detector.h"
#include "popslam/popup/popup.h"

namespace popslam {

FrameImages frame_images(const FrameInput& f) {
  FrameImages img{f.rgb, cv::Mat()};
  if (img.bgr.empty()) return img;
  if (img.bgr.type() == CV_8UC1) {
    img.gray = img.bgr;
    cv::cvtColor(img.gray, img.bgr, cv::COLOR_GRAY2BGR);
  } else if (img.bgr.type() == CV_8UC3) {
    cv::cvtColor(img.bgr, img.gray, cv::COLOR_BGR2GRAY);
  } else {
    throw Error("SlamSystem::process: frame " + f.stem + ": the image must be 8-bit BGR or grey");
  }
  return img;
}

FrontEnd::FrontEnd(const Camera& cam, const SlamOptions& opt)
    : cam_(cam), opt_(opt), segmenter_(make_ground_segmenter(opt.segment)), popup_(opt.popup) {
  popup_.snap_walls_to_manhattan = false;
}

LineSegments FrontEnd::detect_lines(const cv::Mat& gray) const {
  return gray.empty() ? LineSegments{} : popslam::detect_lines(gray, opt_.lines);
}

cv::Mat FrontEnd::ground_mask(const FrameInput& f, const FrameImages& img, const SE3& T) {
  if (opt_.use_masks_when_given && !f.ground_mask.empty()) return f.ground_mask;
  if (img.bgr.empty()) return {};
  SegmentationHints hints;
  hints.camera = cam_;
  hints.T_world_cam = T;
  hints.stem = f.stem;
  hints.timestamp = f.timestamp;
  SegmentationResult seg = segmenter_->segment(img.bgr, hints);
  return seg.ok ? seg.mask : cv::Mat();
}

double FrontEnd::floor_fraction(const FrameInput& f, const FrameImages& img, const SE3& T) {
  const cv::Mat mask = ground_mask(f, img, T);
  return mask.empty() ? 0.0 : cv::countNonZero(mask) / static_cast<double>(mask.total());
}

FrontEndResult FrontEnd::pop_up(int k, const FrameInput& f, const FrameImages& img, const LineSegments& lines,
                                const SE3& T_pred) {
  FrontEndResult r;
  // Ground mask (the prediction gives the segmenter the horizon).
  auto t0 = std::chrono::steady_clock::now();
  r.mask = ground_mask(f, img, T_pred);
  // No ground pixel: no ground-wall boundary, nothing to pop up.
  if (!r.mask.empty() && cv::countNonZero(r.mask) == 0) r.mask.release();
  r.ms_segmentation = ms_since(t0);

  // Ground-wall edges.
  t0 = std::chrono::steady_clock::now();
  const Eigen::Vector3d vvp = vertical_vanishing_point(cam_, T_pred);
  if (!r.mask.empty()) r.edges = select_ground_edges(lines, r.mask, opt_.edges, &vvp);
  r.ms_edges = ms_since(t0);

  // Pop-up at the predicted pose; the image lines cut walls at object tops
  // (a cabinet face is not a wall up to the ceiling hiding what is behind it).
  t0 = std::chrono::steady_clock::now();
  if (!r.mask.empty()) r.model = popslam::pop_up(cam_, T_pred, r.edges.edges, r.mask, popup_, lines);
  for (const std::string& w : r.model.warnings) spdlog::debug("kf {} pop-up: {}", k, w);
  r.warnings = r.model.warnings.size();
  r.ms_popup = ms_since(t0);
  return r;
}

}  // namespace popslam
