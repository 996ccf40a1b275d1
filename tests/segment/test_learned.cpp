// Multi-class segmentation: the onnx backend's wall / ceiling class lists and
// the learned backend (learned_segmenter.h), on the committed fixture
// networks of tests/data/make_onnx_fixtures.py (seg4: logits {0, 4R', 4G',
// 4B'} of the normalised RGB, so every probability is known in closed form),
// and the shared teacher network on a real corridor image.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "popslam/eval/segmentation_eval.h"
#include "popslam/segment/class_upsampling.h"
#include "popslam/segment/ground_segmenter.h"
#include "popslam/segment/segment_classes.h"
#include "popslam/segment/shipped_model.h"
#include "../io/test_util.h"

using namespace popslam;
namespace fs = std::filesystem;

namespace {

std::string fixture(const char* f) { return std::string(POPSLAM_FIXTURE_DIR) + "/" + f; }

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("popslam_test_learned_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// BGR colours and the class seg4 gives them.
const cv::Scalar kRed(0, 0, 255), kGreen(0, 255, 0), kBlue(255, 0, 0), kBlack(0, 0, 0);

// Quadrants: red (floor) top-left, green (wall) top-right, blue (ceiling)
// bottom-left, black (other) bottom-right.
cv::Mat quadrants(int w, int h) {
  cv::Mat img(h, w, CV_8UC3, kBlack);
  img(cv::Rect(0, 0, w / 2, h / 2)) = kRed;
  img(cv::Rect(w / 2, 0, w - w / 2, h / 2)) = kGreen;
  img(cv::Rect(0, h / 2, w / 2, h - h / 2)) = kBlue;
  return img;
}

// Softmax of seg4's logits {0, 4R', 4G', 4B'} for an RGB colour (0..255).
std::array<double, 4> seg4_probs(double r, double g, double b) {
  const auto n = [](double x) { return (x - 127.5) / 127.5; };
  const std::array<double, 4> logit{0, 4 * n(r), 4 * n(g), 4 * n(b)};
  double sum = 0;
  std::array<double, 4> p;
  for (int c = 0; c < 4; ++c) sum += p[c] = std::exp(logit[c]);
  for (auto& x : p) x /= sum;
  return p;
}

// The network path alone (no colour-model fusion): the fixtures' outputs are
// known exactly, the classical model's are not.
LearnedSegmenterOptions learned(const char* model, ClassUpsampling up = ClassUpsampling::kBilinear) {
  LearnedSegmenterOptions o;
  o.model = fixture(model);
  o.upsampling = up;
  o.fusion = LearnedFusion::kNone;
  return o;
}

OnnxSegmenterOptions onnx_seg4() {
  OnnxSegmenterOptions o;
  o.model = fixture("seg4.onnx");
  o.input_width = 160;
  o.input_height = 120;
  o.mean = {127.5, 127.5, 127.5};
  o.scale = {127.5, 127.5, 127.5};
  o.floor_classes = {1};
  return o;
}

using test::input_error_of;

}  // namespace

TEST(LearnedBackend, FixtureNetGivesExactLabelsAndProbabilities) {
  auto seg = make_learned_segmenter(learned("seg4.onnx"));
  EXPECT_EQ(seg->name(), "learned");
  // At the network's own size both resizes are the identity: exact labels.
  const SegmentationResult r = seg->segment(quadrants(160, 120));
  ASSERT_TRUE(r.ok);
  ASSERT_EQ(r.labels.size(), cv::Size(160, 120));
  cv::Mat expect(120, 160, CV_8UC1, cv::Scalar(kClassOther));
  expect(cv::Rect(0, 0, 80, 60)) = kClassFloor;
  expect(cv::Rect(80, 0, 80, 60)) = kClassWall;
  expect(cv::Rect(0, 60, 80, 60)) = kClassCeiling;
  EXPECT_EQ(cv::countNonZero(r.labels != expect), 0);
  EXPECT_EQ(cv::countNonZero(r.mask != (expect == kClassFloor)), 0);
  EXPECT_EQ(cv::countNonZero(r.ceiling_mask != (expect == kClassCeiling)), 0);
  ASSERT_EQ(r.class_probability.type(), CV_32FC4);
  // Float softmax against double: 1e-5 is ~100 float ulps at these magnitudes.
  const auto p_red = seg4_probs(255, 0, 0), p_black = seg4_probs(0, 0, 0);
  for (int c = 0; c < 4; ++c) {
    EXPECT_NEAR(r.class_probability.at<cv::Vec4f>(30, 40)[c], p_red[c], 1e-5) << c;
    EXPECT_NEAR(r.class_probability.at<cv::Vec4f>(90, 120)[c], p_black[c], 1e-5) << c;
  }
  EXPECT_NEAR(r.probability.at<float>(30, 40), p_red[kClassFloor], 1e-5);
}

TEST(LearnedBackend, GuidedUpsamplingKeepsFlatRegionsExact) {
  // 640x480: the network sees 160x120 and guided upsampling brings it back;
  // far (> radius + one network pixel) from the quadrant edges everything is
  // constant, where the guided filter is the identity.
  const SegmentationResult r = make_learned_segmenter(learned("seg4.onnx", ClassUpsampling::kGuided))->segment(quadrants(640, 480));
  ASSERT_TRUE(r.ok);
  ASSERT_EQ(r.labels.size(), cv::Size(640, 480));
  EXPECT_EQ(r.labels.at<uchar>(100, 100), kClassFloor);
  EXPECT_EQ(r.labels.at<uchar>(100, 500), kClassWall);
  EXPECT_EQ(r.labels.at<uchar>(400, 100), kClassCeiling);
  EXPECT_EQ(r.labels.at<uchar>(400, 500), kClassOther);
  const auto p_green = seg4_probs(0, 255, 0);
  for (int c = 0; c < 4; ++c) EXPECT_NEAR(r.class_probability.at<cv::Vec4f>(100, 500)[c], p_green[c], 1e-4) << c;
  // Probabilities sum to 1 everywhere, edges included (renormalised).
  std::vector<cv::Mat> ch;
  cv::split(r.class_probability, ch);
  double lo, hi;
  cv::minMaxLoc(ch[0] + ch[1] + ch[2] + ch[3], &lo, &hi);
  EXPECT_NEAR(lo, 1.0, 1e-4);
  EXPECT_NEAR(hi, 1.0, 1e-4);
}

TEST(LearnedBackend, SmallAndGreyImages) {
  auto seg = make_learned_segmenter(learned("seg4.onnx", ClassUpsampling::kGuided));
  // Smaller than the network input: resized up and back.
  const SegmentationResult small = seg->segment(cv::Mat(30, 40, CV_8UC3, kRed));
  ASSERT_TRUE(small.ok);
  EXPECT_EQ(small.labels.size(), cv::Size(40, 30));
  EXPECT_EQ(cv::countNonZero(small.labels != kClassFloor), 0);
  EXPECT_EQ(cv::countNonZero(small.mask), 40 * 30);
  // Grey 1-channel: fed as R = G = B.
  const SegmentationResult grey = seg->segment(cv::Mat(120, 160, CV_8UC1, cv::Scalar(40)));
  ASSERT_TRUE(grey.ok);
  const auto p = seg4_probs(40, 40, 40);  // all logits -2.7 but other's 0: other
  for (int c = 0; c < 4; ++c) EXPECT_NEAR(grey.class_probability.at<cv::Vec4f>(60, 80)[c], p[c], 1e-4) << c;
  EXPECT_EQ(grey.labels.at<uchar>(60, 80), kClassOther);
  // Not an image: a warning, no exception.
  const SegmentationResult bad = seg->segment(cv::Mat());
  EXPECT_FALSE(bad.ok);
  EXPECT_FALSE(bad.warnings.empty());
}

TEST(LearnedBackend, HorizonBoundRemovesFloorAboveTheHorizon) {
  // All red: the network calls every pixel floor. A level camera 1 m up
  // (fx = fy = 500, principal point at the centre) has its horizon at row cy
  // = 239.5; 2 deg above it is 500 tan(2 deg) = 17.46 px higher on the
  // central column, so floor is kept from row 222.04 down (row 223 on).
  const Camera cam(500, 500, 319.5, 239.5, 640, 480);
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  SegmentationHints h;
  h.camera = cam;
  h.T_world_cam = SE3(Eigen::Quaterniond(R), Eigen::Vector3d(0, 0, 1));
  LearnedSegmenterOptions o = learned("seg4.onnx");
  auto seg = make_learned_segmenter(o);
  const cv::Mat red(480, 640, CV_8UC3, kRed);
  const SegmentationResult r = seg->segment(red, h);
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.mask.at<uchar>(222, 320), 0);
  EXPECT_EQ(r.mask.at<uchar>(223, 320), 255);
  EXPECT_EQ(cv::countNonZero(r.mask(cv::Rect(0, 0, 640, 215))), 0);
  EXPECT_EQ(cv::countNonZero(r.mask(cv::Rect(0, 230, 640, 250))), 640 * 250);
  // Above, the floor's mass went to the other classes in proportion: other wins.
  EXPECT_EQ(r.labels.at<uchar>(100, 320), kClassOther);
  EXPECT_FLOAT_EQ(r.probability.at<float>(100, 320), 0.f);
  const cv::Vec4f p = r.class_probability.at<cv::Vec4f>(100, 320);
  EXPECT_NEAR(p[0] + p[1] + p[2] + p[3], 1.0, 1e-5);
  // Off (negative margin), or without a pose: all floor.
  o.horizon_margin_deg = -1;
  EXPECT_EQ(cv::countNonZero(make_learned_segmenter(o)->segment(red, h).mask), 640 * 480);
  EXPECT_EQ(cv::countNonZero(seg->segment(red).mask), 640 * 480);
}

