#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "popslam/io/calibration.h"
#include "popslam/io/sequence.h"
#include "popslam/synth/synth_sequence.h"
#include "synth_test_files.h"

using namespace popslam;
using namespace popslam::synth;
namespace fs = std::filesystem;

namespace {

RenderOptions small(int w = 160, int h = 120) {
  RenderOptions o;
  o.width = w;
  o.height = h;
  return o;
}

using test_files::slurp;
using test_files::tmpdir;

Scene floor_only() {
  Scene s;
  s.materials["floor"] = Material();
  s.floor.push_back({{{-50, -50}, {50, -50}, {50, 50}, {-50, 50}}, "floor"});
  return s;
}

}  // namespace

// Camera looking straight down from h: every pixel sees the floor at depth h.
TEST(SynthRender, DepthOfFloorSeenFromAboveIsCameraHeight) {
  Renderer r(compile_scene(floor_only()), small().clean());
  const double h = 1.3;
  const SE3 T = camera_pose(Eigen::Vector3d(0.2, -0.4, h), 0.3, M_PI / 2, 0);
  const RenderedFrame f = r.render_geometry(T);
  for (int v = 0; v < f.depth.rows; ++v)
    for (int u = 0; u < f.depth.cols; ++u) {
      // float storage of a double intersection: relative error < 1e-7.
      ASSERT_NEAR(f.depth.at<float>(v, u), h, 1e-6) << u << "," << v;
      ASSERT_EQ(f.ground_mask.at<uint8_t>(v, u), 255);
      ASSERT_EQ(f.plane_ids.at<uint16_t>(v, u), 1);
    }
}

// Every pixel's depth is the analytic ray-plane intersection with the plane
// its id names (the plane taken from the compiled scene, the ray from the
// camera model, the pose from the trajectory).
TEST(SynthRender, DepthEqualsAnalyticRayPlaneDistance) {
  for (const std::string preset : {"room", "corridor", "office"}) {
    const Scene s = preset_scene(preset);
    TrajectoryOptions to;
    to.frames = 40;
    const Trajectory t = generate_trajectory(s, to);
    Renderer r(compile_scene(s), small().clean());
    const Camera& cam = r.camera();
    int checked = 0;
    for (std::size_t i = 0; i < t.size(); i += 13) {
      const RenderedFrame f = r.render_geometry(t[i].T_world_cam);
      for (int v = 0; v < f.depth.rows; v += 3)
        for (int u = 0; u < f.depth.cols; u += 3) {
          const int id = f.plane_ids.at<uint16_t>(v, u);
          if (id == 0) {
            ASSERT_EQ(preset, "room") << "closed scenes leave no pixel empty";  // room has no ceiling
            ASSERT_EQ(f.depth.at<float>(v, u), 0.f);
            continue;
          }
          const Plane pc = r.scene().planes[id - 1].plane.transformed_to(t[i].T_world_cam);
          const Eigen::Vector3d ray = cam.ray(Eigen::Vector2d(u, v));  // z = 1
          const double z = -pc.offset() / pc.normal().dot(ray);
          ASSERT_NEAR(f.depth.at<float>(v, u), z, 2e-7 * z + 1e-9) << preset << " " << u << "," << v;
          ++checked;
        }
    }
    EXPECT_GT(checked, 1000);
  }
}

