// `popslam eval-segment` end to end: the real binary on the shared corridor
// samples and TUM fr3/cabinet keyframes, checked against the library, and on
// bad input (exit code 2, message naming the problem).
#include <gtest/gtest.h>

#include "cli_run.h"
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>

#include "popslam/eval/segmentation_eval.h"
#include "popslam/segment/classical_segmenter.h"
#include "popslam/segment/colour_oracle.h"
#include "popslam/segment/ground_segmenter.h"

namespace popslam {
namespace {

namespace fs = std::filesystem;
const std::string kData = std::string(POPSLAM_SHARED_DIR) + "/data/";

using testing::CliRun;
using testing::quote;
using testing::slurp;
CliRun run(const std::string& args) { return testing::run_cli(args); }

}  // namespace

// The GT label masks scored as predictions: IoU, precision and recall are
// exactly 1 on every frame (a check of the matching and the scoring path).
TEST(CliSegment, LabelMasksAgainstThemselvesScoreOne) {
  const std::string dir = kData + "popup_corridor_samples";
  const CliRun r = run("eval-segment --dataset " + quote(dir) + " --masks " + quote(dir) +
                       " --masks-prefix label_ --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["segmenter"], "masks");
  EXPECT_EQ(j["frames"], 4);
  EXPECT_EQ(j["failed"], 0);
  EXPECT_DOUBLE_EQ(j["mean_iou"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(j["mean_precision"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(j["mean_recall"].get<double>(), 1.0);
  ASSERT_EQ(j["per_frame"].size(), 4u);
  EXPECT_EQ(j["per_frame"][0]["name"], "rgb_0050");
  // --overlays writes the library's overlay of every frame (here of a
  // prediction equal to the GT).
  const fs::path ov = testing::cli_temp_root() / "seg_overlays";
  fs::remove_all(ov);
  const CliRun w = run("eval-segment --dataset " + quote(dir) + " --masks " + quote(dir) +
                       " --masks-prefix label_ --overlays " + quote(ov.string()));
  ASSERT_EQ(w.code, 0) << w.err;
  const auto samples = load_labelled_samples(dir);
  ASSERT_EQ(samples.size(), 4u);
  for (const auto& smp : samples) {
    const cv::Mat got = cv::imread((ov / ("overlay_" + smp.name + ".png")).string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(got.empty()) << smp.name;
    const cv::Mat want = draw_segmentation_overlay(smp.bgr, smp.gt, smp.gt, smp.valid);
    ASSERT_EQ(got.size(), want.size());
    EXPECT_EQ(cv::norm(got, want, cv::NORM_INF), 0.0) << smp.name;
  }
  fs::remove_all(ov);
}

// The classical backend through the CLI gives the library's numbers (the
// method is deterministic, so they agree to printing precision).
TEST(CliSegment, ClassicalMatchesLibraryOnCorridorAndCabinet) {
  auto seg = make_ground_segmenter(SegmentOptions{});
  {
    const std::string dir = kData + "popup_corridor_samples";
    const SegmentationScore lib = evaluate_segmentation(*seg, load_labelled_samples(dir));
    const CliRun r = run("eval-segment --dataset " + quote(dir) + " --json");
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["segmenter"], "classical");
    EXPECT_EQ(j["set"], "popup_corridor_samples");
    EXPECT_NEAR(j["mean_iou"].get<double>(), lib.mean_iou, 1e-12);
    EXPECT_NEAR(j["median_iou"].get<double>(), lib.median_iou, 1e-12);
    EXPECT_NEAR(j["mean_recall"].get<double>(), lib.mean_recall, 1e-12);
  }
  {
    const std::string dir = kData + "tum_fr3_cabinet_keyframes";
    DepthGtOptions dg;
    dg.max_frames = 4;
    const SegmentationScore lib = evaluate_segmentation(*seg, load_depth_gt_samples(dir, dg));
    const CliRun r = run("eval-segment --dataset " + quote(dir) + " --camera tum-fr3 --max-frames 4");
    ASSERT_EQ(r.code, 0) << r.err;
    // Text output: "mean_iou 0.8123" lines, 4 decimals.
    std::istringstream is(r.out);
    std::string key;
    double val = NAN, miou = NAN;
    int frames = -1;
    while (is >> key) {
      if (key == "set" || key == "segmenter") {
        is >> key;
        continue;
      }
      is >> val;
      if (key == "mean_iou") miou = val;
      if (key == "frames") frames = static_cast<int>(val);
    }
    EXPECT_EQ(frames, 4);
    EXPECT_NEAR(miou, lib.mean_iou, 0.5e-4);
  }
}

// The oracles through the CLI: the library's colour oracle and the classical
// model with GT colour models, on the corridor samples (deterministic).
TEST(CliSegment, OraclesMatchTheLibrary) {
  const std::string dir = kData + "popup_corridor_samples";
  const auto samples = load_labelled_samples(dir);
  const SegmentationScore colour = evaluate_segmentation(
      [](const SegmentationSample& s) { return colour_oracle_mask(s.bgr, oracle_labels(s.gt, s.valid), 16); }, samples);
  const CliRun c = run("eval-segment --dataset " + quote(dir) + " --seg colour-oracle --oracle-bins 16 --json");
  ASSERT_EQ(c.code, 0) << c.err;
  const auto jc = nlohmann::json::parse(c.out);
  EXPECT_EQ(jc["segmenter"], "colour-oracle-16");
  EXPECT_NEAR(jc["mean_iou"].get<double>(), colour.mean_iou, 1e-12);
  const SegmentationScore classical = evaluate_segmentation(
      [](const SegmentationSample& s) {
        return segment_floor_classical(s.bgr, {}, std::nullopt, std::nullopt, oracle_labels(s.gt, s.valid)).mask;
      },
      samples);
  const CliRun k = run("eval-segment --dataset " + quote(dir) + " --seg classical-oracle --json");
  ASSERT_EQ(k.code, 0) << k.err;
  const auto jk = nlohmann::json::parse(k.out);
  EXPECT_EQ(jk["segmenter"], "classical-oracle");
  EXPECT_NEAR(jk["mean_iou"].get<double>(), classical.mean_iou, 1e-12);
  // The GT colour models change the result (else the option did nothing).
  auto seg = make_ground_segmenter(SegmentOptions{});
  EXPECT_GT(std::abs(classical.mean_iou - evaluate_segmentation(*seg, samples).mean_iou), 0.01);
}

// ICL kt3 lists more images than the shared folder holds: the reader's
// warning must not end up in the JSON on stdout.
TEST(CliSegment, IclJsonIsOneObjectOnStdout) {
  const CliRun r = run("eval-segment --dataset " + quote(kData + "icl_office_kt3") + " --max-frames 3 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["frames"], 3);
  EXPECT_EQ(j["failed"], 0);
  for (const auto& f : j["per_frame"]) {
    EXPECT_GE(f["iou"].get<double>(), 0.0);
    EXPECT_LE(f["iou"].get<double>(), 1.0);
  }
}

// Every command logs to stderr: the text figures on stdout stay parseable
// (the scripts read them with awk) while the reader's warning is still shown.
TEST(CliSegment, WarningsGoToStderrNotStdout) {
  const CliRun r = run("eval-segment --dataset " + quote(kData + "icl_office_kt3") + " --max-frames 2");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.find("warning"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("mean_iou"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("associations.txt"), std::string::npos) << r.err;
}

TEST(CliSegment, BadInputExitsWithTwo) {
  const CliRun missing = run("eval-segment --dataset /nonexistent/popslam_seg_dir");
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("/nonexistent/popslam_seg_dir"), std::string::npos) << missing.err;
  const CliRun no_masks = run("eval-segment --dataset " + quote(kData + "popup_corridor_samples") + " --seg masks");
  EXPECT_EQ(no_masks.code, 2);
  EXPECT_NE(no_masks.err.find("--masks"), std::string::npos) << no_masks.err;
  const CliRun level = run("eval-segment --dataset " + quote(kData + "popup_corridor_samples") + " --level-height 1");
  EXPECT_EQ(level.code, 2);
  EXPECT_NE(level.err.find("--camera"), std::string::npos) << level.err;
}

// A model that breaks the backend's contract, or is not a model: exit 2
// with one "error: FILE: ..." line and nothing on stdout.
TEST(CliSegment, BadModelExitsWithTwo) {
  const std::string data = " --dataset " + quote(kData + "popup_corridor_samples");
  const std::string two = std::string(POPSLAM_FIXTURE_DIR) + "/seg2.onnx";
  const CliRun r = run("eval-segment" + data + " --seg learned --onnx " + quote(two));
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "error: " + two + ": output has 2 channels, expected 4\n");
  EXPECT_TRUE(r.out.empty()) << r.out;
  const fs::path d = testing::cli_temp_dir();
  const std::string junk = (d / "junk.onnx").string();
  { std::ofstream(junk) << "not a model"; }
  const CliRun c = run("eval-segment" + data + " --seg onnx --onnx " + quote(junk));
  EXPECT_EQ(c.code, 2);
  EXPECT_EQ(c.err.rfind("error: " + junk + ": cannot load ONNX model", 0), 0u) << c.err;
  EXPECT_EQ(std::count(c.err.begin(), c.err.end(), '\n'), 1) << c.err;
}

// The learned backend end to end on two TUM cabinet keyframes with the
// 4-class fixture network: wall IoU is reported (the cabinet sequence shows
// walls and cabinet sides, no ceiling).
TEST(CliSegment, LearnedReportsWallAndCeiling) {
  const std::string model = std::string(POPSLAM_FIXTURE_DIR) + "/seg4.onnx";
  const CliRun r = run("eval-segment --dataset " + quote(kData + "tum_fr3_cabinet_keyframes") +
                       " --seg learned --max-frames 2 --json --onnx " + quote(model));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["segmenter"], "learned");
  EXPECT_EQ(j["frames"], 2);
  EXPECT_EQ(j["wall_frames"], 2);
  EXPECT_TRUE(j["wall_iou"].is_number());
  EXPECT_EQ(j["ceiling_frames"], 0);
  EXPECT_TRUE(j["ceiling_iou"].is_null());
  EXPECT_TRUE(j["per_frame"][0]["wall_iou"].is_number());
}

}  // namespace popslam