// A vertical colour step (red floor left, green wall right) in a 640x480
// image through seg4_pool4, whose output is 16x coarser than the image
// (160x120 input, 4x4 pool); the floor-wall boundary on a row is where the
// labels change. Over every edge position within one coarse cell (columns
// 320..335): bilinear interpolation of the 40x30 probabilities puts the
// boundary where the interpolated masses cross, which the softmax's
// non-linearity moves off the edge (measured up to 4 px); guided upsampling
// (radius 16 = one coarse cell, so a window spans the whole interpolation
// blur) snaps it to the grey-level edge (measured: exact at every position;
// 1 px allowed for the filter's window averaging).
TEST(LearnedBackend, GuidedUpsamplingKeepsAnEdgeSharp) {
  const auto worst_error = [](ClassUpsampling up) {
    LearnedSegmenterOptions o = learned("seg4_pool4.onnx", up);
    o.guided_radius = 16;
    auto seg = make_learned_segmenter(o);
    int worst = 0;
    for (int edge = 320; edge < 336; ++edge) {
      cv::Mat img(480, 640, CV_8UC3, kGreen);
      img(cv::Rect(0, 0, edge, 480)) = kRed;
      const SegmentationResult r = seg->segment(img);
      EXPECT_TRUE(r.ok);
      int first_wall = 0;
      while (first_wall < 640 && r.labels.at<uchar>(240, first_wall) == kClassFloor) ++first_wall;
      // No floor right of the boundary (the labels follow the floor mask; in a
      // bilinear blend "other" can outweigh wall for a few pixels there).
      EXPECT_EQ(cv::countNonZero(r.labels.row(240).colRange(first_wall, 640) == kClassFloor), 0) << edge;
      EXPECT_EQ(r.labels.at<uchar>(240, 639), kClassWall) << edge;
      worst = std::max(worst, std::abs(first_wall - edge));
    }
    return worst;
  };
  EXPECT_LE(worst_error(ClassUpsampling::kGuided), 1);
  EXPECT_GE(worst_error(ClassUpsampling::kBilinear), 4);
}