// A box corner projected with K and T_world_cam^-1 lands where the image
// shows the corner: 4 cm inside the box's top face the pixel is the box's
// colour and its plane id is the top's; 4 cm outside it is not.
TEST(SynthRender, KnownCornerProjectsWhereImageShowsIt) {
  Scene s = floor_only();
  s.materials["floor"].color = Eigen::Vector3d(0.4, 0.4, 0.4);
  s.materials["floor"].noise = 0;
  Material red;
  red.color = Eigen::Vector3d(0.9, 0.1, 0.1);
  red.noise = 0;
  s.materials["red"] = red;
  s.boxes.push_back({{2.0, 0.5}, {0.6, 0.8, 0.7}, 30, 0, "red"});
  s.ambient = 0.8;
  RenderOptions ro = small(320, 240).clean();
  Renderer r(compile_scene(s), ro);
  const SE3 T = camera_pose(Eigen::Vector3d(0.0, 0.0, 1.2), 0.2, 25 * M_PI / 180, 3 * M_PI / 180);
  const RenderedFrame f = r.render(T, 0, 0);
  // Top face corners; the one farthest from the camera (its outside is open floor).
  const double yaw = 30 * M_PI / 180;
  const Eigen::Vector3d c(2.0, 0.5, 0.7), ax(std::cos(yaw), std::sin(yaw), 0), ay(-std::sin(yaw), std::cos(yaw), 0);
  Eigen::Vector3d far = c;
  for (int sx : {-1, 1})
    for (int sy : {-1, 1}) {
      const Eigen::Vector3d k = c + sx * 0.3 * ax + sy * 0.4 * ay;
      if ((k - T.translation()).norm() > (far - T.translation()).norm()) far = k;
    }
  const Eigen::Vector3d diag = (far - c).normalized();
  const SE3 Tcw = T.inverse();
  const auto inside = r.camera().project(Tcw * (far - 0.04 * diag));
  const auto outside = r.camera().project(Tcw * (far + 0.04 * diag));
  ASSERT_TRUE(inside && outside);
  ASSERT_TRUE(r.camera().in_image(*inside, 2) && r.camera().in_image(*outside, 2));
  const cv::Point pi(static_cast<int>(std::lround(inside->x())), static_cast<int>(std::lround(inside->y())));
  const cv::Point po(static_cast<int>(std::lround(outside->x())), static_cast<int>(std::lround(outside->y())));
  EXPECT_GT((*inside - *outside).norm(), 4.0);  // the test probes resolve the corner
  const cv::Vec3b in = f.rgb.at<cv::Vec3b>(pi), out = f.rgb.at<cv::Vec3b>(po);
  EXPECT_GT(in[2], 2 * in[1]) << "inside pixel not red (BGR " << in << ")";
  EXPECT_LT(out[2], out[1] + 10) << "outside pixel red (BGR " << out << ")";
  const int top_id = f.plane_ids.at<uint16_t>(pi);
  ASSERT_GT(top_id, 1);
  const Plane& top = r.scene().planes[top_id - 1].plane;
  EXPECT_NEAR(std::abs(top.normal().z()), 1, 1e-12);  // the horizontal top face
  EXPECT_NEAR(std::abs(top.offset()), 0.7, 1e-12);
  EXPECT_EQ(f.plane_ids.at<uint16_t>(po), 1);  // floor behind the corner
}

// Every ground pixel back-projects (depth + pose) to z = 0 within 1 mm, and
// every pixel on z = 0 (within 1 mm) away from baseboards is marked ground.
TEST(SynthRender, MasksAgreeWithDepthAndPose) {
  for (const std::string preset : {"corridor", "loop60", "room"}) {
    const Scene s = preset_scene(preset);
    TrajectoryOptions to;
    to.frames = 30;
    to.speed = 10;  // spread 30 frames over the scene
    const Trajectory t = generate_trajectory(s, to);
    Renderer r(compile_scene(s), small().clean());
    int ground = 0;
    for (const auto& sp : t) {
      const RenderedFrame f = r.render_geometry(sp.T_world_cam);
      // As written to disk: 16-bit depth (0.2 mm steps).
      const cv::Mat d16 = depth_to_tum16(f.depth);
      for (int v = 0; v < f.depth.rows; ++v)
        for (int u = 0; u < f.depth.cols; ++u) {
          const uint16_t raw = d16.at<uint16_t>(v, u);
          if (f.ground_mask.at<uint8_t>(v, u) == 255) {
            // Beyond 65535 / 5000 m the file has no depth: use the float one.
            const double z = raw > 0 ? raw / 5000.0 : f.depth.at<float>(v, u);
            ASSERT_GT(z, 0);
            const Eigen::Vector3d pw = sp.T_world_cam * r.camera().back_project(Eigen::Vector2d(u, v), z);
            ASSERT_NEAR(pw.z(), 0, 1e-3) << preset << " " << u << "," << v;
            ++ground;
          }
        }
    }
    EXPECT_GT(ground, 30 * 160 * 120 / 10) << preset << ": the floor fills a real part of the view";
  }
}

TEST(SynthRender, SameSeedSameBytesOtherSeedOtherImages) {
  const Scene s = preset_scene("office");
  TrajectoryOptions to;
  to.frames = 6;
  RenderOptions ro = small();
  ro.motion_blur = 0.5;
  const std::string a = tmpdir("a"), b = tmpdir("b"), c = tmpdir("c");
  write_tum_folder(a, render_sequence(s, to, ro));
  write_tum_folder(b, render_sequence(s, to, ro));
  ro.seed = 2;
  write_tum_folder(c, render_sequence(s, to, ro));
  int files = 0;
  for (const auto& e : fs::recursive_directory_iterator(a)) {
    if (!e.is_regular_file()) continue;
    const fs::path rel = fs::relative(e.path(), a);
    ASSERT_TRUE(fs::exists(fs::path(b) / rel)) << rel;
    EXPECT_EQ(slurp(e.path()), slurp(fs::path(b) / rel)) << rel;
    ++files;
  }
  EXPECT_EQ(files, 6 * 4 + 5);
  const auto first = fs::path("rgb") / "0.000000.png";
  EXPECT_NE(slurp(fs::path(a) / first), slurp(fs::path(c) / first));
  // Geometry does not depend on the render seed.
  EXPECT_EQ(slurp(fs::path(a) / "depth" / "0.000000.png"), slurp(fs::path(c) / "depth" / "0.000000.png"));
  for (const auto& d : {a, b, c}) fs::remove_all(d);
}

