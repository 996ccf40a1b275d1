#include "popslam/io/video.h"

#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "popslam/core/error.h"

namespace popslam {

namespace {

std::unique_ptr<cv::VideoCapture> open_video(const std::string& file) {
  if (!std::filesystem::is_regular_file(file)) throw InputError(file, 0, "video file does not exist");
  auto cap = std::make_unique<cv::VideoCapture>();
  try {
    // The FFmpeg backend only: the others read image name patterns or devices.
    cap->open(file, cv::CAP_FFMPEG);
  } catch (const cv::Exception& e) {
    throw InputError(file, 0, std::string("cannot open as a video: ") + e.what());
  }
  if (!cap->isOpened()) throw InputError(file, 0, "cannot open as a video (OpenCV's FFmpeg backend does not read it)");
  return cap;
}

// Grabs the next frame that decodes; failed = the failures before it. false
// at the end (kVideoEndFailures failures in a row).
bool grab_next(cv::VideoCapture& cap, int& failed) {
  for (failed = 0; failed < kVideoEndFailures; ++failed)
    if (cap.grab()) return true;
  return false;
}

}  // namespace

VideoInfo probe_video(const std::string& file) {
  const auto cap = open_video(file);
  VideoInfo v;
  v.width = static_cast<int>(cap->get(cv::CAP_PROP_FRAME_WIDTH));
  v.height = static_cast<int>(cap->get(cv::CAP_PROP_FRAME_HEIGHT));
  const double listed = cap->get(cv::CAP_PROP_FRAME_COUNT);
  v.listed = listed > 0 && listed < 1e9 ? static_cast<int>(listed) : 0;
  const double fps = cap->get(cv::CAP_PROP_FPS);
  int failed = 0;
  while (grab_next(*cap, failed)) {
    if (failed > 0) {
      v.undecodable += failed;
      if (v.first_undecodable < 0) v.first_undecodable = static_cast<int>(v.stamps.size());
    }
    double t = cap->get(cv::CAP_PROP_POS_MSEC) / 1000.0;
    const std::size_t n = v.stamps.size();
    if (t == 0 && n > 0) {  // no time: the frames drained from the decoder at the end of an H.264 stream
      t = v.stamps.back() + (n > 1 ? v.stamps[n - 1] - v.stamps[n - 2] : fps > 0 ? 1 / fps : 1 / 30.0);
      ++v.untimed;
    }
    v.stamps.push_back(t);
  }
  if (v.stamps.empty()) throw InputError(file, 0, "no frame of the video decodes");
  return v;
}

VideoReader::VideoReader(std::string file) : file_(std::move(file)) {}
VideoReader::~VideoReader() = default;

cv::Mat VideoReader::frame(int k) {
  if (!cap_ || k < next_) {
    cap_ = open_video(file_);
    next_ = 0;
  }
  int failed = 0;
  for (; next_ <= k; ++next_)
    if (!grab_next(*cap_, failed)) return {};
  cv::Mat img;
  if (!cap_->retrieve(img) || img.empty() || img.depth() != CV_8U) return {};
  if (img.channels() == 1) cv::cvtColor(img, img, cv::COLOR_GRAY2BGR);
  if (img.channels() == 4) cv::cvtColor(img, img, cv::COLOR_BGRA2BGR);
  return img;
}

}  // namespace popslam
