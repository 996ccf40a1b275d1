#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "popslam/core/yaml_config.h"
#include "popslam/eval/segmentation_eval.h"
#include "popslam/segment/ground_segmenter.h"

using namespace popslam;
namespace fs = std::filesystem;

namespace {
const std::string kCorridor = POPSLAM_SHARED_DIR "/data/popup_corridor_samples";

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("popslam_test_segment_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}
}  // namespace

TEST(MaskFolder, MatchesByStemNumberAndTimestamp) {
  const fs::path d = temp_dir("match");
  const cv::Mat m(48, 64, CV_8UC1, cv::Scalar(255));
  cv::imwrite((d / "label_0050.png").string(), m);
  cv::imwrite((d / "1341841278.8427.png").string(), m);
  cv::imwrite((d / "exact_stem.png").string(), m);
  MaskFolderOptions o;
  o.dir = d.string();
  MaskFolderSegmenter seg(o);
  SegmentationHints h;
  h.stem = "rgb_0050";  // frame number
  EXPECT_EQ(fs::path(seg.find_mask(h)).filename(), "label_0050.png");
  h.stem = "50";  // leading zeros do not matter
  EXPECT_EQ(fs::path(seg.find_mask(h)).filename(), "label_0050.png");
  h.stem = "exact_stem";
  EXPECT_EQ(fs::path(seg.find_mask(h)).filename(), "exact_stem.png");
  h.stem = "";
  h.timestamp = 1341841278.8427 + 0.01;  // within max_dt = 0.02 s
  EXPECT_EQ(fs::path(seg.find_mask(h)).filename(), "1341841278.8427.png");
  h.timestamp = 1341841278.8427 + 0.05;
  EXPECT_EQ(seg.find_mask(h), "");
  h.timestamp.reset();
  h.stem = "rgb_0051";
  EXPECT_EQ(seg.find_mask(h), "");
}

TEST(MaskFolder, RealCorridorMasksAndBadInput) {
  SegmentOptions opt;
  opt.backend = SegmentBackend::kMasks;
  opt.masks.dir = kCorridor;
  opt.masks.prefix = "label_";  // the folder also holds the rgb_ images
  auto seg = make_ground_segmenter(opt);
  const cv::Mat img = cv::imread(kCorridor + "/rgb_0115.png");
  SegmentationHints h;
  h.stem = "rgb_0115";
  const SegmentationResult r = seg->segment(img, h);
  ASSERT_TRUE(r.ok);
  const cv::Mat gt = cv::imread(kCorridor + "/label_0115.png", cv::IMREAD_GRAYSCALE);
  EXPECT_DOUBLE_EQ(mask_iou(r.mask, gt), 1.0);  // the file itself
  // Mask of another size: empty result with a warning.
  cv::Mat small;
  cv::resize(img, small, {320, 240});
  const SegmentationResult bad = seg->segment(small, h);
  EXPECT_FALSE(bad.ok);
  EXPECT_TRUE(bad.mask.empty());
  EXPECT_FALSE(bad.warnings.empty());
  // No mask for the frame.
  h.stem = "rgb_9999";
  const SegmentationResult none = seg->segment(img, h);
  EXPECT_FALSE(none.ok);
  EXPECT_FALSE(none.warnings.empty());
  // Missing folder.
  opt.masks.dir = "/nonexistent/popslam";
  EXPECT_THROW(make_ground_segmenter(opt), InputError);
}

TEST(SegmentOptions, RejectsUnknownBackend) {
  SegmentOptions o;
  YamlReader r(YAML::Load("backend: cnn"), "cfg.yaml");
  EXPECT_THROW(o.visit(r), InputError);
  o.backend = SegmentBackend::kOnnx;
  o.onnx.model = "/nonexistent/model.onnx";
  EXPECT_THROW(make_ground_segmenter(o), InputError);
}

// ----------------------------------------------------------------- ONNX ----

class OnnxBackend : public ::testing::Test {
 protected:
  void SetUp() override {
    if (std::string(POPSLAM_TINY_ONNX_DIR).empty()) GTEST_SKIP() << "python3-onnx missing at configure time";
  }
  static std::string model(const char* f) { return std::string(POPSLAM_TINY_ONNX_DIR) + "/" + f; }
  // Left half blue (ground for the tiny nets: B > R), right half red.
  static cv::Mat half_blue() {
    cv::Mat img(120, 160, CV_8UC3, cv::Scalar(0, 0, 200));
    img(cv::Rect(0, 0, 80, 120)) = cv::Scalar(200, 0, 0);
    return img;
  }
};

TEST_F(OnnxBackend, TwoClassNetRunsAndResizesBack) {
  SegmentOptions o;
  o.backend = SegmentBackend::kOnnx;
  o.onnx.model = model("tiny_seg2.onnx");
  o.onnx.input_width = 80;
  o.onnx.input_height = 64;
  o.onnx.floor_classes = {1};
  auto seg = make_ground_segmenter(o);
  const SegmentationResult r = seg->segment(half_blue());
  ASSERT_TRUE(r.ok);
  ASSERT_EQ(r.mask.size(), cv::Size(160, 120));
  // Score difference 4 * (200 - 0) / 255 = 3.1: softmax 0.998 on the blue side.
  EXPECT_NEAR(r.probability.at<float>(60, 20), 1.0 / (1.0 + std::exp(-2 * 4 * 200.0 / 255)), 1e-3);
  cv::Mat expect(120, 160, CV_8UC1, cv::Scalar(0));
  expect(cv::Rect(0, 0, 80, 120)) = 255;
  // Bilinear resizing blurs only the columns next to the colour edge.
  EXPECT_GT(mask_iou(r.mask, expect), 0.97);
  // Floor class 0 selects the other half.
  o.onnx.floor_classes = {0};
  const SegmentationResult r0 = make_ground_segmenter(o)->segment(half_blue());
  EXPECT_LT(mask_iou(r0.mask, expect), 0.03);
}

TEST_F(OnnxBackend, OneChannelLogitNetAtHalfResolution) {
  OnnxSegmenterOptions o;
  o.model = model("tiny_seg1.onnx");
  o.input_width = 80;
  o.input_height = 64;
  OnnxGroundNet net(o);
  const cv::Mat p = net.probability(half_blue());
  ASSERT_EQ(p.size(), cv::Size(160, 120));
  EXPECT_GT(p.at<float>(60, 10), 0.95f);
  EXPECT_LT(p.at<float>(60, 150), 0.05f);
  EXPECT_TRUE(net.probability(cv::Mat()).empty());
  o.floor_classes = {5};  // ignored for a 1-channel output
  EXPECT_NO_THROW(OnnxGroundNet(o).probability(half_blue()));
}

TEST_F(OnnxBackend, BadModelFileIsAnInputError) {
  const fs::path d = temp_dir("badonnx");
  const std::string f = (d / "garbage.onnx").string();
  { std::ofstream(f) << "not a model"; }
  OnnxSegmenterOptions o;
  o.model = f;
  EXPECT_THROW(OnnxGroundNet{o}, InputError);
  o.model = model("tiny_seg2.onnx");
  o.floor_classes = {7};  // channel 7 of a 2-class output: told when the model is loaded
  EXPECT_THROW(OnnxGroundNet{o}, InputError);
}

// configs/segment_lines.yaml holds every option of the three structs with
// its default: reading it back gives the defaults, and unknown keys would throw.
TEST(ExampleConfig, ReadsBackAsDefaults) {
  const std::string path = POPSLAM_SOURCE_DIR "/configs/segment_lines.yaml";
  const YAML::Node root = YAML::LoadFile(path);
  SegmentOptions s;
  s.classical.w_edge = -1;  // must be overwritten by the file
  s.backend = SegmentBackend::kMasks;
  YamlReader rs(root["segment"], path);
  s.visit(rs);
  rs.finish();
  EXPECT_EQ(s.backend, SegmentBackend::kClassical);
  EXPECT_DOUBLE_EQ(s.classical.w_edge, ClassicalSegmenterOptions{}.w_edge);
  EXPECT_DOUBLE_EQ(s.classical.other_top_fraction, ClassicalSegmenterOptions{}.other_top_fraction);
  EXPECT_NO_THROW(s.check());
}
