#include "popslam/io/frame_reader.h"

#include "popslam/io/image_io.h"

namespace popslam {

FrameReader::FrameReader(const Sequence& seq) {
  if (!seq.video.empty()) video_ = std::make_unique<VideoReader>(seq.video);
}

cv::Mat FrameReader::rgb(const SequenceFrame& f) {
  if (f.video_frame >= 0 && video_) return video_->frame(f.video_frame);
  // Cut short, OpenCV would decode it as whole (libjpeg only warns on stderr).
  return load_rgb_if_complete(f.rgb_path);
}

}  // namespace popslam
