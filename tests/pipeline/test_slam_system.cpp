#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <nlohmann/json.hpp>
#include <spdlog/sinks/ringbuffer_sink.h>
#include <spdlog/spdlog.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>

#include "popslam/core/order_statistics.h"
#include "popslam/core/yaml_config.h"
#include "popslam/eval/ate.h"
#include "popslam/eval/gt_planes.h"
#include "popslam/eval/map_eval.h"
#include "popslam/io/calibration.h"
#include "popslam/io/floor_alignment.h"
#include "popslam/io/image_io.h"
#include "popslam/io/sequence.h"
#include "popslam/odometry/feature_matching.h"
#include "popslam/pipeline/map_depth.h"
#include "popslam/pipeline/run_sequence.h"
#include "popslam/pipeline/slam_system.h"
#include "popslam/pipeline/topdown_plot.h"
#include "popslam/segment/ground_segmenter.h"
#include "popslam/synth/synth_sequence.h"
#include "../small_scene.h"

using namespace popslam;

namespace {

synth::SynthSequence small_room(int frames) { return test::small_scene("room", frames); }

// RMS distance of the GT keyframe positions from the first one: the ATE of an
// estimate that never moves (the motion model alone, started at rest, from
// the GT first pose). A SLAM that uses its plane measurements must beat it.
double stay_at_start_rmse(const Trajectory& gt) {
  double s = 0;
  for (const auto& p : gt) s += (p.T_world_cam.translation() - gt[0].T_world_cam.translation()).squaredNorm();
  return std::sqrt(s / static_cast<double>(gt.size()));
}

bool finite(const SE3& T) {
  for (int i = 0; i < 7; ++i)
    if (!std::isfinite(T.data()[i])) return false;
  return true;
}

// popslam run from the first ground-truth pose, without progress output.
RunConfig gt_start_run(const std::string& data, const std::string& camera, const std::filesystem::path& out,
                       int keyframe_every) {
  RunConfig cfg;
  cfg.dataset = data;
  cfg.camera = camera;
  cfg.out = out.string();
  cfg.init_from_gt = true;
  cfg.keyframe_every = keyframe_every;
  cfg.progress = false;
  return cfg;
}

// ATE without alignment of a run folder against its groundtruth_keyframes.txt.
AteResult run_ate(const std::filesystem::path& out) {
  const Trajectory est = read_trajectory((out / "trajectory.txt").string());
  const Trajectory gt = read_trajectory((out / "groundtruth_keyframes.txt").string());
  for (const auto& p : est) EXPECT_TRUE(finite(p.T_world_cam));
  AteOptions ao;
  ao.align = AlignMode::kNone;
  return compute_ate(gt, est, ao);
}

// A run of every cabinet keyframe from the GT start with the options in
// yaml, output in out; returns its stats.json.
nlohmann::json cabinet_run_with(const std::filesystem::path& out, const std::string& yaml) {
  std::filesystem::create_directories(out);
  RunConfig cfg = gt_start_run(std::string(POPSLAM_SHARED_DIR) + "/data/tum_fr3_cabinet_keyframes", "tum-fr3", out, 1);
  cfg.config = (out / "slam.yaml").string();
  std::ofstream(cfg.config) << yaml << "\n";
  run_sequence(cfg);
  std::ifstream is(out / "stats.json");
  return nlohmann::json::parse(is);
}

// A run of every cabinet keyframe from the GT start with the GT poses as the
// external odometry (root/odom.txt), output in root/out.
RunConfig gt_odometry_run(const std::string& data, const std::filesystem::path& root) {
  std::filesystem::remove_all(root);
  std::filesystem::create_directories(root);
  Trajectory odom;
  for (const SequenceFrame& f : read_sequence(data).frames) odom.push_back({f.timestamp, *f.T_world_cam_gt});
  write_trajectory((root / "odom.txt").string(), odom);
  RunConfig cfg = gt_start_run(data, "tum-fr3", root / "out", 1);
  cfg.odometry = (root / "odom.txt").string();
  return cfg;
}

// Mean angle [deg] between each keyframe's estimated camera up and the floor
// normal fitted to that frame's GT depth (in the camera frame: independent of
// the GT pose's rotation, whose hand-eye error is ~1 deg on TUM). A run with
// one keyframe per frame.
double mean_tilt_against_depth_floor_deg(const std::string& data, const std::string& camera,
                                         const std::filesystem::path& out) {
  const Sequence seq = read_sequence(data);
  const Camera cam = load_camera(camera);
  const FloorAlignment floor = estimate_floor(seq, cam);
  const Trajectory est = read_trajectory((out / "trajectory.txt").string());
  EXPECT_EQ(est.size(), seq.frames.size());
  double sum = 0;
  int n = 0;
  for (std::size_t k = 0; k < est.size() && k < seq.frames.size(); ++k) {
    const SequenceFrame& f = seq.frames[k];
    EXPECT_NEAR(est[k].t, f.timestamp, 1e-6);
    const SE3 T_floor_cam = floor.T_floor_world * *f.T_world_cam_gt;
    Plane floor_cam(Eigen::Vector4d(0, 0, 1, 0));
    gt_floor_mask_refined(load_depth(f.depth_path, seq.depth_scale), cam, T_floor_cam,
                          Plane(Eigen::Vector4d(0, 0, 1, 0)), 0.03, 0.15, &floor_cam);
    // Normal towards the camera: the camera's up seen from the floor.
    const Eigen::Vector3d up_floor = floor_cam.offset() > 0 ? floor_cam.normal() : Eigen::Vector3d(-floor_cam.normal());
    const Eigen::Vector3d up_est = est[k].T_world_cam.rotation().transpose() * Eigen::Vector3d::UnitZ();
    sum += std::acos(std::clamp(up_est.dot(up_floor), -1.0, 1.0)) * 180.0 / M_PI;
    ++n;
  }
  return n > 0 ? sum / n : 180.0;
}

}  // namespace

TEST(SlamSystem, SyntheticRoomFromGroundTruthBeatsTheMotionModel) {
  const synth::SynthSequence seq = small_room(30);
  SlamOptions opt;
  opt.start.from = StartMode::kGroundTruth;
  SlamSystem slam(seq.camera, opt);
  Trajectory gt;
  for (std::size_t i = 0; i < seq.frames.size(); i += 5) {
    const auto& f = seq.frames[i];
    FrameInput in{f.timestamp, std::to_string(i), f.rgb, f.ground_mask, f.T_world_cam, {}};
    const KeyframeResult r = slam.process(in);
    EXPECT_TRUE(r.has_ground);
    EXPECT_GE(r.planes_measured, 2);  // the floor and at least one wall or box face
    gt.push_back({f.timestamp, f.T_world_cam});
  }
  const SlamOutput out = slam.finish();
  ASSERT_EQ(out.trajectory.size(), gt.size());
  AteOptions ao;
  ao.align = AlignMode::kNone;
  const AteResult ate = compute_ate(gt, out.trajectory, ao);
  const double baseline = stay_at_start_rmse(gt);
  // Measured 0.03-0.1 m here against a baseline of ~0.3 m; half the
  // baseline leaves room for the roll/pitch drift the paper's model has.
  EXPECT_LT(ate.stats.rmse, 0.5 * baseline) << "baseline " << baseline;
  // The first pose is held by its prior (sigma 1 mm).
  EXPECT_LT((out.trajectory[0].T_world_cam.translation() - gt[0].T_world_cam.translation()).norm(), 0.01);
  // One ground landmark, on z = 0 (held by the ground prior, sigma 1 mm).
  int grounds = 0;
  for (const Landmark& L : out.landmarks) {
    EXPECT_TRUE(L.plane_world.coeffs().allFinite());
    if (L.label == PlaneLabel::kGround) {
      ++grounds;
      EXPECT_NEAR(std::abs(L.plane_world.offset()), 0.0, 0.01);
      EXPECT_NEAR(std::abs(L.plane_world.normal().z()), 1.0, 1e-3);
    }
  }
  EXPECT_EQ(grounds, 1);
  // Box faces cut at their top lines measure those lines too.
  EXPECT_GT(out.stats.top_edge_factors, 0);
  EXPECT_FALSE(out.cloud.empty());
  for (const auto& c : out.cloud) ASSERT_TRUE(c.p.allFinite());

  // The map's depth at the final poses (what OUT/depth holds) against the
  // rendered truth. Measured 0.18 m mean (0.45 m before faces of one object
  // shared their top and top lines were measured: faces whose top line is
  // missed at 320x240 hid what is behind them); 0.84 m when the pop-up did
  // not cut walls at the image's top lines. 0.6 separates the last two.
  double err = 0;
  long n = 0;
  for (std::size_t k = 0; k < out.trajectory.size(); ++k) {
    const cv::Mat& gt_depth = seq.frames[5 * k].depth;
    const cv::Mat d = render_support(seq.camera, out.trajectory[k].T_world_cam, out.landmarks, out.support[k],
                                     opt.popup.max_depth, opt.popup.near_clip)
                          .depth;
    ASSERT_EQ(d.size(), gt_depth.size());
    for (int v = 0; v < d.rows; ++v)
      for (int u = 0; u < d.cols; ++u) {
        const float a = d.at<float>(v, u), b = gt_depth.at<float>(v, u);
        if (a > 0 && b > 0) err += std::abs(a - b), ++n;
      }
  }
  ASSERT_GT(n, 0);
  EXPECT_LT(err / n, 0.6) << n << " px compared";
}

