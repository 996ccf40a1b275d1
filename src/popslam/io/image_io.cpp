#include "popslam/io/image_io.h"

#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "popslam/core/error.h"

namespace popslam {

namespace {

cv::Mat read_any(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw InputError(path, 0, "image file does not exist");
  cv::Mat m;
  try {
    m = cv::imread(path, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throw InputError(path, 0, std::string("cannot decode image: ") + e.what());
  }
  if (m.empty()) throw InputError(path, 0, "not a readable image");
  return m;
}

std::string type_name(const cv::Mat& m) {
  const int d = m.depth();
  const char* names[] = {"8U", "8S", "16U", "16S", "32S", "32F", "64F", "16F"};
  return std::to_string(m.channels()) + "-channel " + (d >= 0 && d < 8 ? names[d] : "?");
}

cv::Mat to_8bit(const cv::Mat& m, const std::string& path) {
  if (m.depth() == CV_8U) return m;
  if (m.depth() == CV_16U) {
    cv::Mat o;
    m.convertTo(o, CV_8U, 1.0 / 257.0);
    return o;
  }
  throw InputError(path, 0, "unsupported image type " + type_name(m));
}

}  // namespace

cv::Mat load_rgb(const std::string& path) {
  cv::Mat m = to_8bit(read_any(path), path);
  cv::Mat out;
  if (m.channels() == 1) cv::cvtColor(m, out, cv::COLOR_GRAY2BGR);
  else if (m.channels() == 4) cv::cvtColor(m, out, cv::COLOR_BGRA2BGR);
  else if (m.channels() == 3) out = m;
  else throw InputError(path, 0, "unsupported channel count " + std::to_string(m.channels()));
  return out;
}

cv::Mat load_gray(const std::string& path) {
  cv::Mat m = to_8bit(read_any(path), path);
  cv::Mat out;
  if (m.channels() == 3) cv::cvtColor(m, out, cv::COLOR_BGR2GRAY);
  else if (m.channels() == 4) cv::cvtColor(m, out, cv::COLOR_BGRA2GRAY);
  else if (m.channels() == 1) out = m;
  else throw InputError(path, 0, "unsupported channel count " + std::to_string(m.channels()));
  return out;
}

cv::Mat load_depth(const std::string& path, double scale) {
  if (!(scale > 0) || !std::isfinite(scale)) throw Error("load_depth: scale must be positive");
  const cv::Mat m = read_any(path);
  if (m.type() != CV_16UC1)
    throw InputError(path, 0, "depth must be a 16-bit single-channel PNG, got " + type_name(m));
  cv::Mat out;
  m.convertTo(out, CV_32F, 1.0 / scale);
  return out;
}

void write_depth_png(const std::string& path, const cv::Mat& depth_m, double scale) {
  if (depth_m.type() != CV_32FC1) throw Error("write_depth_png: depth must be CV_32FC1 metres");
  if (!(scale > 0) || !std::isfinite(scale)) throw Error("write_depth_png: scale must be positive");
  cv::Mat raw(depth_m.size(), CV_16UC1);
  for (int r = 0; r < depth_m.rows; ++r) {
    const float* s = depth_m.ptr<float>(r);
    uint16_t* d = raw.ptr<uint16_t>(r);
    for (int c = 0; c < depth_m.cols; ++c) {
      const double v = static_cast<double>(s[c]) * scale;
      // !(v > 0) also catches NaN; inf is no measurement either: missing.
      if (!(v > 0) || !std::isfinite(v)) d[c] = 0;
      else d[c] = static_cast<uint16_t>(std::min(65535.0, std::round(v)));
    }
  }
  bool ok = false;
  try {
    ok = cv::imwrite(path, raw);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) throw InputError(path, 0, "cannot write depth image");
}

cv::Mat load_mask(const std::string& path) {
  const cv::Mat m = read_any(path);
  if (m.depth() != CV_8U) throw InputError(path, 0, "mask must be an 8-bit image, got " + type_name(m));
  cv::Mat g;
  if (m.channels() == 1) g = m;
  else if (m.channels() == 3) cv::cvtColor(m, g, cv::COLOR_BGR2GRAY);
  else if (m.channels() == 4) cv::cvtColor(m, g, cv::COLOR_BGRA2GRAY);
  else throw InputError(path, 0, "unsupported channel count " + std::to_string(m.channels()));
  cv::Mat out;
  cv::compare(g, 0, out, cv::CMP_GT);  // 255 where non-zero
  return out;
}

}  // namespace popslam
