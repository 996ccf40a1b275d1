#include "popslam/report/keyframe_thumbnails.h"

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "popslam/geometry/plane_label.h"
#include "popslam/io/image_io.h"
#include "popslam/report/base64.h"

namespace popslam {
namespace {

cv::Mat shrink(const cv::Mat& img, int width, int interpolation) {
  if (img.empty() || img.cols <= width) return img;
  const int h = std::max(1, static_cast<int>(std::lround(static_cast<double>(img.rows) * width / img.cols)));
  cv::Mat out;
  cv::resize(img, out, cv::Size(width, h), 0, 0, interpolation);
  return out;
}

std::string jpeg_base64(const cv::Mat& bgr, int quality) {
  if (bgr.empty()) return {};
  std::vector<uchar> buf;
  cv::imencode(".jpg", bgr, buf, {cv::IMWRITE_JPEG_QUALITY, quality});
  return base64_encode(buf.data(), buf.size());
}

// Label colours (geometry/plane_label.h), half over the image where there is
// one; unlabelled pixels keep the image (or stay black).
cv::Mat label_overlay(const cv::Mat& labels, const cv::Mat& bgr) {
  cv::Mat out = bgr.empty() ? cv::Mat(labels.size(), CV_8UC3, cv::Scalar::all(0)) : bgr.clone();
  for (int y = 0; y < labels.rows; ++y)
    for (int x = 0; x < labels.cols; ++x) {
      const auto l = labels.at<std::uint8_t>(y, x);
      if (l == 0) continue;
      const cv::Vec3b c = label_color(static_cast<PlaneLabel>(l));
      cv::Vec3b& o = out.at<cv::Vec3b>(y, x);
      o = bgr.empty() ? c : cv::Vec3b((o[0] + c[0]) / 2, (o[1] + c[1]) / 2, (o[2] + c[2]) / 2);
    }
  return out;
}

cv::Mat depth_colour(const cv::Mat& depth_m, double max_m) {
  cv::Mat u8;
  depth_m.convertTo(u8, CV_8U, 255.0 / max_m);
  cv::Mat out;
  cv::applyColorMap(u8, out, cv::COLORMAP_TURBO);
  out.setTo(cv::Scalar::all(0), depth_m <= 0);  // no depth: black
  return out;
}

}  // namespace

std::vector<int> thumbnail_keyframes(int n, int max_keyframes) {
  std::vector<int> ks;
  if (n <= 0 || max_keyframes <= 0) return ks;
  if (n <= max_keyframes) {
    for (int k = 0; k < n; ++k) ks.push_back(k);
    return ks;
  }
  for (int i = 0; i < max_keyframes; ++i) {
    const int k = max_keyframes == 1 ? 0 : static_cast<int>(std::lround(static_cast<double>(i) * (n - 1) / (max_keyframes - 1)));
    if (ks.empty() || ks.back() != k) ks.push_back(k);
  }
  return ks;
}

std::map<int, KeyframeThumbnail> keyframe_thumbnails(const std::string& run_dir, const std::vector<std::string>& stems,
                                                     const std::vector<std::string>& rgb_paths,
                                                     const ThumbnailOptions& opt) {
  namespace fs = std::filesystem;
  std::map<int, KeyframeThumbnail> out;
  for (const int k : thumbnail_keyframes(static_cast<int>(stems.size()), opt.max_keyframes)) {
    const auto ku = static_cast<std::size_t>(k);
    cv::Mat rgb;
    if (ku < rgb_paths.size() && !rgb_paths[ku].empty()) rgb = cv::imread(rgb_paths[ku], cv::IMREAD_COLOR);
    const fs::path labels_path = fs::path(run_dir) / "labels" / (stems[ku] + ".png");
    const fs::path depth_path = fs::path(run_dir) / "depth" / (stems[ku] + ".png");
    cv::Mat labels = fs::exists(labels_path) ? cv::imread(labels_path.string(), cv::IMREAD_UNCHANGED) : cv::Mat();
    if (!labels.empty() && labels.type() != CV_8U) labels = cv::Mat();
    cv::Mat depth;
    if (fs::exists(depth_path)) {
      const cv::Mat raw = cv::imread(depth_path.string(), cv::IMREAD_UNCHANGED);
      if (raw.type() == CV_16U) raw.convertTo(depth, CV_32F, 1.0 / kTumDepthScale);
    }
    // Labels and depth at the image's size before shrinking (nearest: labels
    // are classes, depth has holes).
    const cv::Mat rgb_small = shrink(rgb, opt.width, cv::INTER_AREA);
    KeyframeThumbnail t;
    t.rgb = jpeg_base64(rgb_small, opt.jpeg_quality);
    if (!labels.empty()) {
      cv::Mat l = shrink(labels, opt.width, cv::INTER_NEAREST);
      const cv::Mat under = rgb_small.size() == l.size() ? rgb_small : cv::Mat();
      t.labels = jpeg_base64(label_overlay(l, under), opt.jpeg_quality);
    }
    if (!depth.empty()) t.depth = jpeg_base64(depth_colour(shrink(depth, opt.width, cv::INTER_NEAREST), opt.depth_max_m), opt.jpeg_quality);
    if (!t.rgb.empty() || !t.labels.empty() || !t.depth.empty()) out.emplace(k, std::move(t));
  }
  return out;
}

}  // namespace popslam