TEST(LearnedBackend, BadModelsAreInputErrorsNamingTheFile) {
  const auto msg = [](const std::string& model) {
    LearnedSegmenterOptions o;
    o.model = model;
    return input_error_of([&] { make_learned_segmenter(o); });
  };
  const std::string two = msg(fixture("seg2.onnx"));
  EXPECT_NE(two.find("seg2.onnx"), std::string::npos) << two;
  EXPECT_NE(two.find("2 channels, expected 4"), std::string::npos) << two;
  const std::string flat = msg(fixture("seg_flat.onnx"));
  EXPECT_NE(flat.find("seg_flat.onnx"), std::string::npos) << flat;
  EXPECT_NE(flat.find("N x C x h x w"), std::string::npos) << flat;
  const std::string missing = msg("/nonexistent/segnet.onnx");
  EXPECT_NE(missing.find("/nonexistent/segnet.onnx: ONNX model file not found"), std::string::npos) << missing;
  const fs::path d = temp_dir("corrupt");
  const std::string corrupt = (d / "corrupt.onnx").string();
  {
    // The first half of a valid model: a truncated download.
    std::ifstream in(fixture("seg4.onnx"), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    std::ofstream(corrupt, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  const std::string bad = msg(corrupt);
  EXPECT_NE(bad.find(corrupt + ": cannot load ONNX model"), std::string::npos) << bad;
  LearnedSegmenterOptions o;
  EXPECT_THROW(
      {
        o.model = corrupt;
        make_learned_segmenter(o);
      },
      InputError);
  // Options.
  o = LearnedSegmenterOptions{};
  o.guided_radius = 0;
  EXPECT_THROW(o.check(), Error);
  o = LearnedSegmenterOptions{};
  o.scale = {1, 1};
  EXPECT_THROW(o.check(), Error);
}

TEST(LearnedBackend, ShippedModelSearch) {
  // $POPSLAM_MODEL_DIR comes first.
  const fs::path d = temp_dir("models");
  fs::copy_file(fixture("seg4.onnx"), d / kLearnedModelFile);
  ASSERT_EQ(::setenv("POPSLAM_MODEL_DIR", d.c_str(), 1), 0);
  EXPECT_EQ(find_shipped_model(kLearnedModelFile), (d / kLearnedModelFile).string());
  SegmentOptions so;
  so.backend = SegmentBackend::kLearned;  // model "" = the shipped one
  so.learned.fusion = LearnedFusion::kNone;
  EXPECT_EQ(make_ground_segmenter(so)->segment(quadrants(160, 120)).labels.at<uchar>(0, 0), kClassFloor);
  // Not found: the error lists every folder looked in.
  const std::string e = input_error_of([] { find_shipped_model("no_such_model.onnx"); });
  ::unsetenv("POPSLAM_MODEL_DIR");
  EXPECT_NE(e.find("no_such_model.onnx: shipped model not found"), std::string::npos) << e;
  EXPECT_NE(e.find(d.string()), std::string::npos) << e;
  EXPECT_NE(e.find("share/popslam/models"), std::string::npos) << e;
  EXPECT_NE(e.find(POPSLAM_SOURCE_DIR "/models"), std::string::npos) << e;
  EXPECT_EQ(model_search_dirs().size(), 2u);  // without the variable
}

TEST(OnnxClasses, ClassListsGiveLabelsAndKeepTheFloorIdentical) {
  SegmentOptions o;
  o.backend = SegmentBackend::kOnnx;
  o.onnx = onnx_seg4();
  const cv::Mat img = quadrants(640, 480);
  const SegmentationResult floor_only = make_ground_segmenter(o)->segment(img);
  ASSERT_TRUE(floor_only.ok);
  EXPECT_TRUE(floor_only.labels.empty());
  EXPECT_TRUE(floor_only.ceiling_mask.empty());
  o.onnx.wall_classes = {2};
  o.onnx.ceiling_classes = {3};
  const SegmentationResult classes = make_ground_segmenter(o)->segment(img);
  ASSERT_TRUE(classes.ok);
  // The floor is computed the same way with or without the other classes: bit-identical.
  EXPECT_EQ(cv::norm(classes.probability, floor_only.probability, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::countNonZero(classes.mask != floor_only.mask), 0);
  EXPECT_EQ(classes.labels.at<uchar>(100, 100), kClassFloor);
  EXPECT_EQ(classes.labels.at<uchar>(100, 500), kClassWall);
  EXPECT_EQ(classes.labels.at<uchar>(400, 100), kClassCeiling);
  EXPECT_EQ(classes.labels.at<uchar>(400, 500), kClassOther);
  EXPECT_EQ(classes.ceiling_mask.at<uchar>(400, 100), 255);
  // Groups: floor {1, 2} sums the two channels' softmax mass.
  o.onnx.floor_classes = {1, 2};
  o.onnx.wall_classes = {};
  const auto p = seg4_probs(0, 255, 0);
  const SegmentationResult merged = make_ground_segmenter(o)->segment(img);
  EXPECT_NEAR(merged.class_probability.at<cv::Vec4f>(100, 500)[kClassFloor], p[1] + p[2], 1e-5);
  EXPECT_NEAR(merged.class_probability.at<cv::Vec4f>(100, 500)[kClassWall], 0.0, 1e-9);
  EXPECT_EQ(merged.labels.at<uchar>(100, 500), kClassFloor);
}

TEST(OnnxClasses, BadClassListsAndOutputs) {
  OnnxSegmenterOptions o = onnx_seg4();
  o.wall_classes = {1};  // also a floor class
  EXPECT_THROW(o.check(), Error);
  o.wall_classes = {2};
  o.ceiling_classes = {2};
  EXPECT_THROW(o.check(), Error);
  o.ceiling_classes = {7};  // seg4 has 4 channels
  const std::string e = input_error_of([&] { OnnxGroundNet net(o); });
  EXPECT_NE(e.find("seg4.onnx: class 7 >= output channels 4"), std::string::npos) << e;
  o = onnx_seg4();
  o.model = fixture("seg_flat.onnx");
  EXPECT_THROW(OnnxGroundNet{o}, InputError);
}

// The shared teacher (32 ADE20K classes) through the onnx backend with the
// class ids of its README: the floor mask is the same as with the floor
// classes alone, and the corridor's walls and ceiling are labelled.
TEST(OnnxClasses, TeacherOnACorridorImage) {
  const std::string model = POPSLAM_SHARED_DIR "/models/ade20k_deeplabv3_mnv2/ade20k_deeplabv3_mnv2_320x240.onnx";
  const std::string image = POPSLAM_SHARED_DIR "/data/popup_corridor_samples/rgb_0115.png";
  if (!fs::exists(model) || !fs::exists(image)) GTEST_SKIP() << "shared teacher or corridor sample missing";
  SegmentOptions o;
  o.backend = SegmentBackend::kOnnx;
  o.onnx.model = model;
  o.onnx.mean = {127.5, 127.5, 127.5};
  o.onnx.scale = {127.5, 127.5, 127.5};
  o.onnx.floor_classes = {4, 29};
  const cv::Mat img = cv::imread(image, cv::IMREAD_COLOR);
  const SegmentationResult floor_only = make_ground_segmenter(o)->segment(img);
  o.onnx.wall_classes = {1};
  o.onnx.ceiling_classes = {6};
  const SegmentationResult r = make_ground_segmenter(o)->segment(img);
  ASSERT_TRUE(r.ok && floor_only.ok);
  EXPECT_EQ(cv::countNonZero(r.mask != floor_only.mask), 0);
  const double n = static_cast<double>(img.total());
  // A corridor seen along its axis: walls both sides (> 10% of the image,
  // a loose bound on a real network) and the floor of its label mask.
  EXPECT_GT(cv::countNonZero(r.labels == kClassWall) / n, 0.10);
  const cv::Mat gt = cv::imread(POPSLAM_SHARED_DIR "/data/popup_corridor_samples/label_0115.png", cv::IMREAD_GRAYSCALE);
  std::printf("teacher rgb_0115: floor IoU %.3f, wall %.3f, ceiling %.3f of the image\n",
              mask_iou(r.mask, gt > 127), cv::countNonZero(r.labels == kClassWall) / n,
              cv::countNonZero(r.ceiling_mask) / n);
  EXPECT_GT(mask_iou(r.mask, gt > 127), 0.85);
}

TEST(ClassUpsampling, GuidedFollowsTheGuideBilinearDoesNot) {
  // Direct: a 10x10 probability step (columns < 5 = 1) upsampled 8x to
  // 80x80 along a guide whose edge is at column 44 (not 40, where bilinear
  // puts the crossing): guided moves the 0.5 crossing to the guide's edge.
  cv::Mat low(10, 10, CV_32F, cv::Scalar(0));
  low(cv::Rect(0, 0, 5, 10)) = 1.f;
  const std::vector<cv::Mat> two{low, 1.0 - low};
  cv::Mat guide(80, 80, CV_8UC1, cv::Scalar(200));
  guide(cv::Rect(0, 0, 44, 80)) = 50;
  const auto crossing = [](const cv::Mat& p) {
    int u = 0;
    while (u < p.cols && p.at<float>(40, u) > 0.5f) ++u;
    return u;
  };
  EXPECT_EQ(crossing(upsample_bilinear(two, guide.size())[0]), 40);
  // The window averaging of the filter's coefficients leaves the crossing
  // at most 1 px off the guide's edge (measured: 43).
  EXPECT_LE(std::abs(crossing(upsample_guided(two, guide, 8, 1e-3)[0]) - 44), 1);
}

// The shipped network (models/segnet_fwc.onnx, trained on synthetic scenes
// and a real corridor that is not this one) on the four corridor samples with
// their ground masks. Measured with the committed model: floor IoU 0.787
// network alone and fused with the colour model (0.643 classical alone).
// Bound 0.70: the classical's figure plus about 40 % of the gain, so a model
// that lost its corridor floors fails while a retrained one of similar
// quality passes; and the labels must agree with the masks.
TEST(LearnedBackend, ShippedModelFindsCorridorFloors) {
  const std::string dir = POPSLAM_SHARED_DIR "/data/popup_corridor_samples";
  if (!fs::exists(dir)) GTEST_SKIP() << "corridor samples missing";
  const auto samples = load_labelled_samples(dir);
  ASSERT_EQ(samples.size(), 4u);
  for (LearnedFusion fusion : {LearnedFusion::kNone, LearnedFusion::kClassical}) {
    SegmentOptions so;
    so.backend = SegmentBackend::kLearned;
    so.learned.fusion = fusion;
    auto seg = make_ground_segmenter(so);
    const SegmentationScore s = evaluate_segmentation(*seg, samples, "corridor");
    EXPECT_EQ(s.n_failed, 0);
    EXPECT_GT(s.mean_iou, 0.70) << enum_name(fusion);
    const SegmentationResult r = seg->segment(samples[0].bgr);
    EXPECT_EQ(cv::countNonZero((r.labels == kClassFloor) != r.mask), 0) << enum_name(fusion);
    EXPECT_EQ(cv::countNonZero((r.labels == kClassCeiling) != r.ceiling_mask), 0) << enum_name(fusion);
  }
}