TEST(SlamSystem, DenseCloudKeepsOnePointPerCubeOfTheFirstKeyframeThatSawIt) {
  const synth::SynthSequence seq = small_room(30);
  const auto run = [&](double voxel) {
    SlamOptions opt;
    opt.start.from = StartMode::kGroundTruth;
    OutputOptions outputs;
    outputs.cloud_voxel = voxel;
    SlamSystem slam(seq.camera, opt, outputs);
    for (std::size_t i = 0; i < seq.frames.size(); i += 5) {
      const auto& f = seq.frames[i];
      slam.process({f.timestamp, std::to_string(i), f.rgb, f.ground_mask, f.T_world_cam, {}});
    }
    return slam.finish();
  };
  const SlamOutput every = run(0), fused = run(0.05);
  // Six keyframes of one room overlap: most samples fall in cubes seen before.
  ASSERT_FALSE(fused.cloud.empty());
  EXPECT_LT(fused.cloud.size(), every.cloud.size() / 2) << every.cloud.size();
  // The map itself does not depend on what is written out.
  ASSERT_EQ(fused.trajectory.size(), every.trajectory.size());
  for (std::size_t k = 0; k < every.trajectory.size(); ++k)
    EXPECT_EQ(fused.trajectory[k].T_world_cam.matrix(), every.trajectory[k].T_world_cam.matrix());
  // Each kept point is the first sample (in keyframe order) of its cube, and no cube twice.
  std::map<std::array<long, 3>, const CloudPoint*> first;
  for (const CloudPoint& c : every.cloud) {
    const std::array<long, 3> key{std::lround(std::floor(c.p.x() / 0.05)), std::lround(std::floor(c.p.y() / 0.05)),
                                  std::lround(std::floor(c.p.z() / 0.05))};
    first.emplace(key, &c);
  }
  EXPECT_EQ(fused.cloud.size(), first.size());
  std::set<std::array<long, 3>> seen;
  for (const CloudPoint& c : fused.cloud) {
    const std::array<long, 3> key{std::lround(std::floor(c.p.x() / 0.05)), std::lround(std::floor(c.p.y() / 0.05)),
                                  std::lround(std::floor(c.p.z() / 0.05))};
    ASSERT_TRUE(seen.insert(key).second);
    ASSERT_TRUE(first.count(key));
    EXPECT_EQ(first[key]->p, c.p);
    EXPECT_EQ(first[key]->plane, c.plane);
  }
}

TEST(SlamSystem, KeepsGoingWithoutGroundAndCountsIt) {
  const synth::SynthSequence seq = small_room(30);
  SlamOptions opt;
  opt.start.from = StartMode::kGroundTruth;
  SlamSystem slam(seq.camera, opt);
  const cv::Mat no_ground(seq.frames[0].ground_mask.size(), CV_8U, cv::Scalar(0));
  const cv::Mat black(seq.frames[0].rgb.size(), CV_8UC3, cv::Scalar(0, 0, 0));
  int k = 0;
  for (std::size_t i = 0; i < seq.frames.size(); i += 5, ++k) {
    const auto& f = seq.frames[i];
    // Keyframes 2 and 3: no ground in the mask; keyframe 4: a black image.
    const bool blind = k == 2 || k == 3;
    FrameInput in{f.timestamp, "f", k == 4 ? black : f.rgb, blind ? no_ground : f.ground_mask, f.T_world_cam, {}};
    const KeyframeResult r = slam.process(in);
    EXPECT_TRUE(finite(r.T_world_cam));
    if (blind) {
      EXPECT_FALSE(r.has_ground);
      EXPECT_TRUE(r.under_constrained);
    }
  }
  const SlamOutput out = slam.finish();
  EXPECT_GE(out.stats.keyframes_without_ground, 2);
  EXPECT_GE(out.stats.keyframes_under_constrained, 2);
  for (const auto& p : out.trajectory) EXPECT_TRUE(finite(p.T_world_cam));
}

TEST(SlamSystem, RejectsBadSetup) {
  SlamOptions opt;
  opt.optimisation.batch_every = 0;
  EXPECT_THROW(SlamSystem(Camera(500, 500, 160, 120, 320, 240), opt), Error);
  OutputOptions step0;
  step0.cloud_step = 0;
  const SlamOptions defaults;
  EXPECT_THROW(SlamSystem(Camera(500, 500, 160, 120, 320, 240), defaults, step0), Error);
  EXPECT_THROW(SlamSystem(Camera(500, -500, 160, 120, 320, 240), defaults), Error);
  for (const double bad : {0.0, -0.1, std::numeric_limits<double>::quiet_NaN()}) {
    SlamOptions m;
    m.motion.first_motion_sigma_translation = bad;
    EXPECT_THROW(SlamSystem(Camera(500, 500, 160, 120, 320, 240), m), Error) << bad;
  }
  SlamOptions v;
  v.manhattan.rotation_far_min_segments = -1;
  EXPECT_THROW(SlamSystem(Camera(500, 500, 160, 120, 320, 240), v), Error);
  // Search by projection: radius, ratios and counts.
  for (int i = 0; i < 5; ++i) {
    SlamOptions s;
    if (i == 0) s.odometry.features.guided_radius_px = -1;
    if (i == 1) s.odometry.features.guided_ratio = 0;
    if (i == 2) s.odometry.features.guided_min_inlier_ratio = 1.5;
    if (i == 3) s.odometry.features.guided_max_hamming = 0;
    if (i == 4) s.odometry.features.guided_rounds = 0;
    EXPECT_THROW(SlamSystem(Camera(500, 500, 160, 120, 320, 240), s), Error) << i;
  }
  // Loop closure: distances, angle, counts.
  for (int i = 0; i < 7; ++i) {
    SlamOptions l;
    if (i == 6) l.loop_closure.ratio = 1.5;
    if (i == 0) l.loop_closure.max_distance = 0;
    if (i == 1) l.loop_closure.max_angle_deg = 0;
    if (i == 2) l.loop_closure.min_path = -1;
    if (i == 3) l.loop_closure.candidates = 0;
    if (i == 4) l.loop_closure.min_inliers = 0;
    if (i == 5) l.loop_closure.max_correction = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(SlamSystem(Camera(500, 500, 160, 120, 320, 240), l), Error) << i;
  }
  // ... and by appearance: score, gap, consistency, verification.
  for (int i = 0; i < 6; ++i) {
    SlamOptions l;
    if (i == 0) l.loop_closure.min_score = 0;
    if (i == 1) l.loop_closure.min_gap_keyframes = 0;
    if (i == 2) l.loop_closure.consistency = 0;
    if (i == 3) l.loop_closure.consistency = 101;
    if (i == 4) l.loop_closure.appearance_min_inliers = 0;
    if (i == 5) l.loop_closure.appearance_max_rms_px = std::numeric_limits<double>::infinity();
    EXPECT_THROW(SlamSystem(Camera(500, 500, 160, 120, 320, 240), l), Error) << i;
  }
  // A missing or corrupt vocabulary is the input's error, at construction;
  // with appearance off it is not read.
  {
    const auto bad = std::filesystem::temp_directory_path() / "popslam_test_bad_vocabulary.bin";
    std::ofstream(bad) << "POPVOCAB but no more";
    SlamOptions a;
    a.loop_closure.appearance = true;
    for (const std::string& path : {bad.string(), bad.string() + ".missing"}) {
      a.loop_closure.vocabulary = path;
      EXPECT_THROW(SlamSystem(Camera(500, 500, 160, 120, 320, 240), a), InputError) << path;
    }
    a.loop_closure.appearance = false;
    EXPECT_NO_THROW(SlamSystem(Camera(500, 500, 160, 120, 320, 240), a));
    a.loop_closure.appearance = true;
    a.loop_closure.vocabulary.clear();  // the shipped one
    EXPECT_NO_THROW(SlamSystem(Camera(500, 500, 160, 120, 320, 240), a));
  }
  // start.from = gt without a GT pose on the first keyframe.
  SlamOptions g;
  g.start.from = StartMode::kGroundTruth;
  SlamSystem slam(Camera(500, 500, 160, 120, 320, 240), g);
  EXPECT_THROW(slam.process(FrameInput{}), Error);
}

// A grey frame runs as its BGR expansion (same trajectory); an image of
// another type is refused with the frame named, not read as BGR bytes.
TEST(SlamSystem, GreyFramesAsBgrOtherTypesRefused) {
  const synth::SynthSequence seq = small_room(15);
  SlamOptions opt;
  opt.start.from = StartMode::kGroundTruth;
  SlamSystem a(seq.camera, opt), b(seq.camera, opt);
  for (std::size_t i = 0; i < seq.frames.size(); i += 5) {
    const auto& f = seq.frames[i];
    cv::Mat grey, grey_bgr;
    cv::cvtColor(f.rgb, grey, cv::COLOR_BGR2GRAY);
    cv::cvtColor(grey, grey_bgr, cv::COLOR_GRAY2BGR);
    const KeyframeResult ra = a.process({f.timestamp, "f", grey, f.ground_mask, f.T_world_cam, {}});
    const KeyframeResult rb = b.process({f.timestamp, "f", grey_bgr, f.ground_mask, f.T_world_cam, {}});
    for (int j = 0; j < 7; ++j) EXPECT_EQ(ra.T_world_cam.data()[j], rb.T_world_cam.data()[j]);
  }
  SlamSystem c(seq.camera, opt);
  cv::Mat wide;
  seq.frames[0].rgb.convertTo(wide, CV_16UC3, 256);
  try {
    c.process({seq.frames[0].timestamp, "frame_0", wide, {}, seq.frames[0].T_world_cam, {}});
    ADD_FAILURE() << "a 16-bit image was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("frame_0"), std::string::npos) << e.what();
  }
}

// Automatic keyframes of the sources that do not track every frame: the
// frames nearest 1/3 s apart (the paper's every 10th at 30 Hz), at least
// every frame; keyframes.every overrides.
TEST(RunOptions, AutomaticKeyframeStrideFollowsTheFrameRate) {
  KeyframeOptions k;
  EXPECT_EQ(k.stride(1.0 / 30), 10);
  EXPECT_EQ(k.stride(0.1), 3);
  EXPECT_EQ(k.stride(0.67), 1);  // the TUM cabinet keyframes
  EXPECT_EQ(k.stride(0.0), 10);  // unknown: 30 Hz
  EXPECT_EQ(k.stride(std::nan("")), 10);
  k.every = 4;
  EXPECT_EQ(k.stride(0.67), 4);
  k.every = 0;
  k.interval_s = 0;
  EXPECT_THROW(k.check(), Error);
}

TEST(SlamOptions, DefaultConfigParsesBack) {
  const std::string yaml = default_config_yaml();
  const std::string path = (std::filesystem::temp_directory_path() / "popslam_test_default.yaml").string();
  {
    std::ofstream os(path);
    os << yaml;
  }
  RunOptions o;
  o.slam.start.camera_height = 7;
  o.keyframes.every = 3;
  EXPECT_NO_THROW(load_options(path, o));
  EXPECT_EQ(o.slam.start.camera_height, 1.0);  // the file states the default
  EXPECT_EQ(o.keyframes.every, 0);  // automatic
  {
    std::ofstream os(path);
    os << "association:\n  max_angel_deg: 3\n";  // typo
  }
  EXPECT_THROW(load_options(path, o), InputError);
}

