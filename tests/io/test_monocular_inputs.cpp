// Monocular inputs as users have them: TUM format with an empty depth.txt,
// EuRoC MAV cam0 folders, image folders timed by --fps or by their names,
// and the image-size check of a run (real TUM fr3/cabinet JPEGs, small PNGs).
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "popslam/io/image_io.h"
#include "popslam/io/sequence.h"
#include "test_util.h"

using namespace popslam;
using namespace popslam::test;

namespace {

void write_png(const std::string& path, int rows = 6, int cols = 8) {
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  cv::imwrite(path, cv::Mat(rows, cols, CV_8UC3, cv::Scalar::all(100)));
}

// mav0/cam0 with n images at 20 Hz from t0_ns; data.csv as EuRoC writes it.
void make_euroc(const ScratchDir& d, int n, long long t0_ns = 1403636579763555584LL) {
  std::string csv = "#timestamp [ns],filename\n";
  for (int i = 0; i < n; ++i) {
    const std::string ns = std::to_string(t0_ns + i * 50000000LL);
    csv += ns + "," + ns + ".png\n";
    write_png(d.file("mav0/cam0/data/" + ns + ".png"));
  }
  d.write("mav0/cam0/data.csv", csv);
}

}  // namespace

// A monocular TUM sequence ships a depth.txt with its comment header only:
// every rgb image is a frame (it used to be "no frames with existing images").
TEST(TumSequence, CommentOnlyDepthListIsMonocular) {
  ScratchDir d;
  std::string rgb = "# color images\n";
  for (int i = 0; i < 3; ++i) {
    char line[64];
    std::snprintf(line, sizeof line, "%.6f rgb/%d.png\n", 10.0 + i / 30.0, i);
    rgb += line;
    write_png(d.file("rgb/" + std::to_string(i) + ".png"));
  }
  d.write("rgb.txt", rgb);
  d.write("depth.txt", "# depth maps\n# file: 'x.bag'\n# timestamp filename\n");
  d.write("groundtruth.txt", "# ground truth\n10.0 1 2 3 0 0 0 1\n");
  const Sequence seq = read_sequence(d.str());
  ASSERT_EQ(seq.frames.size(), 3u);
  EXPECT_NEAR(seq.frames[2].timestamp, 10.0 + 2 / 30.0, 1e-6);
  for (const auto& f : seq.frames) EXPECT_TRUE(f.depth_path.empty());
  EXPECT_TRUE(seq.frames[0].T_world_cam_gt.has_value());
  EXPECT_FALSE(seq.frames[2].T_world_cam_gt.has_value());  // 0.067 s from the only pose
  d.write("depth.txt", "");  // empty
  EXPECT_EQ(read_sequence(d.str()).frames.size(), 3u);
  // --fps: the list states the times.
  const std::string msg = input_error_of([&] { read_sequence(d.str(), DatasetFormat::kAuto, 30); });
  EXPECT_NE(msg.find("--fps"), std::string::npos) << msg;
}

// The parent of mav0, mav0 and cam0 all read as the same sequence; times in
// seconds from the nanosecond stamps, frames named by the files.
TEST(EurocSequence, Cam0FromParentMav0OrCam0) {
  ScratchDir d;
  make_euroc(d, 4);
  for (const std::string& root : {d.str(), d.file("mav0"), d.file("mav0/cam0")}) {
    const Sequence seq = read_sequence(root);
    ASSERT_EQ(seq.frames.size(), 4u) << root;
    EXPECT_NEAR(seq.frames[0].timestamp, 1403636579.763555584, 1e-6) << root;
    EXPECT_NEAR(seq.frames[3].timestamp - seq.frames[0].timestamp, 0.15, 1e-6) << root;
    EXPECT_EQ(seq.frames[1].stem(), "1403636579813555584");
    EXPECT_TRUE(std::filesystem::exists(seq.frames[3].rgb_path)) << seq.frames[3].rgb_path;
  }
  EXPECT_EQ(read_sequence(d.str(), DatasetFormat::kEuroc).frames.size(), 4u);
  EXPECT_EQ(parse_enum<DatasetFormat>("euroc", "format"), DatasetFormat::kEuroc);
  EXPECT_EQ(parse_enum<DatasetFormat>("video", "format"), DatasetFormat::kVideo);
}

TEST(EurocSequence, BadInput) {
  {  // times that go backwards: the file and line
    ScratchDir d;
    make_euroc(d, 3);
    d.write("mav0/cam0/data.csv", "#timestamp [ns],filename\n2000000000,a.png\n1000000000,b.png\n");
    const std::string msg = input_error_of([&] { read_sequence(d.str()); });
    EXPECT_NE(msg.find("data.csv:3:"), std::string::npos) << msg;
    EXPECT_NE(msg.find("increase"), std::string::npos) << msg;
  }
  {  // not nanoseconds
    ScratchDir d;
    make_euroc(d, 2);
    d.write("mav0/cam0/data.csv", "#timestamp [ns],filename\n1.5,a.png\n");
    const std::string msg = input_error_of([&] { read_sequence(d.str()); });
    EXPECT_NE(msg.find("data.csv:2:"), std::string::npos) << msg;
  }
  {  // listed images that are absent: one warning; none at all: an error
    ScratchDir d;
    make_euroc(d, 3);
    std::filesystem::remove_all(d.file("mav0/cam0/data"));
    std::filesystem::create_directories(d.file("mav0/cam0/data"));
    LogCapture log;
    const std::string msg = input_error_of([&] { read_sequence(d.str()); });
    EXPECT_NE(msg.find("no frames with existing images"), std::string::npos) << msg;
    ASSERT_EQ(log.lines().size(), 1u);
    EXPECT_NE(log.lines()[0].find("3 of 3 listed images are missing"), std::string::npos) << log.lines()[0];
  }
  {
    ScratchDir d;
    const std::string msg = input_error_of([&] { read_sequence(d.str(), DatasetFormat::kEuroc); });
    EXPECT_NE(msg.find("mav0/cam0/data.csv"), std::string::npos) << msg;
  }
}

