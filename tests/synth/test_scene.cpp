#include <gtest/gtest.h>

#include <algorithm>

#include <filesystem>
#include <fstream>

#include "popslam/core/error.h"
#include "popslam/synth/scene.h"
#include "popslam/synth/walk.h"

using namespace popslam;
using namespace popslam::synth;

namespace {

// Expects parse_scene(text) to throw an InputError at `line` whose message
// contains `needle`.
void expect_error(const std::string& text, int line, const std::string& needle) {
  try {
    parse_scene(text, "bad.yaml");
    FAIL() << "no error for:\n" << text;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "bad.yaml");
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind("bad.yaml:" + std::to_string(line) + ":", 0), 0u) << e.what();
  }
}

const char* kFloor = "floor:\n  - polygon: [[0,0],[4,0],[4,3],[0,3],[0,0]]\n";

}  // namespace

TEST(SynthScene, ParsesMinimalScene) {
  const Scene s = parse_scene(std::string(kFloor) +
                                  "walls:\n  - points: [[0,0],[4,0],[4,3]]\n    height: 2.4\n"
                                  "path:\n  points: [[1,1],[3,1]]\n",
                              "mem");
  ASSERT_EQ(s.floor.size(), 1u);
  EXPECT_EQ(s.floor[0].points.size(), 4u);  // closing vertex dropped
  ASSERT_EQ(s.walls.size(), 1u);
  EXPECT_FALSE(s.walls[0].closed);
  EXPECT_DOUBLE_EQ(s.walls[0].height, 2.4);
  const CompiledScene c = compile_scene(s);
  // floor + 2 wall segments, no baseboard.
  EXPECT_EQ(c.faces.size(), 3u);
  EXPECT_EQ(c.planes.size(), 3u);
  EXPECT_EQ(c.planes[0].label, FaceLabel::kGround);
  EXPECT_NEAR(c.planes[0].plane.normal().z(), 1.0, 1e-12);
  EXPECT_NEAR(c.planes[0].plane.offset(), 0.0, 1e-12);
}

TEST(SynthScene, UnknownKeyNamesLine) {
  expect_error(std::string(kFloor) + "walls:\n  - points: [[0,0],[1,0]]\n    hieght: 2\n", 5, "unknown key 'hieght'");
  expect_error(std::string(kFloor) + "lamps: []\n", 3, "unknown key 'lamps'");
}

TEST(SynthScene, NonClosedFloorPolygonNamesLine) {
  expect_error("name: x\nfloor:\n  - polygon: [[0,0],[4,0],[4,3],[0,3]]\n", 3, "not closed");
}

TEST(SynthScene, SelfIntersectingFloorIsAnError) {
  expect_error("floor:\n  - polygon: [[0,0],[4,3],[4,0],[0,3],[0,0]]\n", 2, "intersects itself");
}

TEST(SynthScene, ZeroHeightWallNamesLine) {
  expect_error(std::string(kFloor) + "walls:\n  - points: [[0,0],[1,0]]\n    height: 0\n", 5, "wall height must be > 0");
}

TEST(SynthScene, UnknownMaterialNamesLine) {
  expect_error(std::string(kFloor) + "boxes:\n  - {center: [1,1], size: [1,1,1], material: marble}\n", 4,
               "unknown material 'marble'");
}

TEST(SynthScene, SyntaxErrorNamesLine) { expect_error(std::string(kFloor) + "walls: [\n", 4, "YAML syntax error"); }

// Found by fuzz_synth_files: a list as a key (a material written "{ [0.5, 0.4, 0.2], ...}"
// without "color:") escaped as yaml-cpp's bad conversion instead of an InputError.
TEST(SynthScene, AListOrMapAsAKeyNamesLine) {
  expect_error("materials:\n  wall: { [0.5, 0.36, 0.24], noise: 0.05 }\n" + std::string(kFloor), 2,
               "a key of material must be a name");
  expect_error("materials:\n  [a, b]: {color: [0.5, 0.5, 0.5]}\n" + std::string(kFloor), 2,
               "a material's name must be a string");
}

TEST(SynthScene, MissingFileIsInputError) { EXPECT_THROW(load_scene("/nonexistent/scene.yaml"), InputError); }

TEST(SynthScene, PresetsRoundTripThroughYaml) {
  for (const auto& name : preset_names()) {
    const Scene a = preset_scene(name);
    const Scene b = parse_scene(scene_to_yaml(a), name);
    const CompiledScene ca = compile_scene(a), cb = compile_scene(b);
    ASSERT_EQ(ca.faces.size(), cb.faces.size()) << name;
    ASSERT_EQ(ca.planes.size(), cb.planes.size()) << name;
    for (std::size_t i = 0; i < ca.planes.size(); ++i) {
      // Printed with 12 significant digits.
      EXPECT_LT((ca.planes[i].plane.coeffs() - cb.planes[i].plane.coeffs()).norm(), 1e-9) << name;
      EXPECT_EQ(ca.planes[i].label, cb.planes[i].label);
    }
    EXPECT_NEAR(path_length(a.path), path_length(b.path), 1e-9) << name;
  }
}

