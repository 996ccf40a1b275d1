#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <filesystem>

#include "popslam/core/error.h"
#include "popslam/io/associate.h"
#include "popslam/io/sequence.h"
#include "popslam/io/text_table.h"
#include "test_util.h"

using namespace popslam;
using popslam::test::input_error_of;
using popslam::test::LogCapture;
using popslam::test::ScratchDir;
using popslam::test::shared_data;

namespace {

void write_png(const std::string& path, int type) {
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  cv::imwrite(path, cv::Mat(6, 8, type, cv::Scalar::all(100)));
}

// A small TUM folder: rgb at 30 Hz, depth offset by a few ms, gt at 100 Hz.
void make_tum(const ScratchDir& d, int n_rgb, int n_present) {
  std::string rgb = "# color images\n# file: 'x.bag'\n# timestamp filename\n", depth = "# depth\n", gt = "# ground truth\n";
  for (int i = 0; i < n_rgb; ++i) {
    const double t = 100.0 + i / 30.0;
    char buf[128];
    std::snprintf(buf, sizeof buf, "%.6f rgb/%.6f.png\n", t, t);
    rgb += buf;
    std::snprintf(buf, sizeof buf, "%.6f\tdepth/%.6f.png\n", t + 0.004, t + 0.004);
    depth += buf;
    if (i < n_present) {
      std::snprintf(buf, sizeof buf, "rgb/%.6f.png", t);
      write_png(d.file(buf), CV_8UC3);
      std::snprintf(buf, sizeof buf, "depth/%.6f.png", t + 0.004);
      write_png(d.file(buf), CV_16UC1);
    }
  }
  for (int k = 0; k < n_rgb * 4; ++k) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "%.4f,%.3f,0,0,0,0,0,1\n", 100.0 + 0.01 * k, 0.001 * k);  // commas
    gt += buf;
  }
  d.write("rgb.txt", rgb);
  d.write("depth.txt", depth);
  d.write("groundtruth.txt", gt);
}

}  // namespace

TEST(Associate, GreedyBySmallestDifferenceLikeAssociatePy) {
  // Nearest-neighbour would give a0-b0; associate.py takes the globally
  // smallest difference first (a1-b1 0.004), then a0-b0 (0.008); a1-b0
  // (0.007) is rejected because a1 is used.
  const std::vector<double> a{0.0, 0.015}, b{0.008, 0.019};
  const auto m = associate_stamps(a, b, 0.02);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[0], (std::pair<std::size_t, std::size_t>{0, 0}));
  EXPECT_EQ(m[1], (std::pair<std::size_t, std::size_t>{1, 1}));
  // b0 is nearest to both a; only one gets it, the other stays unmatched.
  const auto m2 = associate_stamps({0.0, 0.010}, {0.012}, 0.02);
  ASSERT_EQ(m2.size(), 1u);
  EXPECT_EQ(m2[0].first, 1u);
  // max_diff is strict: exactly 0.02 apart is not a match (as in associate.py).
  EXPECT_TRUE(associate_stamps({0.0}, {0.5}, 0.02).empty());
}

TEST(Associate, MatchesAssociatePyOnFr1Xyz) {
  // Reference numbers from TUM associate.py (max_difference 0.02, offset 0)
  // run on these two files: 786 matches, sum of ground-truth indices
  // 1322999, sum of estimate indices 309691.
  const auto gt = read_text_table(shared_data("trajectories/freiburg1_xyz-groundtruth.txt"));
  const auto est = read_text_table(shared_data("trajectories/freiburg1_xyz-rgbdslam.txt"));
  std::vector<double> a, b;
  for (const auto& r : gt) a.push_back(std::stod(r.tokens[0]));
  for (const auto& r : est) b.push_back(std::stod(r.tokens[0]));
  ASSERT_EQ(a.size(), 3000u);
  ASSERT_EQ(b.size(), 788u);
  const auto m = associate_stamps(a, b, 0.02);
  ASSERT_EQ(m.size(), 786u);
  std::size_t sa = 0, sb = 0;
  for (const auto& [i, j] : m) sa += i, sb += j;
  EXPECT_EQ(sa, 1322999u);
  EXPECT_EQ(sb, 309691u);
}

TEST(Associate, NearestStamp) {
  const std::vector<double> s{0.0, 0.01, 0.02, 0.5};
  EXPECT_EQ(*nearest_stamp(s, 0.012), 1u);
  EXPECT_EQ(*nearest_stamp(s, 0.49), 3u);
  EXPECT_FALSE(nearest_stamp(s, 0.3).has_value());
  EXPECT_FALSE(nearest_stamp({}, 0.3).has_value());
}