// Modes are names from a fixed list; a wrong one is refused with the list and
// the line. Keys that moved when the options were nested name their new place.
TEST(SlamOptions, ModesAndMovedKeysAreExplained) {
  const std::string path = (std::filesystem::temp_directory_path() / "popslam_test_moved.yaml").string();
  int line = 0;
  const auto error_of = [&](const std::string& yaml) -> std::string {
    std::ofstream(path) << yaml;
    RunOptions o;
    try {
      load_options(path, o);
    } catch (const InputError& e) {
      line = e.line();
      return e.what();
    }
    return "";
  };
  const std::string bad_mode = error_of("start:\n  from: vp\nodometry:\n  depth: map\n");
  EXPECT_NE(bad_mode.find("one of keyframe, landmarks"), std::string::npos) << bad_mode;
  EXPECT_EQ(line, 4);  // the line of the value
  // The stages' modes list their names too; moved keys name their new place.
  for (const auto& [yaml, expected] : std::vector<std::pair<std::string, std::string>>{
           {"segment:\n  backend: cnn", "one of classical, masks, onnx"},
           {"lines:\n  method: hough", "one of fld, fld_ximgproc, lsd"},
           {"lines:\n  lsd_refine: full", "one of none, std, adv"},
           {"odometry:\n  features:\n    pnp: p4p", "one of epnp, lo-p3p, lo-ap3p"},
           {"backend:\n  plane_error: euler", "one of quaternion, normal_offset"},
           {"backend:\n  robust_loss: tukey", "one of none, huber, cauchy"},
           {"backend:\n  window:\n    linear_solver: qr", "one of dense_schur, dense_normal_cholesky, sparse_normal_cholesky"},
           {"odometry_depth: landmarks", "is now 'odometry.depth'"},
           {"vp_rotation_sigma_deg: 2", "is now 'manhattan.rotation_sigma_deg'"},
           {"keyframe_every: 3", "is now 'keyframes.every'"},
           {"cloud_color: image", "is now 'outputs.cloud_color'"},
           {"plane_noise:\n  offset0: 0.1", "is now 'backend.noise'"},
           {"odometry: file", "is now 'odometry.source'"},
           {"loop_closure: false", "is now 'loop_closure.enabled'"},
           {"manhattan:\n  iterations: 10", "is now 'manhattan.vanishing_points.iterations'"}}) {
    const std::string e = error_of(yaml + "\n");
    EXPECT_NE(e.find(expected), std::string::npos) << yaml << ": " << e;
  }
  // The new keys read.
  std::ofstream(path) << "odometry:\n  depth: landmarks\n  features:\n    pnp: epnp\nkeyframes:\n  every: 3\noutputs:\n"
                         "  cloud_color: image\nsegment:\n  backend: masks\nlines:\n  method: lsd\n  lsd_refine: adv\n"
                         "backend:\n  plane_error: quaternion\n  robust_loss: cauchy\n  window:\n"
                         "    linear_solver: sparse_normal_cholesky\n";
  RunOptions o;
  load_options(path, o);
  EXPECT_EQ(o.slam.odometry.features.pnp, PnpMethod::kEpnp);
  EXPECT_EQ(o.slam.segment.backend, SegmentBackend::kMasks);
  EXPECT_EQ(o.slam.lines.method, LineMethod::kLsd);
  EXPECT_EQ(o.slam.lines.lsd_refine, LsdRefine::kAdv);
  EXPECT_EQ(o.slam.backend.plane_error, PlaneErrorModel::kQuaternion);
  EXPECT_EQ(o.slam.backend.robust_loss, RobustLoss::kCauchy);
  EXPECT_EQ(o.slam.backend.window.linear_solver, WindowSolver::kSparseNormalCholesky);
  EXPECT_EQ(o.slam.odometry.depth, OdometryDepth::kLandmarks);
  EXPECT_EQ(o.keyframes.every, 3);
  EXPECT_EQ(o.outputs.cloud_color, CloudColor::kImage);
}

// --first-frame: keyframes first, first + every, ...; the trajectory and its
// GT start at that frame; an index outside the sequence is refused.
TEST(RunSequence, FirstFrameShiftsTheKeyframes) {
  const std::string data = std::string(POPSLAM_SHARED_DIR) + "/data/tum_fr3_cabinet_keyframes";
  const auto out = std::filesystem::temp_directory_path() / "popslam_test_first_frame";
  std::filesystem::remove_all(out);
  RunConfig cfg = gt_start_run(data, "tum-fr3", out, 20);
  cfg.first_frame = 7;
  run_sequence(cfg);
  const Sequence seq = read_sequence(data);
  const Trajectory est = read_trajectory((out / "trajectory.txt").string());
  ASSERT_EQ(est.size(), 3u);  // frames 7, 27, 47 of 58
  EXPECT_NEAR(est[0].t, seq.frames[7].timestamp, 1e-6);
  EXPECT_NEAR(est[2].t, seq.frames[47].timestamp, 1e-6);
  // Started from the GT pose of frame 7: held there by the first-pose prior
  // (sigma 1 mm; the other factors move it by micrometres), while the
  // neighbouring frames are centimetres away.
  EXPECT_LT((est[0].T_world_cam.translation() - seq.frames[7].T_world_cam_gt->translation()).norm(), 1e-3);
  EXPECT_GT((seq.frames[6].T_world_cam_gt->translation() - seq.frames[7].T_world_cam_gt->translation()).norm(), 5e-3);
  cfg.first_frame = 58;
  EXPECT_THROW(run_sequence(cfg), InputError);
  cfg.first_frame = -1;
  EXPECT_THROW(run_sequence(cfg), InputError);
}