TEST(SynthScene, ExampleSceneFilesParse) {
  int n = 0, presets_found = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(POPSLAM_SOURCE_DIR) + "/configs/scenes")) {
    if (e.path().extension() != ".yaml") continue;
    const Scene s = load_scene(e.path().string());
    const CompiledScene c = compile_scene(s);
    EXPECT_FALSE(c.faces.empty()) << e.path();
    EXPECT_GT(path_length(s.path), 1.0) << e.path();
    ++n;
    // The files named for a preset are the presets (`popslam synth --preset
    // P --dump-scene`); the others are scenes of their own (docs/start.md).
    const std::vector<std::string> presets = preset_names();
    if (std::find(presets.begin(), presets.end(), e.path().stem().string()) == presets.end()) continue;
    ++presets_found;
    const CompiledScene p = compile_scene(preset_scene(e.path().stem().string()));
    ASSERT_EQ(c.planes.size(), p.planes.size()) << e.path();
    for (std::size_t i = 0; i < c.planes.size(); ++i)
      EXPECT_LT((c.planes[i].plane.coeffs() - p.planes[i].plane.coeffs()).norm(), 1e-9) << e.path();
  }
  EXPECT_GE(presets_found, 5);
  EXPECT_GE(n, 7);
}

TEST(SynthScene, CoplanarFloorPiecesShareOnePlaneId) {
  const CompiledScene c = compile_scene(preset_scene("loop60"));
  int ground_planes = 0;
  for (const auto& p : c.planes) ground_planes += p.label == FaceLabel::kGround;
  EXPECT_EQ(ground_planes, 1);
  for (const auto& f : c.faces)
    if (f.label == FaceLabel::kGround) {
      EXPECT_EQ(f.plane_id, 1);
    }
}

TEST(SynthWalk, Loop60ClosesOnItself) {
  const Scene s = preset_scene("loop60");
  // Centre line 4 x 15 m with 4 corners rounded at r = 0.8: 60 - 4 r (2 - pi/2).
  EXPECT_NEAR(path_length(s.path), 60 - 4 * 0.8 * (2 - M_PI / 2), 1e-9);
  TrajectoryOptions opt;
  const Trajectory t = generate_trajectory(s, opt);
  ASSERT_GT(t.size(), 1500u);
  const double gap = (t.back().T_world_cam.translation() - t.front().T_world_cam.translation()).norm();
  EXPECT_LT(gap, 0.2);
  // Steps are speed / fps along the path (up to the height jitter).
  for (std::size_t i = 1; i < 50; ++i) {
    const Eigen::Vector3d d = t[i].T_world_cam.translation() - t[i - 1].T_world_cam.translation();
    EXPECT_NEAR(d.head<2>().norm(), opt.speed / opt.fps, 1e-9);
    EXPECT_NEAR(t[i].t - t[i - 1].t, 1 / opt.fps, 1e-12);
  }
}

TEST(SynthWalk, CameraLooksForwardAndDown) {
  const Scene s = preset_scene("corridor");  // walks along +x
  TrajectoryOptions opt;
  opt.roll_jitter_deg = opt.pitch_jitter_deg = opt.yaw_jitter_deg = opt.height_jitter = 0;
  const Trajectory t = generate_trajectory(s, opt);
  const Eigen::Matrix3d R = t[0].T_world_cam.rotation();
  // Camera z (forward) along +x tilted down by pitch; camera x (right) = -y.
  EXPECT_NEAR(R.col(2).x(), std::cos(opt.pitch_deg * M_PI / 180), 1e-12);
  EXPECT_NEAR(R.col(2).z(), -std::sin(opt.pitch_deg * M_PI / 180), 1e-12);
  EXPECT_NEAR(R.col(0).y(), -1, 1e-12);
  EXPECT_NEAR(t[0].T_world_cam.translation().z(), opt.height, 1e-12);
  EXPECT_NEAR(R.determinant(), 1, 1e-12);
}

TEST(SynthWalk, OpenPathStopsAtItsEnd) {
  Scene s = preset_scene("corridor");
  TrajectoryOptions opt;
  opt.frames = 2000;  // more than the 18 m path holds at 1 m/s
  const Trajectory t = generate_trajectory(s, opt);
  ASSERT_EQ(t.size(), 2000u);
  EXPECT_NEAR(t.back().T_world_cam.translation().x(), 19.0, 1e-9);
}