TEST(TumSequence, AssociatesRgbDepthAndGroundTruth) {
  ScratchDir d;
  make_tum(d, 5, 5);
  const Sequence seq = read_sequence(d.str());
  ASSERT_EQ(seq.frames.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) {
    const SequenceFrame& f = seq.frames[i];
    EXPECT_NEAR(f.timestamp, 100.0 + i / 30.0, 1e-6);
    EXPECT_NE(f.depth_path.find("depth/"), std::string::npos);
    ASSERT_TRUE(f.T_world_cam_gt.has_value());
    // gt k at 100 + 0.01 k has tx = 0.001 k; nearest k = round(i / 0.3).
    const double k = std::round((f.timestamp - 100.0) / 0.01);
    EXPECT_NEAR(f.T_world_cam_gt->translation().x(), 0.001 * k, 1e-9);
  }
  EXPECT_EQ(seq.frames[2].stem(), "100.066667");
}

TEST(TumSequence, MissingImagesGiveOneWarningAndAreSkipped) {
  ScratchDir d;
  make_tum(d, 10, 4);  // lists 10 pairs, only 4 on disk
  LogCapture log;
  const Sequence seq = read_sequence(d.str(), DatasetFormat::kTum);
  EXPECT_EQ(seq.frames.size(), 4u);
  const auto lines = log.lines();
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_NE(lines[0].find("warning"), std::string::npos);
  EXPECT_NE(lines[0].find("6 of 10 listed images are missing and their frames were skipped"), std::string::npos)
      << lines[0];
  EXPECT_NE(lines[0].find("rgb.txt"), std::string::npos);
}

TEST(TumSequence, MissingDepthImagesKeepTheirFramesWithoutDepth) {
  ScratchDir d;
  make_tum(d, 6, 6);
  // Depth is read only for evaluation: a frame whose listed depth image is gone is still a frame.
  for (const int i : {1, 4}) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "depth/%.6f.png", 100.0 + i / 30.0 + 0.004);
    ASSERT_TRUE(std::filesystem::remove(d.file(buf)));
  }
  LogCapture log;
  const Sequence seq = read_sequence(d.str(), DatasetFormat::kTum);
  ASSERT_EQ(seq.frames.size(), 6u);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(seq.frames[i].depth_path.empty(), i == 1 || i == 4) << i;
  const auto lines = log.lines();
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_NE(lines[0].find("depth.txt: 2 of 6 listed depth images are missing: their frames are kept without depth"),
            std::string::npos)
      << lines[0];
}

// Found by fuzz_sequence_lists: a listed name longer than the file system allows threw
// std::filesystem's "File name too long" instead of counting as a missing image.
TEST(TumSequence, AnImpossiblyLongListedNameIsAMissingImage) {
  ScratchDir d;
  make_tum(d, 3, 3);
  d.write("rgb.txt", "0.0 rgb/" + std::string(5000, 'x') + ".png\n");
  LogCapture log;
  const std::string msg = input_error_of([&] { read_sequence(d.str(), DatasetFormat::kTum); });
  EXPECT_NE(msg.find("no frames with existing images"), std::string::npos) << msg;
  ASSERT_GE(log.lines().size(), 1u);  // and the info line on the depth list, which this rgb.txt does not meet
  EXPECT_NE(log.lines().back().find("1 of 1 listed images are missing"), std::string::npos) << log.lines().back();
}

TEST(TumSequence, BadInput) {
  {
    const std::string msg = input_error_of([] { read_sequence("/nonexistent/popslam_seq"); });
    EXPECT_NE(msg.find("/nonexistent/popslam_seq"), std::string::npos) << msg;
    EXPECT_NE(msg.find("does not exist"), std::string::npos) << msg;
  }
  {
    ScratchDir d;
    const std::string msg = input_error_of([&] { read_sequence(d.str(), DatasetFormat::kTum); });
    EXPECT_NE(msg.find("rgb.txt"), std::string::npos) << msg;
  }
  {
    ScratchDir d;
    make_tum(d, 3, 3);
    d.write("rgb.txt", "# c\n1.0 rgb/a.png\n1.1\n");
    const std::string msg = input_error_of([&] { read_sequence(d.str()); });
    EXPECT_NE(msg.find("rgb.txt:3:"), std::string::npos) << msg;
  }
  {
    ScratchDir d;
    make_tum(d, 3, 3);
    d.write("rgb.txt", "1.0 rgb/a.png\nabc rgb/b.png\n");
    const std::string msg = input_error_of([&] { read_sequence(d.str()); });
    EXPECT_NE(msg.find("rgb.txt:2:"), std::string::npos) << msg;
    EXPECT_NE(msg.find("'abc'"), std::string::npos) << msg;
  }
  {
    ScratchDir d;
    make_tum(d, 3, 3);
    d.write("depth.txt", "# d\n2.0 depth/a.png\n1.5 depth/b.png\n");
    const std::string msg = input_error_of([&] { read_sequence(d.str()); });
    EXPECT_NE(msg.find("depth.txt:3:"), std::string::npos) << msg;
    EXPECT_NE(msg.find("increase"), std::string::npos) << msg;
  }
  {
    ScratchDir d;
    make_tum(d, 3, 3);
    d.write("groundtruth.txt", "100 0 0 0 0 0 0 1\n100.01 0 0 0 0 0 0\n");
    const std::string msg = input_error_of([&] { read_sequence(d.str()); });
    EXPECT_NE(msg.find("groundtruth.txt:2:"), std::string::npos) << msg;
  }
  {
    ScratchDir d;
    make_tum(d, 3, 0);  // nothing on disk
    LogCapture log;
    const std::string msg = input_error_of([&] { read_sequence(d.str()); });
    EXPECT_NE(msg.find("no frames"), std::string::npos) << msg;
  }
}