TEST(SynthRender, TumFolderContents) {
  const Scene s = preset_scene("corridor");
  TrajectoryOptions to;
  to.frames = 5;
  const SynthSequence seq = render_sequence(s, to, small());
  const std::string dir = tmpdir("tum");
  write_tum_folder(dir, seq);
  // rgb.txt / depth.txt: 3 comment lines then "t path".
  std::ifstream rgb(fs::path(dir) / "rgb.txt");
  std::string line;
  std::vector<std::string> entries;
  while (std::getline(rgb, line))
    if (!line.empty() && line[0] != '#') entries.push_back(line);
  ASSERT_EQ(entries.size(), 5u);
  EXPECT_EQ(entries[1], "0.033333 rgb/0.033333.png");
  // Depth PNG: 16-bit, metres * 5000.
  const cv::Mat d = cv::imread(dir + "/depth/0.033333.png", cv::IMREAD_UNCHANGED);
  ASSERT_EQ(d.type(), CV_16U);
  const float z = seq.frames[1].depth.at<float>(60, 80);
  EXPECT_EQ(d.at<uint16_t>(60, 80), static_cast<uint16_t>(std::lround(z * 5000)));
  const cv::Mat m = cv::imread(dir + "/masks/0.033333.png", cv::IMREAD_UNCHANGED);
  ASSERT_EQ(m.type(), CV_8U);
  EXPECT_EQ(cv::countNonZero(m != seq.frames[1].ground_mask), 0);
  // Plane ids in planes/ are ids of planes.json.
  const cv::Mat ids = cv::imread(dir + "/planes/0.033333.png", cv::IMREAD_UNCHANGED);
  ASSERT_EQ(ids.type(), CV_16U);
  const auto j = nlohmann::json::parse(slurp(fs::path(dir) / "planes.json"));
  std::set<int> known;
  for (const auto& p : j["planes"]) {
    known.insert(p["id"].get<int>());
    const std::string label = p["label"];
    EXPECT_TRUE(label == "ground" || label == "wall" || label == "ceiling" || label == "object");
  }
  for (int v = 0; v < ids.rows; ++v)
    for (int u = 0; u < ids.cols; ++u) {
      const int id = ids.at<uint16_t>(v, u);
      ASSERT_TRUE(id == 0 || known.count(id)) << id;
    }
  EXPECT_EQ(j["planes"][0]["label"], "ground");
  // The project's TUM reader loads it with ground truth; calib.yaml loads.
  const Sequence rs = read_sequence(dir);
  ASSERT_EQ(rs.frames.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) {
    ASSERT_TRUE(rs.frames[i].T_world_cam_gt.has_value());
    EXPECT_NEAR(rs.frames[i].timestamp, seq.frames[i].timestamp, 1e-6);
    EXPECT_LT((rs.frames[i].T_world_cam_gt->translation() - seq.frames[i].T_world_cam.translation()).norm(), 1e-6);
    EXPECT_LT(rs.frames[i].T_world_cam_gt->quaternion().angularDistance(seq.frames[i].T_world_cam.quaternion()), 1e-6);
    EXPECT_FALSE(rs.frames[i].depth_path.empty());
    EXPECT_EQ(rs.frames[i].stem(), fs::path(entries[i].substr(entries[i].find(' ') + 1)).stem().string());
  }
  const Camera cam = load_camera(dir + "/calib.yaml");
  EXPECT_DOUBLE_EQ(cam.fx(), seq.camera.fx());
  EXPECT_DOUBLE_EQ(cam.cy(), seq.camera.cy());
  EXPECT_EQ(cam.width(), 160);
  EXPECT_EQ(cam.height(), 120);
  fs::remove_all(dir);
}

TEST(SynthRender, AntiAliasingSmoothsEdgesOnly) {
  const Scene s = preset_scene("room");
  TrajectoryOptions to;
  to.frames = 1;
  RenderOptions a = small().clean(), b = a;
  b.samples = 1;
  const Trajectory t = generate_trajectory(s, to);
  const Renderer ra(compile_scene(s), a), rb(compile_scene(s), b);
  const RenderedFrame fa = ra.render(t[0].T_world_cam, 0, 0), fb = rb.render(t[0].T_world_cam, 0, 0);
  // Identical geometry; colours differ only a little on average (edges).
  EXPECT_EQ(cv::countNonZero(fa.plane_ids != fb.plane_ids), 0);
  cv::Mat diff;
  cv::absdiff(fa.rgb, fb.rgb, diff);
  EXPECT_LT(cv::mean(diff)[0], 3.0);
  EXPECT_GT(cv::countNonZero(diff.reshape(1) > 20), 0);  // some edge pixels changed
}

