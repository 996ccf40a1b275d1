#include "popslam/synth/segmentation_samples.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "popslam/core/error.h"
#include "popslam/synth/walk.h"

namespace popslam::synth {
namespace {

namespace fs = std::filesystem;
using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kWallMargin = 0.25;  // camera distance to any wall [m]
constexpr double kBoxMargin = 0.1;    // camera distance to box footprints [m]
constexpr double kTooClose = 0.3;     // a wall or object nearer than this fills the view [m]
constexpr double kMaxClassShare = 0.97;

// Scene and view streams must not overlap: scenes use even, views odd indices.
std::uint32_t scene_seed(int seed, int scene_index) {
  return mix_seed(static_cast<std::uint32_t>(seed), 2u * static_cast<std::uint32_t>(scene_index));
}
std::uint32_t view_seed(int seed, int id) {
  return mix_seed(static_cast<std::uint32_t>(seed), 2u * static_cast<std::uint32_t>(id) + 1);
}

Vector2d random_free_point(const Scene& s, SceneRng& r) {
  const auto p =
      random_floor_point(s, r, [&](const Vector2d& q) { return free_floor_point(s, q, kWallMargin, kBoxMargin); }, 10000);
  if (!p) throw Error("random scene '" + s.name + "' has no free floor for the camera");
  return *p;
}

std::array<double, 5> class_fractions(const cv::Mat& classes) {
  std::array<double, 5> n{};
  for (int v = 0; v < classes.rows; ++v) {
    const std::uint8_t* c = classes.ptr<std::uint8_t>(v);
    for (int u = 0; u < classes.cols; ++u) n[c[u] <= kClassCeiling ? c[u] : 4] += 1;
  }
  for (auto& x : n) x /= static_cast<double>(classes.total());
  return n;
}

// Share of pixels nearer than kTooClose that are not floor: a wall or a box
// right in front of the lens (close floor views are wanted).
double close_share(const cv::Mat& classes, const cv::Mat& depth) {
  std::size_t n = 0;
  for (int v = 0; v < classes.rows; ++v) {
    const std::uint8_t* c = classes.ptr<std::uint8_t>(v);
    const float* d = depth.ptr<float>(v);
    for (int u = 0; u < classes.cols; ++u) n += d[u] > 0 && d[u] < kTooClose && c[u] != kClassFloor;
  }
  return static_cast<double>(n) / static_cast<double>(classes.total());
}

// Gain that brings the mean linear radiance of the view to kExposureTarget,
// as a camera's auto exposure would (the random gain then varies around it):
// without it white rooms under strong lights saturate and dark ones drown.
// Measured on a clean 1/8-size render at a low gain, so little clips.
double auto_exposure(Renderer& r, const RenderOptions& ro, const SE3& T) {
  constexpr double kExposureTarget = 0.25, kProbeGain = 0.25;
  RenderOptions probe = ro.clean();
  probe.width = std::max(8, ro.width / 8);
  probe.height = std::max(8, ro.height / 8);
  probe.fx = probe.fy = ro.fx * probe.width / ro.width;
  probe.samples = 1;
  probe.gain = kProbeGain;
  r.set_image_options(probe);
  const RenderedFrame f = r.render(T, 0, 0);
  double sum = 0;
  std::size_t n = 0;
  for (int v = 0; v < f.rgb.rows; ++v)
    for (int u = 0; u < f.rgb.cols; ++u) {
      if (f.classes.at<std::uint8_t>(v, u) == kClassNone) continue;
      const cv::Vec3b c = f.rgb.at<cv::Vec3b>(v, u);
      for (int k = 0; k < 3; ++k) sum += std::pow(c[k] / 255.0, 2.2);
      n += 3;
    }
  const double mean = n ? sum / static_cast<double>(n) / kProbeGain : kExposureTarget;
  return std::clamp(kExposureTarget / std::max(mean, 1e-4), 0.25, 4.0);
}

}  // namespace

void SegmentationSampleOptions::check() const {
  if (width < 8 || height < 8 || width > 16384 || height > 16384) throw Error("width/height must be in [8, 16384]");
  if (samples < 1 || samples > 8) throw Error("samples must be in [1, 8]");
  if (views_per_scene < 1) throw Error("views_per_scene must be >= 1");
  if (seed < 0) throw Error("seed must be >= 0");
  // Camera draws are cheap but a scene that takes more than 100000 draws never will give one.
  if (max_attempts < 1 || max_attempts > 100000) throw Error("max_attempts must be in [1, 100000]");
  scene.check();
}

SegmentTrainingSampler::SegmentTrainingSampler(const SegmentationSampleOptions& opt) : opt_(opt) { opt_.check(); }
SegmentTrainingSampler::~SegmentTrainingSampler() = default;

Scene SegmentTrainingSampler::scene_of(int id) const {
  return random_scene(opt_.scene, scene_seed(opt_.seed, id / opt_.views_per_scene));
}

const CompiledScene& SegmentTrainingSampler::compiled_scene() const {
  if (!renderer_) throw Error("compiled_scene: no sample rendered yet");
  return renderer_->scene();
}

SegmentTrainingSample SegmentTrainingSampler::sample(int id) {
  if (id < 0) throw Error("sample id must be >= 0");
  const int si = id / opt_.views_per_scene;
  RenderOptions ro;
  ro.width = opt_.width;
  ro.height = opt_.height;
  ro.samples = opt_.samples;
  ro.exposure_variation = 0;  // one image per pose: the gain below varies instead
  ro.seed = static_cast<int>(scene_seed(opt_.seed, si) & 0x7fffffff);
  if (si != scene_index_) {
    scene_ = scene_of(id);
    renderer_ = std::make_unique<Renderer>(compile_scene(scene_), ro);
    scene_index_ = si;
  }
  SceneRng r(view_seed(opt_.seed, id));
  const double top = scene_.ceiling.enabled ? scene_.ceiling.height - 0.15 : 2.0;
  SegmentTrainingSample out;
  out.id = id;
  out.kind = scene_.name;
  for (int attempt = 1; attempt <= opt_.max_attempts; ++attempt) {
    const Vector2d p = random_free_point(scene_, r);
    // Mostly hand or head height; sometimes near the floor or high up.
    const double h = std::min(top, r.chance(0.75) ? r.uniform(0.8, 1.6) : r.uniform(0.2, 2.0));
    const double u = r.uniform();
    const double pitch = u < 0.2 ? r.uniform(-65, -35) : u < 0.9 ? r.uniform(-35, 10) : r.uniform(10, 30);
    const double roll = r.uniform(-12, 12), yaw = r.uniform(0, 360), fov = r.uniform(45, 80);
    ro.fx = ro.fy = (opt_.width / 2.0) / std::tan(fov * M_PI / 360);
    ro.noise_sigma = r.uniform(0, 6);
    ro.vignetting = r.uniform(0, 0.4);
    ro.gain = r.log_uniform(0.45, 1.7);
    ro.motion_blur = r.chance(0.2) ? r.uniform(0.3, 1.0) : 0.0;
    // The motion blur's previous pose: a small random turn and shift.
    const Vector3d axis = Vector3d(r.uniform(-1, 1), r.uniform(-1, 1), r.uniform(-1, 1)).normalized();
    const double angle = r.uniform(0.3, 2.5) * M_PI / 180;
    const Vector3d shift(r.uniform(-0.03, 0.03), r.uniform(-0.03, 0.03), r.uniform(-0.03, 0.03));
    const SE3 T = camera_pose(Vector3d(p.x(), p.y(), h), yaw * M_PI / 180, -pitch * M_PI / 180, roll * M_PI / 180);
    renderer_->set_image_options(ro);
    const RenderedFrame g = renderer_->render_geometry(T);
    const std::array<double, 5> frac = class_fractions(g.classes);
    if (*std::max_element(frac.begin(), frac.end()) > kMaxClassShare || close_share(g.classes, g.depth) > 0.1) continue;
    const SE3 T_prev(Eigen::Matrix3d(T.rotation() * Eigen::AngleAxisd(angle, axis).toRotationMatrix()),
                     Vector3d(T.translation() + shift));
    ro.gain *= auto_exposure(*renderer_, ro, T);
    renderer_->set_image_options(ro);
    RenderedFrame f = renderer_->render(T, 0, id, ro.motion_blur > 0 ? &T_prev : nullptr);
    out.rgb = f.rgb;
    out.classes = f.classes;
    out.depth = f.depth;
    out.plane_ids = f.plane_ids;
    out.T_world_cam = T;
    out.camera = renderer_->camera();
    out.camera_height = h;
    out.pitch_deg = pitch;
    out.roll_deg = roll;
    out.fov_deg = fov;
    out.attempts = attempt;
    out.fractions = frac;
    return out;
  }
  throw Error("synth-segment: no acceptable camera pose for sample " + std::to_string(id) + " in " +
              std::to_string(opt_.max_attempts) + " attempts (scene '" + scene_.name + "')");
}

std::array<double, 5> write_segmentation_samples(const SegmentationSampleOptions& opt, int count, const std::string& dir,
                                                 const std::function<void(int, int)>& progress) {
  opt.check();
  if (count < 1) throw Error("synth-segment: count must be >= 1");
  if (dir.empty()) throw Error("synth-segment: the output folder is empty");
  if (fs::exists(dir) && !fs::is_directory(dir)) throw Error("synth-segment: " + dir + " exists and is not a folder");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error("cannot create " + dir + ": " + ec.message());
  const fs::path d(dir);
  std::ofstream csv(d / "samples.csv");
  if (!csv) throw Error("cannot write " + (d / "samples.csv").string());
  csv << "id,kind,camera_height,pitch_deg,roll_deg,fov_deg,other,floor,wall,ceiling,ignore\n";
  SegmentTrainingSampler sampler(opt);
  std::array<double, 5> total{};
  for (int id = 0; id < count; ++id) {
    const SegmentTrainingSample s = sampler.sample(id);
    char stem[16];
    std::snprintf(stem, sizeof stem, "%06d", id);
    const cv::Mat label = s.classes == static_cast<int>(kClassFloor);  // 255 = floor: `popslam eval-segment`'s layout
    for (const auto& [prefix, img] : {std::pair<const char*, cv::Mat>{"rgb_", s.rgb}, {"classes_", s.classes}, {"label_", label}}) {
      const std::string p = (d / (std::string(prefix) + stem + ".png")).string();
      if (!cv::imwrite(p, img)) throw Error("cannot write " + p);
    }
    char line[256];
    std::snprintf(line, sizeof line, "%s,%s,%.4f,%.3f,%.3f,%.3f,%.5f,%.5f,%.5f,%.5f,%.5f\n", stem, s.kind.c_str(),
                  s.camera_height, s.pitch_deg, s.roll_deg, s.fov_deg, s.fractions[0], s.fractions[1], s.fractions[2],
                  s.fractions[3], s.fractions[4]);
    csv << line;
    for (int k = 0; k < 5; ++k) total[k] += s.fractions[k] / count;
    if (progress) progress(id + 1, count);
  }
  if (!csv.flush()) throw Error("cannot write " + (d / "samples.csv").string());
  return total;
}

}  // namespace popslam::synth