TEST(IclSequence, ReadsKt3WithIndexGroundTruth) {
  LogCapture log;
  const Sequence seq = read_sequence(shared_data("icl_office_kt3"));
  // associations.txt lists frames 1..1240, the folder holds 0..100: frames
  // 1..100 are usable (0.png is not listed).
  ASSERT_EQ(seq.frames.size(), 100u);
  EXPECT_EQ(seq.name, "icl_office_kt3");
  EXPECT_EQ(seq.frames.front().timestamp, 1.0);
  EXPECT_EQ(seq.frames.back().timestamp, 100.0);
  EXPECT_EQ(seq.frames.front().stem(), "1");
  ASSERT_TRUE(seq.frames.front().T_world_cam_gt.has_value());
  // groundtruth.txt line 1: "1 0 0 -2.5 0 0 0 1".
  EXPECT_NEAR(seq.frames.front().T_world_cam_gt->translation().z(), -2.5, 1e-12);
  // groundtruth.txt line 100: "100 0.154985 0.00616479 -2.60131 ...".
  EXPECT_NEAR(seq.frames.back().T_world_cam_gt->translation().x(), 0.154985, 1e-12);
  EXPECT_NEAR(seq.frames.back().T_world_cam_gt->translation().z(), -2.60131, 1e-12);
  for (const auto& f : seq.frames) EXPECT_TRUE(f.T_world_cam_gt.has_value());
  const auto lines = log.lines();
  ASSERT_EQ(lines.size(), 1u);
  // The shared kt3 holds 100 of the 1240 listed frames; the 1140 others have neither image.
  EXPECT_NE(lines[0].find("1140 of 1240 listed images are missing"), std::string::npos) << lines[0];
}

TEST(FolderSequence, CabinetKeyframesWithPosesAndDepth) {
  const Sequence seq = read_sequence(shared_data("tum_fr3_cabinet_keyframes"));
  ASSERT_EQ(seq.frames.size(), 58u);
  EXPECT_EQ(seq.frames[0].stem(), "0000_rgb_raw");
  EXPECT_EQ(seq.frames[57].stem(), "0057_rgb_raw");
  EXPECT_NE(seq.frames[7].depth_path.find("depth_imgs/0007_depth_raw.png"), std::string::npos);
  // truth_cam_poses.txt line 1: 1341841278.8427 -2.5508 0.9872 1.1019 ...
  EXPECT_NEAR(seq.frames[0].timestamp, 1341841278.8427, 1e-4);
  ASSERT_TRUE(seq.frames[0].T_world_cam_gt.has_value());
  EXPECT_NEAR(seq.frames[0].T_world_cam_gt->translation().x(), -2.5508, 1e-9);
  EXPECT_NEAR(seq.frames[0].T_world_cam_gt->translation().z(), 1.1019, 1e-9);
}

TEST(FolderSequence, PlainImagesSortedNaturallyAndPoseCountChecked) {
  ScratchDir d;
  for (const char* n : {"10.png", "2.png", "1.png"}) write_png(d.file(n), CV_8UC3);
  Sequence seq = read_sequence(d.str(), DatasetFormat::kFolder);
  ASSERT_EQ(seq.frames.size(), 3u);
  EXPECT_EQ(seq.frames[0].stem(), "1");
  EXPECT_EQ(seq.frames[1].stem(), "2");
  EXPECT_EQ(seq.frames[2].stem(), "10");
  EXPECT_TRUE(seq.frames[0].depth_path.empty());
  EXPECT_FALSE(seq.frames[0].T_world_cam_gt.has_value());
  d.write("poses.txt", "0 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n");
  const std::string msg = input_error_of([&] { read_sequence(d.str()); });
  EXPECT_NE(msg.find("poses.txt"), std::string::npos) << msg;
  EXPECT_NE(msg.find("2 poses for 3 images"), std::string::npos) << msg;
  d.write("poses.txt", "0 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n");
  const std::string msg2 = input_error_of([&] { read_sequence(d.str()); });
  EXPECT_NE(msg2.find("poses.txt:3:"), std::string::npos) << msg2;
}

