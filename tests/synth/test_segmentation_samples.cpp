// Random scenes and segmentation samples (synth-segment): determinism, class
// labels against the rendered geometry, variety over a small batch, files.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sstream>

#include "popslam/core/error.h"
#include "popslam/synth/segmentation_samples.h"
#include "popslam/synth/walk.h"
#include "synth_test_files.h"

using namespace popslam;
using namespace popslam::synth;
namespace fs = std::filesystem;

namespace {

SegmentationSampleOptions small_opts(int seed = 3) {
  SegmentationSampleOptions o;
  o.width = 160;
  o.height = 120;
  o.samples = 1;  // labels are those of the pixel centres either way; keeps the tests fast
  o.seed = seed;
  return o;
}

bool same(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

using test_files::slurp;
using test_files::tmpdir;

// The geometry of a sample's view rendered again: plane ids and depth per pixel.
RenderedFrame geometry_of(const Scene& scene, const SegmentTrainingSample& s) {
  RenderOptions ro;
  ro.width = s.camera.width();
  ro.height = s.camera.height();
  ro.fx = s.camera.fx();
  ro.fy = s.camera.fy();
  ro.samples = 1;
  return Renderer(compile_scene(scene), ro).render_geometry(s.T_world_cam);
}

}  // namespace

TEST(SynthRandomScene, DeterministicAndVaried) {
  const RandomSceneOptions opt;
  EXPECT_EQ(scene_to_yaml(random_scene(opt, 11)), scene_to_yaml(random_scene(opt, 11)));
  std::set<std::string> yamls, kinds;
  for (std::uint32_t seed = 0; seed < 60; ++seed) {
    const Scene s = random_scene(opt, seed);
    yamls.insert(scene_to_yaml(s));
    kinds.insert(s.name);
    EXPECT_GE(s.ceiling.height, 2.2);
    EXPECT_LE(s.ceiling.height, 3.5);
    EXPECT_LE(s.doors.size(), 6u);
    EXPECT_LE(s.boxes.size(), 12u);
    EXPECT_GE(s.lights.size(), 1u);
    // A random scene is a valid scene file.
    EXPECT_NO_THROW(parse_scene(scene_to_yaml(s), "random"));
  }
  EXPECT_EQ(yamls.size(), 60u);
  // 60 draws of 6 kinds (shares 0.3 / 0.15 / 0.175 / 0.0875 / 0.0875 / 0.2):
  // missing one has probability < 60 * 0.9125^60 ~ 0.02 for the rarest; the
  // seeds are fixed, so this is a fixed outcome, not a flaky one.
  EXPECT_EQ(kinds.size(), 6u);
}

TEST(SynthSegment, DeterministicPerIdAndSeed) {
  SegmentTrainingSampler a(small_opts()), b(small_opts()), other(small_opts(4));
  for (int id = 0; id < 3; ++id) {
    const SegmentTrainingSample x = a.sample(id), y = b.sample(id);
    EXPECT_TRUE(same(x.rgb, y.rgb)) << id;
    EXPECT_TRUE(same(x.classes, y.classes)) << id;
  }
  // Order does not matter: id 5 alone equals id 5 after 0..4 (a's scene cache).
  SegmentTrainingSampler fresh(small_opts());
  for (int id = 3; id < 5; ++id) a.sample(id);
  EXPECT_TRUE(same(a.sample(5).rgb, fresh.sample(5).rgb));
  EXPECT_NE(scene_to_yaml(a.scene_of(0)), scene_to_yaml(other.scene_of(0)));
  EXPECT_FALSE(same(a.sample(0).rgb, other.sample(0).rgb));
}

TEST(SynthSegment, LabelsAgreeWithGeometry) {
  SegmentTrainingSampler sampler(small_opts(5));
  int checked_floor = 0, checked_ceiling = 0, checked_wall = 0;
  for (int id = 0; id < 12; ++id) {
    const SegmentTrainingSample s = sampler.sample(id);
    const Scene scene = sampler.scene_of(id);
    const CompiledScene cs = compile_scene(scene);
    const RenderedFrame g = geometry_of(scene, s);
    ASSERT_TRUE(same(g.classes, s.classes)) << "classes of the colour render and the geometry render differ";
    // Horizontal faces a wall-class pixel may be on: baseboard tops, door lintels.
    std::vector<double> trim_z;
    for (const auto& w : scene.walls) trim_z.push_back(w.baseboard.height);
    for (const auto& d : scene.doors) trim_z.insert(trim_z.end(), {d.height, d.height + d.frame});
    for (int v = 0; v < s.classes.rows; ++v)
      for (int u = 0; u < s.classes.cols; ++u) {
        const int c = s.classes.at<std::uint8_t>(v, u);
        const float z = s.depth.at<float>(v, u);
        ASSERT_TRUE(c <= 3 || c == 255) << c;
        ASSERT_EQ(c == 255, z == 0) << "ignore exactly where nothing is hit";
        if (c == 255) continue;
        const Eigen::Vector3d X = s.T_world_cam * s.camera.back_project(Eigen::Vector2d(u, v), z);
        const int pid = g.plane_ids.at<std::uint16_t>(v, u);
        const Eigen::Vector3d n = cs.planes[pid - 1].plane.normal();
        // 1 mm: depth is float (7 digits: < 0.01 mm at 20 m), the rest is
        // double arithmetic; any labelling error is off by centimetres.
        if (c == kClassFloor) {
          EXPECT_NEAR(X.z(), 0, 1e-3);
          ++checked_floor;
        } else if (c == kClassCeiling) {
          EXPECT_NEAR(X.z(), scene.ceiling.height, 1e-3);
          ++checked_ceiling;
        } else if (c == kClassWall) {
          ++checked_wall;
          if (std::abs(n.z()) < 1e-9) continue;  // vertical
          bool on_trim = false;
          for (double t : trim_z) on_trim = on_trim || std::abs(X.z() - t) < 1e-3;
          EXPECT_TRUE(on_trim) << "wall-class pixel on a horizontal face at z = " << X.z();
        }
      }
  }
  EXPECT_GT(checked_floor, 0);
  EXPECT_GT(checked_ceiling, 0);
  EXPECT_GT(checked_wall, 0);
}

TEST(SynthSegment, VarietyOverABatch) {
  SegmentTrainingSampler sampler(small_opts(9));
  std::array<int, 4> seen{};
  std::vector<double> floor_lum, floor_rb;
  double pitch_min = 90, pitch_max = -90;
  for (int id = 0; id < 40; ++id) {
    const SegmentTrainingSample s = sampler.sample(id);
    for (int k = 0; k < 4; ++k) seen[k] += s.fractions[k] > 0.01;
    EXPECT_LE(*std::max_element(s.fractions.begin(), s.fractions.end()), 0.97);
    pitch_min = std::min(pitch_min, s.pitch_deg);
    pitch_max = std::max(pitch_max, s.pitch_deg);
    if (s.fractions[kClassFloor] < 0.05) continue;
    const cv::Scalar m = cv::mean(s.rgb, s.classes == static_cast<int>(kClassFloor));
    floor_lum.push_back((m[0] + m[1] + m[2]) / 3);
    floor_rb.push_back(m[2] - m[0]);
  }
  // Each class in several of 40 images (floor in nearly all, ceilings in ~90 %
  // of scenes, objects in most rooms): 3 is far below what any sane mix gives.
  for (int k = 0; k < 4; ++k) EXPECT_GE(seen[k], 3) << "class " << k;
  ASSERT_GE(floor_lum.size(), 10u);
  // Floors range from near-black to near-white (and gain 0.45-1.7): their mean
  // brightness spans far more than 60 levels, and some are red or brown (R > B)
  // while others are blue or grey.
  EXPECT_GT(*std::max_element(floor_lum.begin(), floor_lum.end()) - *std::min_element(floor_lum.begin(), floor_lum.end()), 60);
  EXPECT_GT(*std::max_element(floor_rb.begin(), floor_rb.end()) - *std::min_element(floor_rb.begin(), floor_rb.end()), 20);
  EXPECT_LT(pitch_min, -30);  // close floor views are drawn
  EXPECT_GT(pitch_max, 5);
}

TEST(SynthSegment, DoorsAndBaseboardsAreWall) {
  // The corridor preset has doors and baseboards and no boxes: every pixel of
  // an object-labelled plane (the plane ids are unchanged) is class wall.
  const Scene scene = preset_scene("corridor");
  const CompiledScene cs = compile_scene(scene);
  RenderOptions ro;
  ro.width = 160;
  ro.height = 120;
  const Renderer r(cs, ro);
  // In front of the door at (4, 1), looking at it, slightly down.
  const RenderedFrame f = r.render_geometry(camera_pose({4, -0.6, 1.0}, M_PI / 2, 0.3, 0));
  int door_or_baseboard = 0, baseboard = 0;
  for (int v = 0; v < f.classes.rows; ++v)
    for (int u = 0; u < f.classes.cols; ++u) {
      const int pid = f.plane_ids.at<std::uint16_t>(v, u);
      if (pid == 0 || cs.planes[pid - 1].label != FaceLabel::kObject) continue;
      EXPECT_EQ(f.classes.at<std::uint8_t>(v, u), kClassWall);
      EXPECT_EQ(f.ground_mask.at<std::uint8_t>(v, u), 0);
      ++door_or_baseboard;
      const Eigen::Vector3d X = SE3(camera_pose({4, -0.6, 1.0}, M_PI / 2, 0.3, 0)) *
                                r.camera().back_project(Eigen::Vector2d(u, v), f.depth.at<float>(v, u));
      baseboard += X.z() < 0.08 - 1e-6 && std::abs(X.x() - 4) > 0.6;  // below the baseboard top, off the door
    }
  EXPECT_GT(door_or_baseboard, 500);
  EXPECT_GT(baseboard, 10);
  // The centre pixel sees the door panel.
  EXPECT_EQ(f.classes.at<std::uint8_t>(60, 80), kClassWall);
}

TEST(SynthSegment, WritesFilesDeterministically) {
  const std::string a = tmpdir("seg_a"), b = tmpdir("seg_b");
  const auto frac = write_segmentation_samples(small_opts(), 3, a);
  write_segmentation_samples(small_opts(), 3, b);
  double sum = 0;
  for (double x : frac) sum += x;
  EXPECT_NEAR(sum, 1, 1e-9);
  for (const char* f : {"rgb_000000.png", "classes_000001.png", "label_000002.png", "samples.csv"})
    EXPECT_EQ(slurp(fs::path(a) / f), slurp(fs::path(b) / f)) << f;
  const cv::Mat classes = cv::imread((fs::path(a) / "classes_000002.png").string(), cv::IMREAD_UNCHANGED);
  const cv::Mat label = cv::imread((fs::path(a) / "label_000002.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(classes.type(), CV_8U);
  EXPECT_TRUE(same(label, classes == static_cast<int>(kClassFloor)));
  const std::string csv = slurp(fs::path(a) / "samples.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 4);
  EXPECT_EQ(csv.rfind("id,kind,camera_height,pitch_deg,roll_deg,fov_deg,other,floor,wall,ceiling,ignore\n", 0), 0u);
  // A file in the way is refused.
  const std::string file = (fs::path(a) / "samples.csv").string();
  EXPECT_THROW(write_segmentation_samples(small_opts(), 1, file), Error);
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST(SynthMaterial, GridPatternIsOptional) {
  Scene s = preset_scene("office");
  s.materials["floor"].grid_u = s.materials["floor"].grid_v = 0.5;
  s.materials["floor"].grid_contrast = 0.4;
  s.materials["floor"].grid_jitter = 0.1;
  // Round trip through the scene file; a scene without a grid writes no grid keys.
  EXPECT_EQ(scene_to_yaml(parse_scene(scene_to_yaml(s), "grid")), scene_to_yaml(s));
  EXPECT_EQ(scene_to_yaml(preset_scene("office")).find("grid"), std::string::npos);
  RenderOptions ro;
  ro.width = 160;
  ro.height = 120;
  const SE3 T = camera_pose({3, 1.2, 1.2}, 0.5, 0.6, 0);
  const cv::Mat plain = Renderer(compile_scene(preset_scene("office")), ro).render(T, 0, 0).rgb;
  const cv::Mat tiled = Renderer(compile_scene(s), ro).render(T, 0, 0).rgb;
  EXPECT_GT(cv::norm(plain, tiled, cv::NORM_L1), 1000);
}

// Counts have upper bounds (the bound passes, one more is refused), and the rendered camera
// obeys the calibration bounds: fx = 1 px over 640 px is a 179.6 deg view (2 atan 320).
TEST(SynthOptions, CountsAndCameraAreBounded) {
  SegmentationSampleOptions s;
  s.max_attempts = 100000;
  EXPECT_NO_THROW(s.check());
  s.max_attempts = 100001;
  EXPECT_THROW(s.check(), Error);
  s = SegmentationSampleOptions{};
  s.scene.max_boxes = 1000;
  EXPECT_NO_THROW(s.check());
  s.scene.max_lights = 1001;
  EXPECT_THROW(s.check(), Error);
  TrajectoryOptions t;
  t.frames = 1000000;
  EXPECT_NO_THROW(t.check());
  t.frames = 1000001;
  EXPECT_THROW(t.check(), Error);
  RenderOptions r;  // 640 px wide: fx in [2.79, 36668]
  r.fx = 3;
  EXPECT_NO_THROW(r.check());
  r.fx = 1;
  EXPECT_THROW(r.check(), InputError);
  r.fx = 40000;
  EXPECT_THROW(r.check(), InputError);
}