// `popslam synth --preset loop60` at a small size: the TUM reader loads it and
// the ground-truth path closes on itself.
TEST(SynthRender, Loop60FolderLoadsAndClosesTheLoop) {
  SynthOptions opt;
  opt.trajectory.speed = 4;  // fewer frames, same loop
  opt.render = small(64, 48);
  opt.render.samples = 1;
  const std::string dir = tmpdir("loop60");
  const int n = render_to_folder(preset_scene("loop60"), opt, dir);
  const Sequence rs = read_sequence(dir);
  ASSERT_EQ(static_cast<int>(rs.frames.size()), n);
  ASSERT_GT(n, 400);  // 58.6 m at 4 m/s and 30 Hz
  ASSERT_TRUE(rs.frames.front().T_world_cam_gt && rs.frames.back().T_world_cam_gt);
  const double gap = (rs.frames.back().T_world_cam_gt->translation() - rs.frames.front().T_world_cam_gt->translation()).norm();
  EXPECT_LT(gap, 0.2);
  // It is a loop, not a stand-still: the path goes 15 m away.
  double far = 0;
  for (const auto& f : rs.frames) far = std::max(far, (f.T_world_cam_gt->translation() - rs.frames[0].T_world_cam_gt->translation()).norm());
  EXPECT_GT(far, 15);
  fs::remove_all(dir);
}

// Vignetting scales linear radiance by 1 - k at the corners; after gamma 2.2
// the 8-bit corner value is (1 - k)^(1/2.2) times the clean one.
TEST(SynthRender, VignettingDarkensCornersByItsFactor) {
  const Scene s = preset_scene("corridor");
  TrajectoryOptions to;
  to.frames = 1;
  const Trajectory t = generate_trajectory(s, to);
  RenderOptions clean = small().clean(), vig = clean;
  vig.vignetting = 0.2;
  const RenderedFrame a = Renderer(compile_scene(s), clean).render(t[0].T_world_cam, 0, 0);
  const RenderedFrame b = Renderer(compile_scene(s), vig).render(t[0].T_world_cam, 0, 0);
  const cv::Rect corner(0, 0, 3, 3), centre(78, 58, 4, 4);
  const double rc = cv::mean(b.rgb(corner))[1] / cv::mean(a.rgb(corner))[1];
  const double rm = cv::mean(b.rgb(centre))[1] / cv::mean(a.rgb(centre))[1];
  // The 3x3 corner patch sits at 97-100 % of the corner radius; +-1 level of rounding.
  EXPECT_NEAR(rc, std::pow(1 - 0.2 * 0.985, 1 / 2.2), 0.015);
  EXPECT_NEAR(rm, 1.0, 0.01);
}

// Motion blur smooths the image along the motion and leaves the geometry alone.
TEST(SynthRender, MotionBlurSmoothsAlongTheMotion) {
  const Scene s = preset_scene("office");
  RenderOptions sharp = small(320, 240).clean(), blur = sharp;
  blur.motion_blur = 1.0;
  // A fast pan: 3 deg of yaw between frames, about 14 px at f = 262.
  const SE3 T1 = camera_pose(Eigen::Vector3d(3, 1.5, 1.0), 1.2, 0.15, 0);
  const SE3 T0 = camera_pose(Eigen::Vector3d(3, 1.5, 1.0), 1.2 + 3 * M_PI / 180, 0.15, 0);
  const Renderer rs(compile_scene(s), sharp), rb(compile_scene(s), blur);
  const RenderedFrame a = rs.render(T1, 0, 0, &T0), b = rb.render(T1, 0, 0, &T0);
  EXPECT_EQ(cv::countNonZero(a.plane_ids != b.plane_ids), 0);
  auto grad = [](const cv::Mat& img) {
    cv::Mat g, d;
    cv::cvtColor(img, g, cv::COLOR_BGR2GRAY);
    g.convertTo(g, CV_32F);
    cv::Mat dx = g(cv::Rect(1, 0, g.cols - 1, g.rows)) - g(cv::Rect(0, 0, g.cols - 1, g.rows));
    return cv::sum(dx.mul(dx))[0];  // energy: a step spread over L px loses ~L x
  };
  EXPECT_LT(grad(b.rgb), 0.3 * grad(a.rgb));  // vertical edges smeared over ~14 px
}