TEST(Sequence, ParseFormat) {
  EXPECT_EQ(parse_enum<DatasetFormat>("tum", "format"), DatasetFormat::kTum);
  EXPECT_EQ(parse_enum<DatasetFormat>("icl", "format"), DatasetFormat::kIcl);
  EXPECT_EQ(parse_enum<DatasetFormat>("folder", "format"), DatasetFormat::kFolder);
  EXPECT_EQ(parse_enum<DatasetFormat>("auto", "format"), DatasetFormat::kAuto);
  EXPECT_THROW(parse_enum<DatasetFormat>("kitti", "format"), Error);
  EXPECT_STREQ(enum_name(DatasetFormat::kFolder), "folder");
}

TEST(FolderSequence, CorridorSamplesGetGroundMasks) {
  const Sequence seq = read_sequence(shared_data("popup_corridor_samples"));
  ASSERT_EQ(seq.frames.size(), 4u);  // rgb_* only; label_* are masks
  EXPECT_EQ(seq.frames[0].stem(), "rgb_0050");
  EXPECT_EQ(seq.frames[3].stem(), "rgb_0700");
  for (const auto& f : seq.frames) {
    EXPECT_TRUE(f.depth_path.empty());
    EXPECT_FALSE(f.T_world_cam_gt.has_value());
  }
  EXPECT_NE(seq.frames[1].mask_path.find("label_0115.png"), std::string::npos) << seq.frames[1].mask_path;
}

TEST(TumSequence, WithoutDepthListEveryRgbIsAFrame) {
  ScratchDir d;
  make_tum(d, 4, 4);
  std::filesystem::remove(d.file("depth.txt"));
  const Sequence seq = read_sequence(d.str());
  ASSERT_EQ(seq.frames.size(), 4u);
  EXPECT_TRUE(seq.frames[0].depth_path.empty());
  EXPECT_TRUE(seq.frames[0].T_world_cam_gt.has_value());
}

// Depth is only read for evaluation: rgb frames without a depth image within 0.02 s stay frames.
TEST(TumSequence, RgbWithoutDepthStaysAFrameWithOneInfoLine) {
  ScratchDir d;
  make_tum(d, 10, 10);  // rgb 30 Hz at 100 + i / 30, depth 4 ms later
  // Every other depth line: odd rgb frames' nearest depth is 29 ms away (> 0.02 s).
  std::string half = "# depth\n";
  for (int i = 0; i < 10; i += 2) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "%.6f depth/%.6f.png\n", 100.0 + i / 30.0 + 0.004, 100.0 + i / 30.0 + 0.004);
    half += buf;
  }
  d.write("depth.txt", half);
  LogCapture log;
  const Sequence seq = read_sequence(d.str());
  ASSERT_EQ(seq.frames.size(), 10u);
  for (std::size_t i = 0; i < 10; ++i) {
    EXPECT_NEAR(seq.frames[i].timestamp, 100.0 + i / 30.0, 1e-6);
    EXPECT_EQ(seq.frames[i].depth_path.empty(), i % 2 == 1) << i;
    EXPECT_TRUE(seq.frames[i].T_world_cam_gt.has_value()) << i;
  }
  const auto lines = log.lines();
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0].rfind("info ", 0), 0u) << lines[0];
  EXPECT_NE(lines[0].find("rgb.txt: 5 of 10 rgb frames have no depth image within 0.02 s"), std::string::npos)
      << lines[0];
}

TEST(TumSequence, DepthListNotOverlappingRgbKeepsEveryRgbFrame) {
  ScratchDir d;
  make_tum(d, 6, 6);
  d.write("depth.txt", "# depth, a minute after the rgb images\n160.0 depth/x.png\n160.1 depth/y.png\n");
  LogCapture log;
  const Sequence seq = read_sequence(d.str());
  ASSERT_EQ(seq.frames.size(), 6u);
  for (const SequenceFrame& f : seq.frames) EXPECT_TRUE(f.depth_path.empty());
  const auto lines = log.lines();
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_NE(lines[0].find("6 of 6 rgb frames have no depth image"), std::string::npos) << lines[0];
}
