// Video files through OpenCV's FFmpeg backend: written here with
// cv::VideoWriter from real TUM fr3/cabinet frames, read back by
// read_sequence / FrameReader (frame count, container times, pixels), and
// broken: truncated, a frame that does not decode, not a video.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "popslam/io/frame_reader.h"
#include "popslam/io/image_io.h"
#include "popslam/io/sequence.h"
#include "popslam/io/video.h"
#include "test_util.h"

using namespace popslam;
using namespace popslam::test;

namespace {

std::vector<cv::Mat> cabinet_frames(int n) {
  std::vector<cv::Mat> out;
  for (int i = 0; i < n; ++i) {
    char name[64];
    std::snprintf(name, sizeof name, "tum_fr3_cabinet_keyframes/raw_imgs/%04d_rgb_raw.jpg", i);
    out.push_back(load_rgb(shared_data(name)));
  }
  return out;
}

void write_video(const std::string& path, const char* fourcc, const std::vector<cv::Mat>& frames, double fps = 30) {
  cv::VideoWriter w(path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc(fourcc[0], fourcc[1], fourcc[2], fourcc[3]), fps,
                    frames.front().size());
  ASSERT_TRUE(w.isOpened()) << path << " " << fourcc;
  for (const cv::Mat& f : frames) w.write(f);
}

std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}
void spit(const std::string& p, const std::string& bytes) { std::ofstream(p, std::ios::binary) << bytes; }

double mean_abs_diff(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  const cv::Scalar m = cv::mean(d);
  return (m[0] + m[1] + m[2]) / 3;
}

// The byte offsets of the frames' data in an AVI: the "00dc" chunks of movi.
std::vector<std::size_t> avi_frame_chunks(const std::string& bytes) {
  std::vector<std::size_t> out;
  const std::size_t movi = bytes.find("movi");
  for (std::size_t i = bytes.find("00dc", movi); i != std::string::npos; i = bytes.find("00dc", i + 4))
    if (i < bytes.find("idx1", movi)) out.push_back(i);
  return out;
}

}  // namespace

// FFV1 is lossless: every pixel comes back; the times are the container's
// (frame k at k / 30 s); frames are decoded on demand, in any order.
TEST(Video, LosslessRoundTripTimesAndPixels) {
  ScratchDir d;
  const std::vector<cv::Mat> frames = cabinet_frames(8);
  const std::string file = d.file("clip.avi");
  write_video(file, "FFV1", frames);
  const Sequence seq = read_sequence(file);
  EXPECT_EQ(seq.name, "clip");
  EXPECT_EQ(seq.video, file);
  ASSERT_EQ(seq.frames.size(), 8u);
  for (std::size_t k = 0; k < 8; ++k) {
    EXPECT_NEAR(seq.frames[k].timestamp, k / 30.0, 1e-6) << k;
    EXPECT_EQ(seq.frames[k].video_frame, static_cast<int>(k));
    EXPECT_TRUE(seq.frames[k].depth_path.empty());
    EXPECT_FALSE(seq.frames[k].T_world_cam_gt.has_value());
  }
  EXPECT_EQ(seq.frames[3].stem(), "000003");
  FrameReader reader(seq);
  for (int k : {0, 1, 5, 2, 7}) {  // 2 after 5: reopens the file
    const cv::Mat img = reader.rgb(seq.frames[static_cast<std::size_t>(k)]);
    ASSERT_EQ(img.type(), CV_8UC3);
    ASSERT_EQ(img.size(), frames[static_cast<std::size_t>(k)].size());
    EXPECT_EQ(cv::norm(img, frames[static_cast<std::size_t>(k)], cv::NORM_INF), 0) << "frame " << k;
  }
  // --fps replaces the container's times.
  const Sequence at10 = read_sequence(file, DatasetFormat::kVideo, 10);
  EXPECT_NEAR(at10.frames[7].timestamp, 0.7, 1e-12);
}

// Lossy codecs as cameras and phones write them: MJPG in AVI, MPEG-4 part 2
// and H.264 (B-frames: decoded out of order, returned in presentation order)
// in MP4. Every frame, in order, close to the original.
TEST(Video, LossyContainersKeepFrameCountTimesAndOrder) {
  ScratchDir d;
  const std::vector<cv::Mat> frames = cabinet_frames(10);
  for (const auto& [name, fourcc] : {std::pair{"m.avi", "MJPG"}, {"p.mp4", "mp4v"}, {"h.mp4", "avc1"}}) {
    const std::string file = d.file(name);
    write_video(file, fourcc, frames, 15);
    const Sequence seq = read_sequence(file);
    ASSERT_EQ(seq.frames.size(), 10u) << name;
    FrameReader reader(seq);
    for (std::size_t k = 0; k < 10; ++k) {
      EXPECT_NEAR(seq.frames[k].timestamp, k / 15.0, 1e-3) << name << " " << k;
      const cv::Mat img = reader.rgb(seq.frames[k]);
      ASSERT_FALSE(img.empty()) << name << " " << k;
      // The right frame: much closer to its original than to its neighbour.
      const double own = mean_abs_diff(img, frames[k]);
      EXPECT_LT(own, 6.0) << name << " " << k;
      if (k > 0) {
        EXPECT_LT(own, 0.5 * mean_abs_diff(img, frames[k - 1])) << name << " " << k;
      }
    }
  }
}

