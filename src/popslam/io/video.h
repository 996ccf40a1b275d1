#pragma once
// Video files through OpenCV's FFmpeg backend (Debian's libopencv-videoio):
// frame times from the container, frames decoded one at a time.
//
// Frame k is the k-th frame that decodes, in presentation order. A frame that
// fails to decode part way makes OpenCV's grab() fail once; reading goes on
// with the next packet, and kVideoEndFailures failures in a row are the end.
// probe_video and VideoReader count frames the same way, so their frame k is
// the same picture (decoding is deterministic).
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace cv {
class VideoCapture;
}

namespace popslam {

constexpr int kVideoEndFailures = 8;

struct VideoInfo {
  std::vector<double> stamps;  // per decoded frame: seconds from the stream start (CAP_PROP_POS_MSEC)
  int width = 0, height = 0;
  int listed = 0;              // frames the container states (CAP_PROP_FRAME_COUNT), 0 if unknown
  int undecodable = 0;         // frames that failed to decode between decoded ones (skipped)
  int first_undecodable = -1;  // the decoded frame the first of them came before
  int untimed = 0;             // frames OpenCV gives no time (0 ms after the first), timed one interval after the previous
};

/// Decodes every frame once, without colour conversion, for its time and size.
/// InputError(file) when the file does not open as a video or holds no frame.
VideoInfo probe_video(const std::string& file);

/// Reads a video forward, one frame decoded at a time; going back reopens it.
class VideoReader {
 public:
  explicit VideoReader(std::string file);
  ~VideoReader();
  VideoReader(const VideoReader&) = delete;
  VideoReader& operator=(const VideoReader&) = delete;
  /// Frame k as 8-bit BGR; empty when it does not decode (or the file ends first).
  cv::Mat frame(int k);

 private:
  std::string file_;
  std::unique_ptr<cv::VideoCapture> cap_;
  int next_ = 0;  // the index the next decoded frame gets
};

}  // namespace popslam
