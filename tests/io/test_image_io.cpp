#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "popslam/core/error.h"
#include "popslam/io/frame_reader.h"
#include "popslam/io/image_io.h"
#include "test_util.h"

using namespace popslam;
using popslam::test::input_error_of;
using popslam::test::ScratchDir;
using popslam::test::shared_data;
using namespace std::string_literals;

TEST(ImageIo, DepthRoundTripZeroClampAndNaN) {
  ScratchDir d;
  cv::Mat m(2, 4, CV_32F);
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  m.at<float>(0, 0) = 0.f;
  m.at<float>(0, 1) = 1.2345f;
  m.at<float>(0, 2) = 20.f;  // > 65535 / 5000 = 13.107 m: clamps
  m.at<float>(0, 3) = nan;
  m.at<float>(1, 0) = -1.f;
  m.at<float>(1, 1) = inf;
  m.at<float>(1, 2) = 0.0002f;  // exactly 1 raw unit
  m.at<float>(1, 3) = 13.107f;
  write_depth_png(d.file("d.png"), m);
  const cv::Mat raw = cv::imread(d.file("d.png"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(raw.type(), CV_16UC1);
  EXPECT_EQ(raw.at<uint16_t>(0, 0), 0);
  EXPECT_EQ(raw.at<uint16_t>(0, 1), 6173);  // 1.2345f = 1.23450005..., x 5000 = 6172.50025 -> 6173
  EXPECT_EQ(raw.at<uint16_t>(0, 2), 65535);
  EXPECT_EQ(raw.at<uint16_t>(0, 3), 0);
  EXPECT_EQ(raw.at<uint16_t>(1, 0), 0);
  EXPECT_EQ(raw.at<uint16_t>(1, 1), 0);
  EXPECT_EQ(raw.at<uint16_t>(1, 2), 1);
  EXPECT_EQ(raw.at<uint16_t>(1, 3), 65535);
  const cv::Mat back = load_depth(d.file("d.png"));
  ASSERT_EQ(back.type(), CV_32FC1);
  EXPECT_EQ(back.at<float>(0, 0), 0.f);
  // Quantisation step is 1/5000 m: round trip within half a step.
  EXPECT_NEAR(back.at<float>(0, 1), 1.2345f, 0.5 / 5000 + 1e-6);
  EXPECT_NEAR(back.at<float>(0, 2), 65535.0 / 5000.0, 1e-5);
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 4; ++c) EXPECT_TRUE(std::isfinite(back.at<float>(r, c)));
}

TEST(ImageIo, RealImages) {
  const cv::Mat rgb = load_rgb(shared_data("icl_office_kt3/rgb/1.png"));
  EXPECT_EQ(rgb.type(), CV_8UC3);
  EXPECT_EQ(rgb.cols, 640);
  EXPECT_EQ(rgb.rows, 480);
  const cv::Mat gray = load_gray(shared_data("tum_fr3_cabinet_keyframes/raw_imgs/0000_rgb_raw.jpg"));
  EXPECT_EQ(gray.type(), CV_8UC1);
  const cv::Mat depth = load_depth(shared_data("icl_office_kt3/depth/1.png"));
  EXPECT_EQ(depth.type(), CV_32FC1);
  double lo, hi;
  cv::minMaxLoc(depth, &lo, &hi);
  // An office rendered from ~2.5 m: depths within a few metres.
  EXPECT_GE(lo, 0.0);
  EXPECT_GT(hi, 1.0);
  EXPECT_LT(hi, 13.2);
  const cv::Mat mask = load_mask(shared_data("popup_corridor_samples/label_0115.png"));
  EXPECT_EQ(mask.type(), CV_8UC1);
  const int ground = cv::countNonZero(mask);
  EXPECT_GT(ground, 0);
  EXPECT_LT(ground, mask.rows * mask.cols);
  EXPECT_EQ(cv::countNonZero((mask != 0) & (mask != 255)), 0);
}

TEST(ImageIo, BadFiles) {
  ScratchDir d;
  d.write("not_an_image.png", "this is text, not a PNG\n");
  std::string msg = input_error_of([&] { load_rgb(d.file("not_an_image.png")); });
  EXPECT_NE(msg.find("not_an_image.png"), std::string::npos) << msg;
  msg = input_error_of([&] { load_depth(d.file("not_an_image.png")); });
  EXPECT_NE(msg.find("not_an_image.png"), std::string::npos) << msg;
  msg = input_error_of([&] { load_gray(d.file("absent.png")); });
  EXPECT_NE(msg.find("absent.png"), std::string::npos) << msg;
  EXPECT_NE(msg.find("does not exist"), std::string::npos) << msg;

  cv::imwrite(d.file("depth8.png"), cv::Mat(4, 4, CV_8UC1, cv::Scalar(7)));
  msg = input_error_of([&] { load_depth(d.file("depth8.png")); });
  EXPECT_NE(msg.find("depth8.png"), std::string::npos) << msg;
  EXPECT_NE(msg.find("16-bit"), std::string::npos) << msg;

  cv::imwrite(d.file("mask16.png"), cv::Mat(4, 4, CV_16UC1, cv::Scalar(7)));
  msg = input_error_of([&] { load_mask(d.file("mask16.png")); });
  EXPECT_NE(msg.find("mask16.png"), std::string::npos) << msg;
}

// Found by fuzz_images: bytes of no format the datasets use ("DICM" at offset 128) went to
// OpenCV's DICOM decoder, whose assertion aborted the process. Only PNG, JPEG, BMP, PNM
// and TIFF reach the decoders; anything else is an InputError naming the file.
TEST(ImageIo, BytesOfAnotherFormatAreRefusedBeforeDecoding) {
  ScratchDir d;
  std::string dicom_like(128, '\x1c');
  dicom_like += "DICM";
  d.write("frame.png", dicom_like);
  for (const auto& load : std::vector<std::function<void()>>{[&] { load_rgb_if_complete(d.file("frame.png")); },
                                                             [&] { load_rgb(d.file("frame.png")); },
                                                             [&] { load_mask(d.file("frame.png")); },
                                                             [&] { load_depth(d.file("frame.png")); }}) {
    const std::string msg = input_error_of(load);
    EXPECT_NE(msg.find("frame.png: not a readable image (not PNG, JPEG, BMP, PNM or TIFF)"), std::string::npos) << msg;
  }
  d.write("empty.png", "");
  EXPECT_NE(input_error_of([&] { load_mask(d.file("empty.png")); }).find("empty.png: empty file"), std::string::npos);
}

// Files cut short (a copy interrupted, a full disk): OpenCV decodes half a
// JPEG as whole, so the frame reader refuses it; whole files, a JPEG with
// bytes after its end and one with an EXIF-style thumbnail pass.
TEST(ImageIo, FrameReaderRefusesTruncatedImages) {
  ScratchDir d;
  cv::Mat img(48, 64, CV_8UC3);
  cv::randu(img, cv::Scalar::all(0), cv::Scalar::all(255));
  ASSERT_TRUE(cv::imwrite(d.file("whole.jpg"), img));
  ASSERT_TRUE(cv::imwrite(d.file("whole.png"), img));
  const auto bytes_of = [&](const std::string& name) {
    std::ifstream in(d.file(name), std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  const auto put = [&](const std::string& name, const std::string& bytes) {
    std::ofstream(d.file(name), std::ios::binary) << bytes;
  };
  const std::string jpg = bytes_of("whole.jpg"), png = bytes_of("whole.png");
  put("half.jpg", jpg.substr(0, jpg.size() / 2));
  put("half.png", png.substr(0, png.size() / 2));
  put("no_iend.png", png.substr(0, png.size() - 12));
  put("trailer.jpg", jpg + std::string(16, '\0') + "appended data");
  // A thumbnail (a whole JPEG) inside an APP1 segment: its end marker is not the image's.
  const std::string thumb = "Exif\0\0"s + jpg;
  const std::size_t len = thumb.size() + 2;
  ASSERT_LT(len, 65536u);
  put("thumb_half.jpg", jpg.substr(0, 2) + "\xFF\xE1"s + static_cast<char>(len >> 8) + static_cast<char>(len & 0xFF) +
                            thumb + jpg.substr(2, jpg.size() / 2));

  Sequence seq;
  for (const char* name : {"whole.jpg", "whole.png", "trailer.jpg", "half.jpg", "half.png", "no_iend.png", "thumb_half.jpg"}) {
    SequenceFrame f;
    f.rgb_path = d.file(name);
    seq.frames.push_back(f);
  }
  FrameReader reader(seq);
  for (std::size_t i = 0; i < seq.frames.size(); ++i) {
    const bool whole = i < 3;
    EXPECT_EQ(image_file_complete(seq.frames[i].rgb_path), whole) << seq.frames[i].rgb_path;
    const cv::Mat m = reader.rgb(seq.frames[i]);
    EXPECT_EQ(m.empty(), !whole) << seq.frames[i].rgb_path;
    if (whole) {
      EXPECT_EQ(m.size(), img.size()) << seq.frames[i].rgb_path;
    }
  }
  EXPECT_TRUE(cv::imread(d.file("half.jpg")).data != nullptr);  // why the check: OpenCV takes it
  // Not found stays an error naming the file; other formats are not judged.
  SequenceFrame absent;
  absent.rgb_path = d.file("absent.jpg");
  const std::string msg = input_error_of([&] { reader.rgb(absent); });
  EXPECT_NE(msg.find("absent.jpg"), std::string::npos) << msg;
  EXPECT_TRUE(image_file_complete(d.file("absent.jpg")));
  ASSERT_TRUE(cv::imwrite(d.file("whole.bmp"), img));
  EXPECT_TRUE(image_file_complete(d.file("whole.bmp")));
}