// A copy cut at 60 %: the frames before the cut decode, with a warning that
// the container listed more. An MP4 cut before its index (moov, written last)
// cannot be opened at all: InputError naming the file.
TEST(Video, TruncatedFiles) {
  ScratchDir d;
  const std::vector<cv::Mat> frames = cabinet_frames(10);
  write_video(d.file("full.avi"), "MJPG", frames);
  const std::string avi = slurp(d.file("full.avi"));
  spit(d.file("cut.avi"), avi.substr(0, avi.size() * 6 / 10));
  {
    LogCapture log;
    const Sequence seq = read_sequence(d.file("cut.avi"));
    EXPECT_GE(seq.frames.size(), 4u);
    EXPECT_LT(seq.frames.size(), 7u);
    for (std::size_t k = 0; k < seq.frames.size(); ++k) EXPECT_NEAR(seq.frames[k].timestamp, k / 30.0, 1e-6);
    bool warned = false;
    for (const auto& l : log.lines()) warned |= l.find("the container lists 10 frames") != std::string::npos;
    EXPECT_TRUE(warned);
    FrameReader reader(seq);
    EXPECT_LT(mean_abs_diff(reader.rgb(seq.frames[2]), frames[2]), 6.0);
  }
  write_video(d.file("full.mp4"), "mp4v", frames);
  const std::string mp4 = slurp(d.file("full.mp4"));
  spit(d.file("cut.mp4"), mp4.substr(0, mp4.size() * 6 / 10));
  const std::string msg = input_error_of([&] { read_sequence(d.file("cut.mp4")); });
  EXPECT_NE(msg.find("cut.mp4"), std::string::npos) << msg;
  EXPECT_NE(msg.find("cannot open as a video"), std::string::npos) << msg;
}

// Frame 3's JPEG data zeroed: it does not decode; the others do, with their
// own times (the gap at 0.1 s shows), and one warning names the file.
TEST(Video, FrameThatDoesNotDecodeIsSkippedWithAWarning) {
  ScratchDir d;
  const std::vector<cv::Mat> frames = cabinet_frames(8);
  write_video(d.file("ok.avi"), "MJPG", frames);
  std::string bytes = slurp(d.file("ok.avi"));
  const std::vector<std::size_t> chunks = avi_frame_chunks(bytes);
  ASSERT_EQ(chunks.size(), 8u);
  std::fill(bytes.begin() + static_cast<long>(chunks[3] + 10), bytes.begin() + static_cast<long>(chunks[4] - 16), '\0');
  spit(d.file("bad.avi"), bytes);
  LogCapture log;
  const Sequence seq = read_sequence(d.file("bad.avi"));
  ASSERT_EQ(seq.frames.size(), 7u);
  const std::vector<double> want{0, 1, 2, 4, 5, 6, 7};
  for (std::size_t k = 0; k < 7; ++k) EXPECT_NEAR(seq.frames[k].timestamp, want[k] / 30.0, 1e-6) << k;
  const auto lines = log.lines();
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_NE(lines[0].find("bad.avi: 1 frames did not decode"), std::string::npos) << lines[0];
  FrameReader reader(seq);
  EXPECT_LT(mean_abs_diff(reader.rgb(seq.frames[3]), frames[4]), 6.0);  // frame 3 is the original's 4th
  EXPECT_LT(mean_abs_diff(reader.rgb(seq.frames[6]), frames[7]), 6.0);
}

TEST(Video, NotAVideo) {
  ScratchDir d;
  d.write("notes.mp4", "not a video\n");
  std::string msg = input_error_of([&] { read_sequence(d.file("notes.mp4")); });
  EXPECT_NE(msg.find("notes.mp4: cannot open as a video"), std::string::npos) << msg;
  msg = input_error_of([&] { read_sequence(d.file("absent.mp4"), DatasetFormat::kVideo); });
  EXPECT_NE(msg.find("absent.mp4"), std::string::npos) << msg;
  EXPECT_NE(msg.find("does not exist"), std::string::npos) << msg;
  // A folder is not a video, a file is not a folder format.
  msg = input_error_of([&] { read_sequence(d.str(), DatasetFormat::kVideo); });
  EXPECT_NE(msg.find("needs a video file"), std::string::npos) << msg;
  msg = input_error_of([&] { read_sequence(d.file("notes.mp4"), DatasetFormat::kTum); });
  EXPECT_NE(msg.find("not a dataset folder"), std::string::npos) << msg;
}