// Frame times of an image folder: --fps, else the names' own (seconds or
// EuRoC nanoseconds, sorted by value), else the index.
TEST(FolderSequence, FrameTimesFromFpsOrNames) {
  {
    ScratchDir d;
    for (const char* n : {"frame_001.png", "frame_002.png", "frame_010.png"}) write_png(d.file(n));
    EXPECT_EQ(read_sequence(d.str()).frames[2].timestamp, 2.0);  // the index
    const Sequence seq = read_sequence(d.str(), DatasetFormat::kFolder, 25);
    ASSERT_EQ(seq.frames.size(), 3u);
    EXPECT_NEAR(seq.frames[2].timestamp, 2 / 25.0, 1e-12);
    EXPECT_EQ(seq.frames[2].stem(), "frame_010");
  }
  {  // decimals of unequal length: natural order would put 1.5 before 1.25
    ScratchDir d;
    for (const char* n : {"1.5.png", "1.25.png", "0.75.png", "2.png"}) write_png(d.file("images/" + std::string(n)));
    const Sequence seq = read_sequence(d.str());
    ASSERT_EQ(seq.frames.size(), 4u);
    const std::vector<double> want{0.75, 1.25, 1.5, 2.0};
    for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(seq.frames[i].timestamp, want[i]) << i;
    EXPECT_EQ(seq.frames[1].stem(), "1.25");
    EXPECT_NEAR(read_sequence(d.str(), DatasetFormat::kFolder, 10).frames[3].timestamp, 0.3, 1e-12);
  }
  {  // nanoseconds (EuRoC, ROS bag exports)
    ScratchDir d;
    write_png(d.file("1403636579763555584.png"));
    write_png(d.file("1403636579813555584.png"));
    const Sequence seq = read_sequence(d.str());
    EXPECT_NEAR(seq.frames[1].timestamp, 1403636579.813555584, 1e-6);
  }
  {  // two names for one time
    ScratchDir d;
    write_png(d.file("1.png"));
    write_png(d.file("01.png"));
    const std::string msg = input_error_of([&] { read_sequence(d.str()); });
    EXPECT_NE(msg.find("the same time"), std::string::npos) << msg;
  }
  {  // a pose file states the times: --fps is refused
    ScratchDir d;
    write_png(d.file("a.png"));
    d.write("poses.txt", "5 0 0 0 0 0 0 1\n");
    EXPECT_EQ(read_sequence(d.str()).frames[0].timestamp, 5.0);
    const std::string msg = input_error_of([&] { read_sequence(d.str(), DatasetFormat::kAuto, 30); });
    EXPECT_NE(msg.find("poses.txt"), std::string::npos) << msg;
  }
}

// Sizes from the headers agree with the decoded images (real JPEGs, PNGs);
// require_image_size names the first image of another size.
TEST(ImageSize, HeadersAndMixedSizes) {
  const Sequence cab = read_sequence(shared_data("tum_fr3_cabinet_keyframes"));
  for (std::size_t i : {0u, 57u}) {
    const auto s = image_file_size(cab.frames[i].rgb_path);
    ASSERT_TRUE(s.has_value());
    EXPECT_EQ(*s, load_rgb(cab.frames[i].rgb_path).size());
  }
  EXPECT_NO_THROW(require_image_size(cab, 0, cv::Size(640, 480)));
  std::string msg = input_error_of([&] { require_image_size(cab, 0, cv::Size(752, 480)); });
  EXPECT_NE(msg.find("0000_rgb_raw.jpg: image is 640x480, the camera's size is 752x480"), std::string::npos) << msg;

  ScratchDir d;
  write_png(d.file("0.png"), 6, 8);
  write_png(d.file("1.png"), 6, 8);
  write_png(d.file("2.png"), 8, 6);
  EXPECT_EQ(*image_file_size(d.file("2.png")), cv::Size(6, 8));
  d.write("3.txt", "not an image");
  EXPECT_FALSE(image_file_size(d.file("3.txt")).has_value());
  const Sequence seq = read_sequence(d.str());
  msg = input_error_of([&] { require_image_size(seq, 0, cv::Size(8, 6)); });
  EXPECT_NE(msg.find("2.png: image is 6x8"), std::string::npos) << msg;
  EXPECT_NE(msg.find("mixed image sizes"), std::string::npos) << msg;
}