// Real data: the first keyframes of TUM fr3/cabinet with the classical
// segmenter, started from the first GT pose.
TEST(RunSequence, CabinetKeyframesOutputs) {
  const std::string data = std::string(POPSLAM_SHARED_DIR) + "/data/tum_fr3_cabinet_keyframes";
  const auto out = std::filesystem::temp_directory_path() / "popslam_test_cabinet";
  std::filesystem::remove_all(out);
  // A copy of the first 6 keyframes' list would need files; instead run the
  // full folder with keyframe_every 10 (6 keyframes: 0, 10, ..., 50).
  const RunSummary s = run_sequence(gt_start_run(data, "tum-fr3", out, 10));
  EXPECT_EQ(s.frames, 58);
  EXPECT_EQ(s.keyframes, 6);
  const Trajectory est = read_trajectory((out / "trajectory.txt").string());
  const Trajectory gt = read_trajectory((out / "groundtruth_keyframes.txt").string());
  ASSERT_EQ(est.size(), 6u);
  ASSERT_EQ(gt.size(), 6u);
  for (const auto& p : est) EXPECT_TRUE(finite(p.T_world_cam));
  // First pose = GT first pose (prior sigma 1 mm).
  EXPECT_LT((est[0].T_world_cam.translation() - gt[0].T_world_cam.translation()).norm(), 0.01);
  for (const char* f : {"planes.json", "cloud.ply", "stats.json", "topdown.png"})
    EXPECT_TRUE(std::filesystem::exists(out / f)) << f;
  const cv::Mat d = load_depth((out / "depth" / "0000_rgb_raw.png").string());
  EXPECT_EQ(d.cols, 640);
  EXPECT_EQ(d.rows, 480);
  EXPECT_TRUE(std::filesystem::exists(out / "labels" / "0000_rgb_raw.png"));
  // Per-keyframe landmark ids (outputs.depth_output = keyframe), read by eval-planes.
  const cv::Mat ids = cv::imread((out / "planes" / "0000_rgb_raw.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(ids.type(), CV_16U);
  double max_id = 0;
  cv::minMaxLoc(ids, nullptr, &max_id);
  EXPECT_GE(max_id, 1.0);  // the floor at least
  const PlaneEvalResult pe = evaluate_planes_dir(data, DatasetFormat::kAuto, "tum-fr3", out.string());
  EXPECT_EQ(pe.frames, 6);
  EXPECT_GT(pe.matches, 0);
  EXPECT_TRUE(std::isfinite(pe.mean_angle_deg));
  // eval-depth: per keyframe, in sequence order, adding up to the total.
  const DepthEvalResult de = evaluate_depth_dir(data, DatasetFormat::kAuto, "tum-fr3", (out / "depth").string());
  ASSERT_EQ(de.frames, 6);
  ASSERT_EQ(de.per_frame.size(), 6u);
  EXPECT_EQ(de.per_frame[0].stem, "0000_rgb_raw");
  EXPECT_EQ(de.per_frame[5].stem, "0050_rgb_raw");
  DepthErrorStats sum;
  for (const DepthEvalFrame& f : de.per_frame) {
    EXPECT_GT(f.stats.compared, 0u);
    sum.add(f.stats);
  }
  EXPECT_EQ(sum.compared, de.stats.compared);
  EXPECT_NEAR(sum.mean_abs_error(), de.stats.mean_abs_error(), 1e-12);
  const auto j = nlohmann::json::parse(depth_eval_report(de, true));
  ASSERT_EQ(j["per_frame"].size(), 6u);
  EXPECT_EQ(j["per_frame"][5]["stem"], "0050_rgb_raw");
  EXPECT_NEAR(j["per_frame"][5]["mean_abs_error_m"].get<double>(), de.per_frame[5].stats.mean_abs_error(), 1e-12);
}

// A wall x = 1 with its ground edge from y = 2.5 to 3.5 seen from the origin:
// perpendicular distance 1 m, range to the centre of the 2.5 m high wall
// |(1, 3, 1.25)|, also when its top is cut lower (an object face): the
// pop-up plane comes from the same foot edge, so its noise must not change.
TEST(SlamSystem, MeasurementRangeIsTheRangeToTheFullWallCentre) {
  PoppedPlane w;
  w.label = PlaneLabel::kWall;
  w.plane_world = Plane::from_point_normal(Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(-1, 0, 0));
  w.polygon_world = {{1, 2.5, 0}, {1, 3.5, 0}, {1, 3.5, 2.5}, {1, 2.5, 2.5}};
  w.distance_to_camera = 1.0;
  const SE3 T;  // camera at the origin
  EXPECT_NEAR(measurement_range(w, T, 2.5), std::sqrt(1.0 + 9.0 + 1.25 * 1.25), 1e-12);
  w.polygon_world = {{1, 2.5, 0}, {1, 3.5, 0}, {1, 3.5, 0.6}, {1, 2.5, 0.6}};
  EXPECT_NEAR(measurement_range(w, T, 2.5), std::sqrt(1.0 + 9.0 + 1.25 * 1.25), 1e-12);
  // The ground keeps its own distance (camera height).
  PoppedPlane g;
  g.label = PlaneLabel::kGround;
  g.distance_to_camera = 1.2;
  g.polygon_world = {{-1, 1, -1.2}, {1, 1, -1.2}, {1, 3, -1.2}};
  EXPECT_DOUBLE_EQ(measurement_range(g, T, 2.5), 1.2);
}

// Camera 1 m above the floor at the origin looking along world +y (x right,
// y down = world -z). A wall x = 1 whose ground edge starts at y = 2.5: the
// nearest edge point (1, 2.5, 0) is sqrt(8.25) = 2.87 m away, viewing angle
// asin(1 / 2.87) = 20.4 deg, however far down the corridor the edge runs.
TEST(SlamSystem, ObliqueWallIsJudgedAtTheNearestPointOfItsGroundEdge) {
  const Camera cam(500, 500, 320, 240, 640, 480);
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(1, 0, 0);
  R.col(1) = Eigen::Vector3d(0, 0, -1);
  R.col(2) = Eigen::Vector3d(0, 1, 0);
  const SE3 T(R, Eigen::Vector3d(0, 0, 1));
  auto pixel = [&](const Eigen::Vector3d& X) { return *cam.project(T.inverse() * X); };
  PoppedPlane w;
  w.label = PlaneLabel::kWall;
  w.distance_to_camera = 1.0;
  w.ground_edge = {pixel({1, 2.5, 0}), pixel({1, 3.5, 0})};
  EXPECT_FALSE(wall_too_oblique(cam, w, T, 10.0));
  EXPECT_TRUE(wall_too_oblique(cam, w, T, 25.0));
  EXPECT_FALSE(wall_too_oblique(cam, w, T, 0.0));  // gate off
  // A corridor side wall running to y = 12 m: its polygon centre is ~7.4 m
  // away (7.8 deg), but its near end is as well conditioned as above.
  PoppedPlane side = w;
  side.ground_edge = {pixel({1, 2.5, 0}), pixel({1, 12, 0})};
  EXPECT_FALSE(wall_too_oblique(cam, side, T, 10.0));
  EXPECT_TRUE(wall_too_oblique(cam, side, T, 25.0));
  // Seen exactly edge-on (through the camera centre): always dropped.
  PoppedPlane edge_on = w;
  edge_on.distance_to_camera = 0.0;
  EXPECT_TRUE(wall_too_oblique(cam, edge_on, T, 1.0));
  // An edge above the horizon does not meet the floor: dropped.
  PoppedPlane sky = w;
  sky.ground_edge = {Eigen::Vector2d(100, 100), Eigen::Vector2d(200, 100)};
  EXPECT_TRUE(wall_too_oblique(cam, sky, T, 1.0));
  // The ground is never dropped.
  PoppedPlane g;
  g.label = PlaneLabel::kGround;
  g.distance_to_camera = 1.0;
  EXPECT_FALSE(wall_too_oblique(cam, g, T, 89.0));
}

TEST(SlamSystem, LevelCameraPoseFromUpMatchesConvention) {
  // docs: a level camera at 1 m is R_wc = [[1,0,0],[0,0,1],[0,-1,0]].
  const SE3 T = pose_from_up(Eigen::Vector3d(0, -1, 0), 1.0);
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  EXPECT_NEAR((T.rotation() - R).norm(), 0, 1e-12);
  EXPECT_NEAR((T.translation() - Eigen::Vector3d(0, 0, 1)).norm(), 0, 1e-12);
  // A camera pitched down 10 deg: its up vector has a -z (backward) part;
  // the pose maps it back to world up.
  const double a = 10 * M_PI / 180;
  const Eigen::Vector3d up(0, -std::cos(a), -std::sin(a));
  const SE3 P = pose_from_up(up, 1.4);
  EXPECT_NEAR((P.rotation() * up - Eigen::Vector3d::UnitZ()).norm(), 0, 1e-12);
}

// Real data: ICL-NUIM office kt3, every 3rd frame (34 keyframes), classical
// segmentation, from the first GT pose. The rendered office has enough
// texture for ORB: the feature odometry must carry (almost) every keyframe
// and beat the paper's constant-velocity model. Measured (default options):
// features 0.083 m ATE with 33/33 odometry keyframes, constant velocity
// 1.54 m (with walls.factor = plane: 0.100 / 0.847 m); the assertion keeps a
// factor 2 between them.
TEST(RunSequence, IclFeatureOdometryBeatsConstantVelocity) {
  const std::string data = std::string(POPSLAM_SHARED_DIR) + "/data/icl_office_kt3";
  const auto root = std::filesystem::temp_directory_path() / "popslam_test_icl_odometry";
  std::filesystem::remove_all(root);
  std::filesystem::create_directories(root);
  auto run = [&](const std::string& odometry) {
    const auto cfg_path = root / (odometry + ".yaml");
    std::ofstream(cfg_path) << "odometry:\n  source: " << odometry << "\n";
    RunConfig cfg = gt_start_run(data, "icl", root / odometry, 3);
    cfg.config = cfg_path.string();
    run_sequence(cfg);
    return run_ate(root / odometry).stats.rmse;
  };
  const double ate_features = run("features");
  const double ate_cv = run("constant_velocity");
  std::ifstream stats(root / "features" / "stats.json");
  const nlohmann::json js = nlohmann::json::parse(stats);
  EXPECT_EQ(js.at("keyframes").get<int>(), 34);
  // Every keyframe but the first has a previous one; allow 3 of 33 to fail.
  EXPECT_GE(js.at("keyframes_feature_odometry").get<int>(), 30);
  EXPECT_LT(ate_features, 0.5 * ate_cv) << "features " << ate_features << " m, constant velocity " << ate_cv << " m";
}

// Real data where the floor leaves the view: ICL-NUIM office kt3, every
// frame, with the true floor masks (from the GT depth and poses). From frame
// ~60 the desk front fills the image bottom, the floor is a sliver, no wall is
// popped and the previous keyframe's own planes give its matches no depth:
// without the map's depth the odometry failed on 31 of 99 keyframes and the
// motion model, with nothing in view to hold it, drifted 1.35 m from a camera
// moving 3 mm per frame (ATE 0.52 m); with it 98 of 99 and 0.16 m. The
// assertions keep room on both sides (the classical masks, which take the
// desk front for floor, keep walls in view: 0.031 m either way).
TEST(RunSequence, IclFloorOutOfViewOdometryTakesDepthFromTheMap) {
  const std::string data = std::string(POPSLAM_SHARED_DIR) + "/data/icl_office_kt3";
  const auto root = std::filesystem::temp_directory_path() / "popslam_test_icl_map_depth";
  std::filesystem::remove_all(root);
  std::filesystem::create_directories(root / "masks");
  {
    Camera cam = load_camera("icl");
    Sequence seq = read_sequence(data);
    to_standard_convention(cam, seq);
    const FloorAlignment floor = estimate_floor(seq, cam);
    for (const SequenceFrame& f : seq.frames)
      cv::imwrite((root / "masks" / (std::filesystem::path(f.rgb_path).stem().string() + ".png")).string(),
                  gt_floor_mask_refined(load_depth(f.depth_path, seq.depth_scale), cam, *f.T_world_cam_gt,
                                        floor.floor_world));
  }
  auto run = [&](bool fallback) {
    const std::string name = fallback ? "on" : "off";
    const auto cfg_path = root / (name + ".yaml");
    std::ofstream(cfg_path) << "odometry:\n  map_depth_fallback: " << (fallback ? "true" : "false") << "\n";
    RunConfig cfg = gt_start_run(data, "icl", root / name, 1);
    cfg.config = cfg_path.string();
    cfg.masks = (root / "masks").string();
    run_sequence(cfg);
    std::ifstream stats(root / name / "stats.json");
    const nlohmann::json js = nlohmann::json::parse(stats);
    EXPECT_EQ(js.at("keyframes").get<int>(), 100);
    return std::make_tuple(run_ate(root / name).stats.rmse, js.at("keyframes_feature_odometry").get<int>(),
                           js.at("keyframes_map_depth_odometry").get<int>());
  };
  const auto [ate_on, odo_on, map_on] = run(true);
  const auto [ate_off, odo_off, map_off] = run(false);
  EXPECT_GE(odo_on, 90);
  EXPECT_LE(odo_off, 80);
  EXPECT_GE(map_on, 20);
  EXPECT_EQ(map_off, 0);
  EXPECT_LT(ate_on, 0.5 * ate_off) << "with the map's depth " << ate_on << " m, without " << ate_off << " m";
}

// The back end given the true motion (odometry.source = file with the ground truth
// as the external odometry, sigma 2 cm / 0.5 deg per keyframe): the plane
// factors and vanishing-point rotations must not pull the trajectory off it.
// Measured 0.044 m on the 8.27 m path (0.066 m with the camera-height prior,
// odometry.file.height_prior, which the hand-held camera's 0.4 m height range
// works against): 0.53 % and 0.80 % of the path, 0.65 % between them (the
// issue's bound is 2 %). The feature odometry
// gives 0.12 m here: the gap is the odometry, not the graph.
TEST(RunSequence, CabinetWithTrueOdometryStaysOnIt) {
  const std::string data = std::string(POPSLAM_SHARED_DIR) + "/data/tum_fr3_cabinet_keyframes";
  const auto root = std::filesystem::temp_directory_path() / "popslam_test_file_odometry";
  RunConfig cfg = gt_odometry_run(data, root);
  run_sequence(cfg);
  const AteResult ate = run_ate(root / "out");
  EXPECT_LT(ate.stats.rmse, 0.0065 * ate.gt_length) << "path " << ate.gt_length << " m";
  std::ifstream stats(root / "out" / "stats.json");
  const nlohmann::json js = nlohmann::json::parse(stats);
  EXPECT_EQ(js.at("keyframes_file_odometry").get<int>(), js.at("keyframes").get<int>() - 1);
  EXPECT_EQ(js.at("keyframes_feature_odometry").get<int>(), 0);

  // Bad input: a missing odometry file and a malformed line name the file.
  cfg.odometry = (root / "missing.txt").string();
  EXPECT_THROW(run_sequence(cfg), InputError);
  std::ofstream(root / "bad.txt") << "1.0 0 0 0 0 0 0 1\n2.0 0 0 zero 0 0 0 1\n";
  cfg.odometry = (root / "bad.txt").string();
  try {
    run_sequence(cfg);
    ADD_FAILURE() << "malformed odometry file accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.txt"), std::string::npos) << e.what();
    EXPECT_EQ(e.line(), 2) << e.what();
  }
  // odometry.source = file in the config without a file.
  std::ofstream(root / "file.yaml") << "odometry:\n  source: file\n";
  cfg.odometry.clear();
  cfg.config = (root / "file.yaml").string();
  EXPECT_THROW(run_sequence(cfg), Error);
}

