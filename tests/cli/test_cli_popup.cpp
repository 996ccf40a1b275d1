// `popslam popup` end to end: the real binary on a real corridor sample with
// its ground mask, with and without ceiling evidence, and on bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "cli_run.h"

namespace popslam {
namespace {

namespace fs = std::filesystem;
const std::string kCorridor = std::string(POPSLAM_SHARED_DIR) + "/data/popup_corridor_samples/";

// rgb_0115's intrinsics (data README), a camera about 1 m high.
fs::path corridor_camera() {
  const fs::path p = testing::cli_temp_dir() / "camera.yaml";
  std::ofstream(p) << "fx: 570.3422\nfy: 570.3422\ncx: 319.5\ncy: 239.5\nwidth: 640\nheight: 480\n";
  return p;
}

std::string popup_args(const fs::path& out) {
  return "popup --image " + testing::quote(kCorridor + "rgb_0115.png") + " --mask " +
         testing::quote(kCorridor + "label_0115.png") + " --camera " + testing::quote(corridor_camera().string()) +
         " --height 1.0 --out " + testing::quote(out.string());
}

nlohmann::json planes(const fs::path& out) { return nlohmann::json::parse(testing::slurp(out / "planes.json")); }

TEST(CliPopup, WritesEveryOutputWithWallsFromTheFloor) {
  const fs::path out = testing::cli_temp_dir() / "out";
  const testing::CliRun r = testing::run_cli(popup_args(out));
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"depth.png", "labels.png", "overlay.png", "cloud.ply", "planes.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  int walls = 0;
  const auto j = planes(out);
  for (const auto& p : j["planes"]) {
    if (p["label"] != "wall") continue;
    ++walls;
    EXPECT_EQ(p["edge_height"].get<double>(), 0.0);  // no ceiling evidence: floor contacts only
  }
  EXPECT_GE(walls, 2);  // the corridor's side walls and its end
  const cv::Mat labels = cv::imread((out / "labels.png").string(), cv::IMREAD_UNCHANGED);
  double lo = 0, hi = 0;
  cv::minMaxLoc(labels, &lo, &hi);
  EXPECT_LE(hi, 2.0);  // ground and walls, no ceiling
}

TEST(CliPopup, CeilingEvidenceAddsTheCeilingAndItsWalls) {
  const fs::path out = testing::cli_temp_dir() / "out";
  const testing::CliRun r = testing::run_cli(popup_args(out) + " --ceiling-classical --ceiling-height 2.6");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = planes(out);
  int ceilings = 0, full = 0, from_ceiling = 0;
  for (const auto& p : j["planes"]) {
    const auto& c = p["plane_world"];  // unit quaternion coefficients: offset c3 / |n|
    if (p["label"] == "ceiling") {
      ++ceilings;
      EXPECT_NEAR(-c[3].get<double>() / std::hypot(c[0].get<double>(), c[1].get<double>(), c[2].get<double>()), 2.6, 1e-9);
    } else if (p["label"] == "wall") {
      const double h = p["edge_height"].get<double>();
      EXPECT_TRUE(h == 0.0 || h == 2.6) << h;
      from_ceiling += h == 2.6;
      // No wall reaches above the ceiling; the uncut ones end at it
      // (polygon_world is bottom, bottom, top, top).
      const double top = p["polygon_world"][2][2].get<double>();
      EXPECT_LE(top, 2.6 + 1e-9);
      full += p["top_height"].get<double>() == 0.0 && std::abs(top - 2.6) < 1e-9;
      // A good wall with an object top has a top group (faces of one object share it).
      if (p["good"].get<bool>()) EXPECT_EQ(p["top_group"].get<int>() >= 0, p["top_height"].get<double>() > 0);
    }
  }
  EXPECT_EQ(ceilings, 1);
  EXPECT_GT(full, 0);
  EXPECT_GT(from_ceiling, 0);
  const cv::Mat labels = cv::imread((out / "labels.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_GT(cv::countNonZero(labels == 3), 0);
  // The height unknown: the end wall's foot on its skirting's lower line
  // (popup.contact_drop_px) shows both its contacts, and the ceiling's
  // height comes from it (2.07 m above the floor at the given 1.0 m camera
  // height). With the foot on the skirting's top line instead no wall shows
  // both: no ceiling, and planes.json says why.
  const fs::path out2 = testing::cli_temp_dir() / "out2";
  ASSERT_EQ(testing::run_cli(popup_args(out2) + " --ceiling-classical").code, 0);
  const auto j2 = planes(out2);
  int found = 0;
  for (const auto& p : j2["planes"]) found += p["label"] == "ceiling";
  EXPECT_EQ(found, 1);
  const fs::path cfg = testing::cli_temp_dir() / "no_drop.yaml";
  {
    std::ofstream f(cfg);
    f << "popup:\n  contact_drop_px: 0\n";
  }
  const fs::path out3 = testing::cli_temp_dir() / "out3";
  ASSERT_EQ(testing::run_cli(popup_args(out3) + " --ceiling-classical --config " + testing::quote(cfg.string())).code, 0);
  const auto j3 = planes(out3);
  bool said = false;
  for (const auto& w : j3["warnings"]) said |= w.get<std::string>().find("ceiling height unknown") != std::string::npos;
  EXPECT_TRUE(said);
  for (const auto& p : j3["planes"]) EXPECT_NE(p["label"], "ceiling");
}

TEST(CliPopup, BadCeilingInputFailsWithAClearMessage) {
  const fs::path out = testing::cli_temp_dir() / "out";
  const testing::CliRun missing = testing::run_cli(popup_args(out) + " --ceiling-mask /nonexistent/ceiling.png");
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("/nonexistent/ceiling.png"), std::string::npos) << missing.err;
  const testing::CliRun both =
      testing::run_cli(popup_args(out) + " --ceiling-classical --ceiling-mask " + testing::quote(kCorridor + "label_0115.png"));
  EXPECT_NE(both.code, 0);
  EXPECT_NE(both.err.find("excludes"), std::string::npos) << both.err;
}

// popup-eval with the learned backend's own ceiling: run on the first two
// ICL frames (with a ceiling in view) it pops the ceiling up from the
// segmenter's mask; with GT floor masks there is no segmenter to ask.
TEST(CliPopupEval, CeilingFromTheLearnedSegmenter) {
  const std::string icl = POPSLAM_SHARED_DIR "/data/icl_office_kt3";
  if (!fs::exists(icl)) GTEST_SKIP() << "ICL missing";
  const testing::CliRun r =
      testing::run_cli("popup-eval --dataset " + testing::quote(icl) + " --camera icl --seg learned --ceiling segmenter --max-frames 2");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("ceiling (segmenter): 2 frames popped with one"), std::string::npos) << r.out;
  const testing::CliRun gt =
      testing::run_cli("popup-eval --dataset " + testing::quote(icl) + " --camera icl --seg gt --ceiling segmenter --max-frames 2");
  EXPECT_EQ(gt.code, 2);
  EXPECT_NE(gt.err.find("--ceiling segmenter needs a segmenter"), std::string::npos) << gt.err;
}

}  // namespace
}  // namespace popslam
