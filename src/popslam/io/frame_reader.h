#pragma once
// The images of a sequence's frames, read one at a time as a run asks for
// them: image files by name, video frames decoded in order from the video.
#include <memory>

#include <opencv2/core.hpp>

#include "popslam/io/sequence.h"
#include "popslam/io/video.h"

namespace popslam {

class FrameReader {
 public:
  explicit FrameReader(const Sequence& seq);
  /// 8-bit BGR. An image file that is missing or does not decode throws
  /// InputError (load_rgb); one cut short (image_file_complete) and a video
  /// frame that does not decode are empty.
  cv::Mat rgb(const SequenceFrame& f);

 private:
  std::unique_ptr<VideoReader> video_;
};

}  // namespace popslam