// With the GT as odometry and no camera-height prior (the default with an
// external odometry, set here explicitly), the object-top edges
// are what hold the camera height against the cabinet. Unconfirmed, a
// landmark's first top sets its top outright: on cabinet keyframe 0 the front
// face's top was taken where the floor reappears behind the cabinet (0.76 m
// against the true 0.56 m), and the right tops of the next keyframes were
// then refused as more than top_edges.agree away. With the first top confirmed
// by a second keyframe the map depth is 5.2 cm mean, 91.6 % within 0.1 m
// (top_edges.confirm off: 10.2 cm, 70 % with top_edges.shared, 8.5 cm, 75 %
// without; the target: 5 cm, 90 %). 7 cm and 85 % lie between.
TEST(RunSequence, CabinetWithTrueOdometryObjectTopsNeedConfirming) {
  const std::string data = std::string(POPSLAM_SHARED_DIR) + "/data/tum_fr3_cabinet_keyframes";
  const auto root = std::filesystem::temp_directory_path() / "popslam_test_cabinet_tops";
  RunConfig cfg = gt_odometry_run(data, root);
  cfg.config = (root / "slam.yaml").string();
  std::ofstream(cfg.config) << "motion:\n  height_prior_sigma: 0\n";
  run_sequence(cfg);
  const DepthEvalResult de = evaluate_depth_dir(data, DatasetFormat::kAuto, "tum-fr3", (root / "out" / "depth").string());
  ASSERT_EQ(de.frames, 58);
  EXPECT_LT(de.stats.mean_abs_error(), 0.07);
  EXPECT_GT(de.stats.fraction_within(), 0.85);
  RecordProperty("map_depth_m", std::to_string(de.stats.mean_abs_error()));
  RecordProperty("map_within", std::to_string(de.stats.fraction_within()));
}

// The main job on real data with the default configuration: TUM fr3/cabinet,
// every frame a keyframe, classical segmentation, from the first GT pose.
// Measured 0.12 m ATE over the 8.27 m path (1.4 %; the paper's system on a
// different TUM sequence: 3.9 %); without the vanishing-point rotation and
// height priors it was 15 %, and the failure modes seen while choosing them
// (a PnP on wrong-depth points repeated by the motion model, height drift)
// gave 20-40 %. 8 % separates the two.
TEST(RunSequence, CabinetDefaultsWithinEightPercentOfThePath) {
  const std::string data = std::string(POPSLAM_SHARED_DIR) + "/data/tum_fr3_cabinet_keyframes";
  const auto out = std::filesystem::temp_directory_path() / "popslam_test_cabinet_full";
  std::filesystem::remove_all(out);
  run_sequence(gt_start_run(data, "tum-fr3", out, 1));
  const AteResult ate = run_ate(out);
  ASSERT_EQ(ate.pairs, 58u);
  EXPECT_LT(ate.stats.rmse, 0.08 * ate.gt_length) << "ATE " << ate.stats.rmse << " m over " << ate.gt_length << " m";
  // The map planes against the GT depth's RANSAC planes: measured 1.0 deg
  // mean (1.7 before manhattan.vertical_is_world_up); the
  // issue's target is 2 deg, 4 catches a broken map.
  const PlaneEvalResult pe = evaluate_planes_dir(data, DatasetFormat::kAuto, "tum-fr3", out.string());
  EXPECT_LT(pe.mean_angle_deg, 4.0);
  // stats.json accounts for every keyframe after the first: feature odometry
  // used, or the reason it was not (measured 45 used; 8 too few RANSAC
  // inliers, also by projection, 2 too few matches with depth, 2
  // contradicted by the VPs).
  std::ifstream is(out / "stats.json");
  const auto st = nlohmann::json::parse(is);
  int rejected = 0;
  for (const auto& [reason, n] : st["odometry_rejections"].items()) {
    EXPECT_FALSE(reason.empty());
    rejected += n.get<int>();
  }
  EXPECT_EQ(st["keyframes_feature_odometry"].get<int>() + rejected, 57);
  // Which matcher kernel ran, so timings from different CPUs can be compared.
  EXPECT_EQ(st["match_kernel"].get<std::string>(), automatic_match_kernel());
  // 45 measured; 31 without the search by projection (odometry.features.guided_*),
  // 24 before the floor reached the cabinet's base (the contact-strip climb,
  // segment/classical_segmenter.h), whose faces give depth on keyframes
  // 13-21; EPnP gave 20.
  EXPECT_GE(st["keyframes_feature_odometry"].get<int>(), 36);
  // Each odometry factor against the GT relative motion: measured 0.047 m
  // RMS over the feature odometry's 45, 0.087 m over the motion model's 12.
  // The odometry must beat the model it replaces.
  const auto& me = st["motion_error_vs_gt"];
  EXPECT_EQ(me["features"]["count"].get<int>(), st["keyframes_feature_odometry"].get<int>());
  EXPECT_EQ(me["features"]["count"].get<int>() + me["motion_model"]["count"].get<int>(), 57);
  EXPECT_LT(me["features"]["rms_translation_m"].get<double>(), me["motion_model"]["rms_translation_m"].get<double>());
  EXPECT_GT(me["motion_model"]["rms_translation_m"].get<double>(), 0.0);
}

// The Manhattan frame's vertical is the world's z (manhattan.vertical_is_world_up):
// against the floor in each keyframe's own GT depth the cameras' up is off by
// 0.98 deg on average (the GT poses themselves: ~1 deg). With the frame's
// vertical taken from the first keyframe's vanishing points it was 1.70 deg:
// every keyframe's rotation prior repeated that image's tilt error (the whole
// trajectory 1.4 deg off the floor normal). 1.3 deg lies between the two.
TEST(RunSequence, CabinetCamerasStayLevelWithTheFloorInTheirDepth) {
  const std::string data = std::string(POPSLAM_SHARED_DIR) + "/data/tum_fr3_cabinet_keyframes";
  const auto root = std::filesystem::temp_directory_path() / "popslam_test_cabinet_level";
  std::filesystem::remove_all(root);
  std::filesystem::create_directories(root);
  run_sequence(gt_start_run(data, "tum-fr3", root / "level", 1));
  const double level = mean_tilt_against_depth_floor_deg(data, "tum-fr3", root / "level");
  EXPECT_LT(level, 1.3);
  RunConfig cfg = gt_start_run(data, "tum-fr3", root / "tilted", 1);
  cfg.config = (root / "tilted.yaml").string();
  std::ofstream(cfg.config) << "manhattan:\n  vertical_is_world_up: false\n";
  run_sequence(cfg);
  const double tilted = mean_tilt_against_depth_floor_deg(data, "tum-fr3", root / "tilted");
  EXPECT_GT(tilted, 1.3) << "level " << level;
  RecordProperty("mean_tilt_level_deg", std::to_string(level));
  RecordProperty("mean_tilt_tilted_deg", std::to_string(tilted));
}

// odometry.depth: landmarks (the previous keyframe's features take their
// depth from the landmark planes, not its own pop-up) on the same run:
// measured 0.12 m (1.5 %), the feature odometry used on 40 keyframes (0.17 m
// and 31 without the search by projection); the bounds are the default's
// above.
TEST(RunSequence, CabinetWithLandmarkDepthForTheOdometry) {
  const std::string data = std::string(POPSLAM_SHARED_DIR) + "/data/tum_fr3_cabinet_keyframes";
  const auto out = std::filesystem::temp_directory_path() / "popslam_test_cabinet_landmark_depth";
  std::filesystem::remove_all(out);
  std::filesystem::create_directories(out);
  RunConfig cfg = gt_start_run(data, "tum-fr3", out, 1);
  cfg.config = (out / "slam.yaml").string();
  std::ofstream(cfg.config) << "odometry:\n  depth: landmarks\n";
  run_sequence(cfg);
  const AteResult ate = run_ate(out);
  ASSERT_EQ(ate.pairs, 58u);
  EXPECT_LT(ate.stats.rmse, 0.08 * ate.gt_length) << "ATE " << ate.stats.rmse << " m over " << ate.gt_length << " m";
  std::ifstream is(out / "stats.json");
  EXPECT_GE(nlohmann::json::parse(is)["keyframes_feature_odometry"].get<int>(), 15);
}

// The pop-up's per-keyframe diagnostics (object top edges skipped, a
// ground-only model) are routine in the SLAM: counted in stats.json and
// logged at debug level, not printed as warnings between the progress
// lines. TUM cabinet every 10th frame: 4 of its 6 keyframes warn.
TEST(RunSequence, PopupWarningsAreCountedNotPrinted) {
  const std::string data = std::string(POPSLAM_SHARED_DIR) + "/data/tum_fr3_cabinet_keyframes";
  const auto out = std::filesystem::temp_directory_path() / "popslam_test_popup_warnings";
  std::filesystem::remove_all(out);
  const auto sink = std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(10000);
  const auto previous = spdlog::default_logger();
  const auto previous_level = previous->level();
  spdlog::set_default_logger(std::make_shared<spdlog::logger>("capture", sink));
  spdlog::set_level(spdlog::level::info);
  run_sequence(gt_start_run(data, "tum-fr3", out, 10));
  spdlog::set_default_logger(previous);
  spdlog::set_level(previous_level);  // the other tests keep the level they started with
  int popup_lines = 0;
  for (const std::string& line : sink->last_formatted()) popup_lines += line.find("pop-up:") != std::string::npos;
  EXPECT_EQ(popup_lines, 0);
  std::ifstream is(out / "stats.json");
  const auto stats = nlohmann::json::parse(is);
  EXPECT_GE(stats["keyframes_popup_warnings"].get<int>(), 1);
  EXPECT_LE(stats["keyframes_popup_warnings"].get<int>(), stats["keyframes"].get<int>());
}

// TUM cabinet keyframe 20 (the yellow screen behind the cabinet): 22
// matches with keyframe 19, so its pose rests on the motion model and a
// vanishing-point rotation 9.3 deg off, and it ended 9.0 deg off the GT
// with 1.5 m mean map depth error there. Keyframe 21's features PnP-ed the
// other way round, keyframe 20's features on keyframe 21's pop-up (226
// inliers, 1.3 deg from the GT motion), put it 7.7 deg from its estimate:
// the rotation-only factor alone brings it to 5.2 deg (its own
// vanishing-point prior, 1 deg, against the factor's 0.71 deg, keeps it from
// the GT); with that prior taken out (odometry.backward_rotation_drops_vp) 2.7 deg.
// 7 and 4 deg sit between the measured values.
TEST(RunSequence, CabinetBackwardRotationTurnsAWrongAttitudeBack) {
  const auto root = std::filesystem::temp_directory_path() / "popslam_test_cabinet_backward";
  std::filesystem::remove_all(root);
  const std::vector<std::pair<std::string, std::string>> runs{
      {"off", "odometry:\n  backward_rotation_min_inliers: 0"},
      {"factor", "odometry:\n  backward_rotation_drops_vp: false"},
      {"default", "odometry:\n  backward_rotation_drops_vp: true"}};
  std::map<std::string, double> err20;
  std::map<std::string, int> factors, dropped;
  for (const auto& [name, yaml] : runs) {
    const auto out = root / name;
    const auto stats = cabinet_run_with(out, yaml);
    factors[name] = stats["backward_rotation_factors"].get<int>();
    dropped[name] = stats["backward_rotation_vp_dropped"].get<int>();
    const Trajectory est = read_trajectory((out / "trajectory.txt").string());
    const Trajectory gt = read_trajectory((out / "groundtruth_keyframes.txt").string());
    ASSERT_EQ(est.size(), 58u);
    ASSERT_EQ(gt.size(), 58u);
    err20[name] = Eigen::AngleAxisd(gt[20].T_world_cam.rotation().transpose() * est[20].T_world_cam.rotation()).angle() *
                  180.0 / M_PI;
  }
  EXPECT_EQ(factors["off"], 0);
  EXPECT_GE(factors["factor"], 1);
  EXPECT_EQ(dropped["factor"], 0);
  EXPECT_GE(dropped["default"], 1);
  EXPECT_GT(err20["off"], 7.0);
  EXPECT_LT(err20["factor"], 7.0);
  EXPECT_GT(err20["factor"], 4.0);
  EXPECT_LT(err20["default"], 4.0);
}

// Frontal views of the TUM cabinet (keyframes 15-17) cut its front at the
// top plate's lower edge, 0.485 m at the GT pose, where every other view cuts
// at the plate's top, 0.557 m. Both are measurements of one top variable, so
// the low ones lifted the camera: 0.12 / 0.11 / 0.10 m too high. With the
// SLAM's top_line_lip_band the frontal views take the plate's top too:
// 0.05 m each (mean 0.102 -> 0.048 m), and the every-frame map 7.49 -> 6.32
// cm (77.0 -> 86.3 % within 0.1 m; on 2026-12-23, with the object tops in
// the outputs, 6.59 -> 5.37 cm, 6.94 -> 5.58 cm without them). Bounds near
// halfway between the measured figures.
TEST(RunSequence, CabinetTopPlateIsTheFaceTopInEveryView) {
  const auto root = std::filesystem::temp_directory_path() / "popslam_test_cabinet_lip";
  std::filesystem::remove_all(root);
  std::map<bool, double> dz;
  std::map<bool, double> depth;
  const std::string data = std::string(POPSLAM_SHARED_DIR) + "/data/tum_fr3_cabinet_keyframes";
  for (const bool on : {false, true}) {
    const auto out = root / (on ? "on" : "off");
    cabinet_run_with(out, on ? "popup: {}" : "popup:\n  top_line_lip_band: 0");
    const Trajectory est = read_trajectory((out / "trajectory.txt").string());
    const Trajectory gt = read_trajectory((out / "groundtruth_keyframes.txt").string());
    ASSERT_EQ(est.size(), 58u);
    ASSERT_EQ(gt.size(), 58u);
    for (const int k : {15, 16, 17})
      dz[on] += std::abs(est[k].T_world_cam.translation().z() - gt[k].T_world_cam.translation().z()) / 3;
    depth[on] = evaluate_depth_dir(data, DatasetFormat::kAuto, "tum-fr3", (out / "depth").string()).stats.mean_abs_error();
  }
  EXPECT_GT(dz[false], 0.08);
  EXPECT_LT(dz[true], 0.08);
  EXPECT_LT(depth[true], 0.060) << "without the band " << depth[false] << " m";
  EXPECT_GT(depth[false], 0.060);
}

// Object tops in the outputs (OutputOptions::object_tops): TUM cabinet, every
// frame from frame 0. At keyframe 13 the classical segmentation takes the
// cabinet's lit top for floor; popped on the floor it lies 0.57 m too low,
// 1-2 m too far. The mapped faces (four, one shared top height) bound the
// top, and those pixels go onto it. Measured: keyframe 13 0.122 -> 0.060 m
// mean abs error (89.0 -> 93.8 % within 0.1 m), the whole map 5.58 -> 5.37
// cm, 89.5 -> 89.7 %; the trajectory is the same to the bit (outputs only).
// Bounds halfway (the map's gain as a difference); planes.json lists the one
// top, its height the faces'.
TEST(RunSequence, CabinetTopSeenAsFloorGoesOntoTheObjectTop) {
  const auto root = std::filesystem::temp_directory_path() / "popslam_test_cabinet_object_tops";
  std::filesystem::remove_all(root);
  const std::string data = std::string(POPSLAM_SHARED_DIR) + "/data/tum_fr3_cabinet_keyframes";
  std::map<bool, double> map_error, kf13_error;
  std::map<bool, std::string> trajectory;
  for (const bool on : {false, true}) {
    const auto out = root / (on ? "on" : "off");
    cabinet_run_with(out, std::string("outputs:\n  object_tops: ") + (on ? "true" : "false"));
    const DepthEvalResult de = evaluate_depth_dir(data, DatasetFormat::kAuto, "tum-fr3", (out / "depth").string());
    ASSERT_EQ(de.frames, 58);
    map_error[on] = de.stats.mean_abs_error();
    ASSERT_EQ(de.per_frame[13].stem, "0013_rgb_raw");
    kf13_error[on] = de.per_frame[13].stats.mean_abs_error();
    std::ifstream is(out / "trajectory.txt");
    trajectory[on] = std::string(std::istreambuf_iterator<char>(is), {});
    std::ifstream pj(out / "planes.json");
    const nlohmann::json planes = nlohmann::json::parse(pj);
    ASSERT_EQ(planes["object_tops"].size(), on ? 1u : 0u);
    if (on) {
      const double h = planes["object_tops"][0]["height"].get<double>();
      EXPECT_NEAR(h, 0.56, 0.05);  // the GT depth's cabinet: 0.561 m (docs/backend.md)
      int faces = 0;
      for (const auto& p : planes["planes"])
        if (p["top_height"].get<double>() == h) ++faces;
      EXPECT_GE(faces, 2);
    }
  }
  EXPECT_EQ(trajectory[true], trajectory[false]);
  EXPECT_LT(kf13_error[true], 0.091) << "without " << kf13_error[false] << " m";
  EXPECT_GT(kf13_error[false], 0.091);
  // The whole map gains 2.1 mm: at least half of it, whatever else moves the map.
  EXPECT_GT(map_error[false] - map_error[true], 0.00105) << "with " << map_error[true] << " m, without "
                                                         << map_error[false] << " m";
}

// Loop closure by proximity (LoopClosureOptions): TUM cabinet, every
// frame from frame 1, circles the cabinet and ends 0.3-0.5 m from its start.
// Its last keyframes match the first ones (measured: 2 loop factors) and the
// batch solve moves them back: the last five keyframes' mean position error
// 0.115 -> 0.071 m, map depth 6.10 -> 5.26 cm (87.2 -> 90.6 % within 0.1 m;
// 6.14 -> 5.12 cm with the object tops in the outputs). Bounds halfway.
TEST(RunSequence, CabinetLoopClosesOnTheFirstKeyframes) {
  const auto root = std::filesystem::temp_directory_path() / "popslam_test_cabinet_loop";
  std::filesystem::remove_all(root);
  const std::string data = std::string(POPSLAM_SHARED_DIR) + "/data/tum_fr3_cabinet_keyframes";
  std::map<bool, double> depth, end_error;
  std::map<bool, int> loops;
  for (const bool on : {false, true}) {
    const auto out = root / (on ? "on" : "off");
    std::filesystem::create_directories(out);
    RunConfig cfg = gt_start_run(data, "tum-fr3", out, 1);
    cfg.first_frame = 1;
    cfg.config = (out / "slam.yaml").string();
    std::ofstream(cfg.config) << "loop_closure:\n  enabled: " << (on ? "true" : "false") << "\n";
    run_sequence(cfg);
    std::ifstream is(out / "stats.json");
    loops[on] = nlohmann::json::parse(is)["loop_closures"].get<int>();
    const Trajectory est = read_trajectory((out / "trajectory.txt").string());
    const Trajectory gt = read_trajectory((out / "groundtruth_keyframes.txt").string());
    ASSERT_EQ(est.size(), 57u);
    ASSERT_EQ(gt.size(), 57u);
    for (std::size_t k = 52; k < 57; ++k)
      end_error[on] += (est[k].T_world_cam.translation() - gt[k].T_world_cam.translation()).norm() / 5;
    depth[on] = evaluate_depth_dir(data, DatasetFormat::kAuto, "tum-fr3", (out / "depth").string()).stats.mean_abs_error();
  }
  EXPECT_EQ(loops[false], 0);
  EXPECT_GE(loops[true], 1);
  EXPECT_LT(end_error[true], 0.093) << "without loop closure " << end_error[false] << " m";
  EXPECT_GT(end_error[false], 0.093);
  EXPECT_LT(depth[true], 0.0568) << "without loop closure " << depth[false] << " m";
  EXPECT_GT(depth[false], 0.0568);
}

// Loop closure by appearance (loop_closure.appearance) with the proximity
// candidates off, TUM cabinet every keyframe. Measured (2026-12-25): all 58
// keyframes queried, 36 consistent candidates verified, none accepted: the
// only true one that the odometry matches (kf 56 -> 1, 4.4 cm / 1.0 deg from
// the GT) has 32 inliers at 1.67 px, under appearance_min_inliers 40 and over
// appearance_max_rms_px 1.5, which were chosen before the run and are not
// tuned on this test set. What is asserted: the stage runs on every
// keyframe, candidates reach the verification, and no accepted loop is
// false: within 0.3 m / 10 deg of the GT relative pose (several times the
// loop odometry's error, a few cm and a degree, far below a wrong place's:
// the cabinet's other sides are metres and 90 deg apart).
TEST(RunSequence, CabinetAppearanceLoopsWithoutProximityAreNeverFalse) {
  const auto root = std::filesystem::temp_directory_path() / "popslam_test_cabinet_appearance";
  std::filesystem::remove_all(root);
  const nlohmann::json all = cabinet_run_with(root, "loop_closure:\n  proximity: false\n  appearance: true");
  const nlohmann::json& st = all["appearance_loops"];
  EXPECT_EQ(st["queries"].get<int>(), all["keyframes"].get<int>());
  EXPECT_GE(st["candidates"].get<int>(), 1) << st.dump();
  EXPECT_EQ(all["loop_attempts"].get<int>(), 0);  // no proximity candidates
  EXPECT_EQ(st["accepted"].get<int>(), static_cast<int>(st["loops"].size()));
  EXPECT_EQ(all["loop_closures"].get<int>(), st["accepted"].get<int>());
  int rejected = 0;
  for (const auto& [test, n] : st["rejected"].items()) rejected += n.get<int>();
  EXPECT_EQ(st["accepted"].get<int>() + rejected, st["candidates"].get<int>());
  for (const auto& l : st["loops"]) {
    EXPECT_GE(l["error_vs_gt_m"].get<double>(), 0) << l.dump();  // the keyframes carry GT poses
    EXPECT_LT(l["error_vs_gt_m"].get<double>(), 0.3) << l.dump();
    EXPECT_LT(l["error_vs_gt_deg"].get<double>(), 10.0) << l.dump();
    EXPECT_GE(l["keyframe"].get<int>() - l["from"].get<int>(), 20) << l.dump();  // min_gap_keyframes
  }
}

// The second odometry factor from the keyframe before the previous one
// (odometry.skip_keyframes): TUM cabinet, every keyframe, from frames 0-3 the
// ATE went 0.117 / 0.101 / 0.091 / 0.093 -> 0.089 / 0.074 / 0.073 / 0.076 m
// (ratios 0.73-0.82) with 22-24 such factors. 0.9 asks for most of that gain;
// a factor that only repeated the first one's error would leave ~1.0.
TEST(RunSequence, CabinetSkipOdometryFactorLowersTheError) {
  const auto root = std::filesystem::temp_directory_path() / "popslam_test_cabinet_skip";
  std::filesystem::remove_all(root);
  std::map<bool, double> ate;
  std::map<bool, int> factors;
  for (const bool on : {false, true}) {
    const auto out = root / (on ? "on" : "off");
    const auto stats = cabinet_run_with(out, "odometry:\n  skip_keyframes: " + std::string(on ? "1" : "0"));
    factors[on] = stats["odometry_skip_factors"].get<int>();
    const AteResult a = run_ate(out);
    ASSERT_EQ(a.pairs, 58u);
    ate[on] = a.stats.rmse;
  }
  EXPECT_EQ(factors[false], 0);
  EXPECT_GE(factors[true], 15);
  EXPECT_LT(ate[true], 0.9 * ate[false]) << "ATE with " << ate[true] << " m, without " << ate[false] << " m";
}

// Synthetic room, seed 2 (the sequence `popslam synth --preset room --frames
// 150 --seed 2` writes), every 5th frame. Its walls are bare: keyframe 5's
// vanishing points rest on 4 / 1 / 5 segments and put the camera 37 deg off
// its true rotation, 29 deg from the prediction; with too few matches to
// arbitrate, that rotation was taken and the run lost (2.0 m ATE, 41 % of
// the path) when a rotation that far from the prediction did not need two
// segments on every axis (manhattan.rotation_far_min_segments); with it,
// measured 0.07 m. 0.3 m is the scale of the other synthetic runs' worst
// errors (corridor-turns seed 11, 0.33 m).
TEST(RunSequence, SyntheticRoomSparseVanishingPointsDoNotTurnTheCamera) {
  const auto dir = std::filesystem::temp_directory_path() / "popslam_test_room_seed2";
  std::filesystem::remove_all(dir);
  synth::SynthOptions so;
  so.trajectory.frames = 150;
  so.trajectory.seed = so.render.seed = 2;
  synth::render_to_folder(synth::preset_scene("room"), so, (dir / "seq").string());
  const auto run = [&](const std::string& name, int min_segments) {
    RunConfig cfg = gt_start_run((dir / "seq").string(), (dir / "seq" / "calib.yaml").string(), dir / name, 5);
    cfg.masks = (dir / "seq" / "masks").string();
    cfg.config = (dir / (name + ".yaml")).string();
    std::ofstream(cfg.config) << "manhattan:\n  rotation_far_min_segments: " << min_segments << "\n";
    run_sequence(cfg);
    return run_ate(dir / name).stats.rmse;
  };
  const ManhattanOptions defaults;
  EXPECT_LT(run("default", defaults.rotation_far_min_segments), 0.3);
  EXPECT_GT(run("off", 0), 1.0);
}

// A keyframe's support: run-length encoding of its landmark ids and the depth
// of those pixels on the landmark planes (exact ray-plane depth).
TEST(KeyframeSupport, EncodesRunsAndRendersPlaneDepth) {
  const Camera cam(500, 500, 319.5, 239.5, 640, 480);
  cv::Mat index(480, 640, CV_16S, cv::Scalar(-1));
  index(cv::Rect(0, 300, 640, 180)).setTo(0);   // model plane 0 -> landmark 0 (floor)
  index(cv::Rect(100, 50, 200, 250)).setTo(1);  // model plane 1 -> landmark 1 (wall)
  index(cv::Rect(400, 50, 100, 100)).setTo(2);  // model plane 2 -> not sent (-1)
  const KeyframeSupport s = encode_support(index, {0, 1, -1});
  EXPECT_EQ(s.runs.size(), 180u + 250u);  // one run per row and plane
  // Level camera 1.5 m above the floor looking along world +y; wall y = 4.
  const SE3 T = pose_from_up(Eigen::Vector3d(0, -1, 0), 1.5);
  std::vector<Landmark> lm(2);
  lm[0].id = 0, lm[0].label = PlaneLabel::kGround, lm[0].plane_world = Plane(Eigen::Vector3d(0, 0, 1), 0.0);
  lm[1].id = 1, lm[1].label = PlaneLabel::kWall, lm[1].plane_world = Plane(Eigen::Vector3d(0, 1, 0), -4.0);
  const PlaneRender r = render_support(cam, T, lm, s, 100.0, 0.05);
  // Floor at row v: z = 1.5 fy / (v - cy); wall: z = 4 everywhere.
  EXPECT_NEAR(r.depth.at<float>(400, 320), 1.5 * 500 / (400 - 239.5), 1e-5);
  EXPECT_NEAR(r.depth.at<float>(100, 150), 4.0, 1e-5);
  EXPECT_EQ(r.labels.at<std::uint8_t>(100, 150), static_cast<std::uint8_t>(PlaneLabel::kWall));
  EXPECT_EQ(r.depth.at<float>(100, 450), 0.0f);  // plane not sent
  EXPECT_EQ(r.depth.at<float>(10, 10), 0.0f);    // no plane
  EXPECT_EQ(r.plane_index.at<short>(400, 320), 0);
  // An object face with a top 2 m up ends at row cy - fy (2 - 1.5) / 4 =
  // 177: above it nothing, below it the wall as before.
  lm[1].top_height = 2.0;
  const PlaneRender cut = render_support(cam, T, lm, s, 100.0, 0.05);
  EXPECT_EQ(cut.depth.at<float>(100, 150), 0.0f);
  EXPECT_EQ(cut.plane_index.at<short>(100, 150), -1);
  EXPECT_EQ(cut.depth.at<float>(176, 150), 0.0f);
  EXPECT_NEAR(cut.depth.at<float>(178, 150), 4.0, 1e-5);
  EXPECT_NEAR(cut.depth.at<float>(250, 150), 4.0, 1e-5);
  EXPECT_NEAR(cut.depth.at<float>(400, 320), r.depth.at<float>(400, 320), 0);  // the floor has no top
}

// The top-down plot: world x right, y up, to scale; the estimate red over
// the GT black, walls in their plane colour, white elsewhere.
TEST(TopdownPlot, DrawsTrajectoriesAndWallFootprintsToScale) {
  const auto at = [](double x, double y) { return StampedPose{0, SE3(Eigen::Quaterniond::Identity(), {x, y, 1.2})}; };
  const Trajectory est{at(0, 0), at(2, 0)}, gt{at(0, 1), at(2, 1)};
  Landmark wall;
  wall.id = 3, wall.label = PlaneLabel::kWall, wall.plane_world = Plane(Eigen::Vector3d(0, 1, 0), -3.0);
  wall.polygon_world = {{0, 3, 0}, {2, 3, 0}, {2, 3, 2.5}, {0, 3, 2.5}};
  Landmark floor;  // not drawn
  floor.id = 0, floor.label = PlaneLabel::kGround, floor.plane_world = Plane(Eigen::Vector3d(0, 0, 1), 0.0);
  floor.polygon_world = {{-5, -5, 0}, {5, -5, 0}, {5, 5, 0}};
  const TopdownPlot p = render_topdown(est, gt, {floor, wall});
  ASSERT_EQ(p.image.type(), CV_8UC3);
  // Extent 2 x 3 m, the longer side 800 - 2 * 30 px: 740 / 3 px per m.
  EXPECT_NEAR(p.px_per_m, 740.0 / 3.0, 1e-9);
  EXPECT_EQ(p.image.cols, static_cast<int>(std::ceil(2 * p.px_per_m)) + 60);
  EXPECT_EQ(p.image.rows, 800 + 24);  // and the legend's band
  const auto colour = [&](double x, double y) {
    const cv::Point2d q = p.to_px(x, y);
    return p.image.at<cv::Vec3b>(static_cast<int>(std::lround(q.y)), static_cast<int>(std::lround(q.x)));
  };
  EXPECT_EQ(colour(1, 0), cv::Vec3b(0, 0, 220));
  EXPECT_EQ(colour(1, 1), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(colour(1, 3), plane_color(3));
  EXPECT_EQ(colour(1.5, 2.5), cv::Vec3b(255, 255, 255));  // off the grid lines
  EXPECT_EQ(colour(1.5, 0.5), cv::Vec3b(255, 255, 255));
  // Same input, same image.
  EXPECT_EQ(cv::norm(p.image, render_topdown(est, gt, {floor, wall}).image, cv::NORM_INF), 0.0);
  // A wall 100 m away does not set the scale.
  Landmark far = wall;
  far.id = 4, far.plane_world = Plane(Eigen::Vector3d(0, 1, 0), -100.0);
  far.polygon_world = {{0, 100, 0}, {2, 100, 0}, {2, 100, 2.5}, {0, 100, 2.5}};
  EXPECT_NEAR(render_topdown(est, gt, {wall, far}).px_per_m, p.px_per_m, 1e-9);
}

// Floor features on an object's top (odometry.object_tops): a box x in
// [1, 1.8], y in [2, 2.4], 0.56 m high, seen from 1.5 m. A floor keypoint
// whose ray meets the top takes the top's camera-z depth (exact: ray-plane);
// one beside the box, one not on the floor and one without depth keep theirs.
TEST(MapDepth, FloorFeaturesOnAnObjectTopTakeTheTopsDepth) {
  const Camera cam(500, 500, 319.5, 239.5, 640, 480);
  // Looking along +y, pitched down 30 deg, 1.5 m above the floor at the origin.
  const double a = 30 * M_PI / 180;
  const SE3 T = pose_from_up(Eigen::Vector3d(0, -std::cos(a), -std::sin(a)), 1.5);
  ObjectTop top;
  top.axis_u = Eigen::Vector2d(1, 0), top.axis_v = Eigen::Vector2d(0, 1);
  top.u0 = 1, top.u1 = 1.8, top.v0 = 2, top.v1 = 2.4, top.height = 0.56;
  FeatureFrame f;
  std::vector<double> depth;
  auto add = [&](const Eigen::Vector3d& Xw, const Eigen::Vector3d& floor_hit) {
    const Eigen::Vector3d Xc = T.inverse() * Xw;
    const Eigen::Vector2d uv = *cam.project(Xc);
    f.points.emplace_back(static_cast<float>(uv.x()), static_cast<float>(uv.y()));
    depth.push_back((T.inverse() * floor_hit).z());  // the floor's depth along the same ray, as popped
    return Xc.z();
  };
  // The ray through a top point meets the floor further on: C + s (X - C), z = 0.
  const Eigen::Vector3d C = T.translation();
  auto floor_behind = [&](const Eigen::Vector3d& X) { return Eigen::Vector3d(C + (C.z() / (C.z() - X.z())) * (X - C)); };
  const Eigen::Vector3d on_top(1.4, 2.2, 0.56), also_on_top(1.2, 2.3, 0.56);
  const double z_top = add(on_top, floor_behind(on_top));
  add(Eigen::Vector3d(0.5, 2.2, 0), Eigen::Vector3d(0.5, 2.2, 0));  // floor beside the box
  add(also_on_top, floor_behind(also_on_top));                      // not labelled floor
  add(on_top, floor_behind(on_top));                                // no depth
  depth[3] = 0;
  const std::vector<double> before = depth;
  const std::vector<char> on_floor = {1, 1, 0, 1};
  EXPECT_EQ(floor_depth_onto_tops(cam, T, {top}, f, on_floor, depth), 1);
  EXPECT_NEAR(depth[0], z_top, 1e-4);  // float keypoints: the ray misses the point by ~1e-5 px
  EXPECT_GT(before[0] - z_top, 0.5);  // the floor put it over half a metre too far
  EXPECT_EQ(depth[1], before[1]);
  EXPECT_EQ(depth[2], before[2]);
  EXPECT_EQ(depth[3], 0.0);
  EXPECT_EQ(floor_depth_onto_tops(cam, T, {}, f, on_floor, depth), 0);
}

// Real data: TUM cabinet keyframe 13 looks down on the cabinet's lit top,
// which the classical segmentation takes for floor. Its top, fitted to the
// GT depth at the GT pose (points 0.50-0.62 m high; the top is at 0.561 m),
// puts those floor features at their GT depth: measured 192 features, the
// floor's depth 2.11x theirs (median), the top's 0.4 % off (median). Bounds:
// half the count; 1.5x (a floor point 0.56 m below a camera 1.1 m up is ~2x
// as far as the top point on its ray); 2 % (the Kinect depth's noise at
// 1-1.5 m is ~1 %, and the rectangle is fitted to that depth).
TEST(MapDepth, CabinetTopFeaturesTakeTheTopsDepth) {
  const Sequence seq = read_sequence(std::string(POPSLAM_SHARED_DIR) + "/data/tum_fr3_cabinet_keyframes");
  ASSERT_GT(seq.frames.size(), 13u);
  const auto& fr = seq.frames[13];
  const Camera cam = load_camera("tum-fr3");
  const SE3 T = *fr.T_world_cam_gt;
  const cv::Mat bgr = load_rgb(fr.rgb_path);
  const cv::Mat gt = load_depth(fr.depth_path);
  // The top from the GT depth: its points' principal axes and 1-99 % extents.
  std::vector<Eigen::Vector3d> pts;
  for (int v = 0; v < gt.rows; v += 2)
    for (int u = 0; u < gt.cols; u += 2)
      if (const float z = gt.at<float>(v, u); z > 0) {
        const Eigen::Vector3d X = T * cam.back_project(Eigen::Vector2d(u, v), z);
        if (X.z() > 0.50 && X.z() < 0.62) pts.push_back(X);
      }
  ASSERT_GT(pts.size(), 1000u);
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& X : pts) mean += X.head<2>() / static_cast<double>(pts.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& X : pts) cov += (X.head<2>() - mean) * (X.head<2>() - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
  ObjectTop top;
  top.axis_u = es.eigenvectors().col(1), top.axis_v = es.eigenvectors().col(0);
  std::vector<double> us, vs, zs;
  for (const auto& X : pts) us.push_back(X.head<2>().dot(top.axis_u)), vs.push_back(X.head<2>().dot(top.axis_v)), zs.push_back(X.z());
  auto quantile = [](std::vector<double> x, double q) {
    return kth_smallest(x, static_cast<std::size_t>(q * static_cast<double>(x.size() - 1)));
  };
  top.u0 = quantile(us, 0.01), top.u1 = quantile(us, 0.99), top.v0 = quantile(vs, 0.01), top.v1 = quantile(vs, 0.99);
  top.height = quantile(zs, 0.5);
  EXPECT_NEAR(top.height, 0.561, 0.02);
  // Floor features as the SLAM sees them: classical floor mask, floor depth.
  const FeatureFrame f = extract_features(bgr, FeatureOdometryOptions{});
  SegmentationHints hints;
  hints.camera = cam, hints.T_world_cam = T;
  const SegmentationResult seg = make_ground_segmenter(SegmentOptions{})->segment(bgr, hints);
  ASSERT_TRUE(seg.ok);
  std::vector<char> on_floor(f.points.size(), 0);
  std::vector<double> depth(f.points.size(), 0.0);
  const Plane floor_cam = Plane(Eigen::Vector3d::UnitZ(), 0.0).transformed_to(T);
  for (std::size_t i = 0; i < f.points.size(); ++i) {
    const int u = static_cast<int>(std::lround(f.points[i].x)), v = static_cast<int>(std::lround(f.points[i].y));
    if (u < 0 || v < 0 || u >= seg.mask.cols || v >= seg.mask.rows || !seg.mask.at<std::uint8_t>(v, u)) continue;
    const Eigen::Vector3d r = cam.ray(Eigen::Vector2d(f.points[i].x, f.points[i].y));
    const double z = -floor_cam.offset() / floor_cam.normal().dot(r);
    if (!(z > 0)) continue;  // the floor is not ahead along this ray
    on_floor[i] = 1;
    depth[i] = z;
  }
  const std::vector<double> before = depth;
  const int moved = floor_depth_onto_tops(cam, T, {top}, f, on_floor, depth);
  std::vector<double> ratio_floor, err_top;
  for (std::size_t i = 0; i < depth.size(); ++i) {
    if (depth[i] == before[i]) continue;
    const int u = static_cast<int>(std::lround(f.points[i].x)), v = static_cast<int>(std::lround(f.points[i].y));
    const float z = gt.at<float>(v, u);
    if (!(z > 0)) continue;
    ratio_floor.push_back(before[i] / z);
    err_top.push_back(std::abs(depth[i] - z) / z);
  }
  std::printf("cabinet keyframe 13: %d floor features onto the top, floor depth %.2fx the GT (median), top %.1f %% off\n", moved,
              quantile(ratio_floor, 0.5), 100 * quantile(err_top, 0.5));
  EXPECT_GE(moved, 96);
  ASSERT_GE(err_top.size(), 80u);
  EXPECT_GT(quantile(ratio_floor, 0.5), 1.5);
  EXPECT_LT(quantile(err_top, 0.5), 0.02);
}

// Feature depth from the map (odometry.map_depth_fallback): a keypoint without
// depth on a mapped polygon gets the exact ray-plane depth of the nearest
// plane there; keypoints with a depth keep it, keypoints off every polygon
// stay without.
TEST(MapDepth, FillsFeaturesOffTheKeyframePlanesFromTheNearestLandmark) {
  const Camera cam(500, 500, 319.5, 239.5, 640, 480);
  // Level camera 1.5 m above the floor looking along world +y.
  const SE3 T = pose_from_up(Eigen::Vector3d(0, -1, 0), 1.5);
  auto wall = [](double y, double x0, double x1) {
    PoppedPlane p;
    p.label = PlaneLabel::kWall;
    p.plane_world = Plane(Eigen::Vector3d(0, 1, 0), -y);
    p.polygon_world = {{x0, y, 0}, {x1, y, 0}, {x1, y, 3}, {x0, y, 3}};
    p.good = true;
    return p;
  };
  // A wall 4 m ahead spanning x in [-2, 2] and a face 2 m ahead in x in [0, 1].
  const std::vector<PoppedPlane> planes = {wall(4.0, -2, 2), wall(2.0, 0, 1)};
  FeatureFrame f;
  auto pixel_of = [&](const Eigen::Vector3d& Xw) { return *cam.project(T.inverse() * Xw); };
  for (const Eigen::Vector3d& X : {Eigen::Vector3d(-1, 4, 1.5), Eigen::Vector3d(0.5, 2, 1.5),
                                   Eigen::Vector3d(-1, 4, 1.0), Eigen::Vector3d(2.8, 5, 1.5)}) {
    const Eigen::Vector2d uv = pixel_of(X);
    f.points.emplace_back(static_cast<float>(uv.x()), static_cast<float>(uv.y()));
  }
  std::vector<double> depth = {0.0, 0.0, 1.25, 0.0};
  EXPECT_EQ(fill_depth_from_map(cam, T, planes, f, 15.0, 0.05, depth), 2);
  // Camera z of a wall y = c seen from y = 0 looking along +y is c, to the
  // pixel rounding of the render (the wall is fronto-parallel: exact).
  EXPECT_NEAR(depth[0], 4.0, 1e-5);
  EXPECT_NEAR(depth[1], 2.0, 1e-5);   // the nearer face, not the wall behind
  EXPECT_EQ(depth[2], 1.25);          // had a depth: kept
  EXPECT_EQ(depth[3], 0.0);           // its ray meets y = 4 at x = 2.24: off both polygons
  // Nothing to fill: no render, nothing added.
  std::vector<double> full = {1.0, 1.0, 1.0, 1.0};
  EXPECT_EQ(fill_depth_from_map(cam, T, planes, f, 15.0, 0.05, full), 0);
  EXPECT_EQ(fill_depth_from_map(cam, T, {}, f, 15.0, 0.05, depth), 0);
}
