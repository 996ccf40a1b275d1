#pragma once
// Training images with exact per-pixel surface classes for a floor / wall /
// ceiling segmentation network (`popslam synth-segment`, docs/synth.md):
// random scenes (random_scene.h), random camera poses on the free floor,
// random field of view and sensor effects.
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "popslam/synth/random_scene.h"
#include "popslam/synth/renderer.h"

namespace popslam::synth {

struct SegmentationSampleOptions {
  int width = 320;
  int height = 240;
  int samples = 2;            // anti-aliasing per axis
  int views_per_scene = 4;    // a new random scene every this many samples
  int seed = 1;
  int max_attempts = 200;     // camera draws per sample before giving up
  RandomSceneOptions scene;

  template <class V>
  void visit(V& v) {
    v("width", width, "image width [px]");
    v("height", height, "image height [px]");
    v("samples", samples, "anti-aliasing samples per axis (1 = off)");
    v("views_per_scene", views_per_scene, "samples rendered in one random scene before the next");
    v("seed", seed, "seed of scenes, poses and sensor effects (same seed, same files)");
    v("max_attempts", max_attempts, "camera poses drawn per sample before it is an error");
    v("scene", scene, "random scene generation");
  }
  void check() const;
};

/// One rendered training sample. classes: CV_8U SurfaceClass values (0 other,
/// 1 floor, 2 wall, 3 ceiling, 255 nothing hit).
struct SegmentTrainingSample {
  int id = 0;
  std::string kind;       // random scene kind
  cv::Mat rgb;            // CV_8UC3 BGR
  cv::Mat classes;        // CV_8U
  cv::Mat depth;          // CV_32F camera z [m]
  cv::Mat plane_ids;      // CV_16U ids of the scene's planes (compiled_scene()), 0 = none
  SE3 T_world_cam;
  Camera camera;
  double camera_height = 0, pitch_deg = 0, roll_deg = 0, fov_deg = 0;  // pitch > 0 looks up
  int attempts = 0;       // camera draws until accepted
  std::array<double, 5> fractions{};  // other, floor, wall, ceiling, ignore
};

/// Renders samples by id; each id gives the same sample whatever was
/// rendered before (the scene of the current block of views_per_scene ids
/// is kept, since building its textures and light maps is the costly part).
class SegmentTrainingSampler {
 public:
  explicit SegmentTrainingSampler(const SegmentationSampleOptions& opt);
  ~SegmentTrainingSampler();
  SegmentTrainingSample sample(int id);
  /// The random scene sample `id` is rendered in.
  Scene scene_of(int id) const;
  /// The compiled scene of the last sample (its faces and planes name the
  /// sample's plane_ids); an Error before the first sample.
  const CompiledScene& compiled_scene() const;

 private:
  SegmentationSampleOptions opt_;
  int scene_index_ = -1;
  Scene scene_;
  std::unique_ptr<Renderer> renderer_;
};

/// Writes rgb_XXXXXX.png, classes_XXXXXX.png, label_XXXXXX.png (255 = floor)
/// for ids 0..count-1 and samples.csv into dir (created; must not be a file).
/// progress(i, n) after each sample. Returns the per-class pixel fractions
/// over all samples (other, floor, wall, ceiling, ignore).
std::array<double, 5> write_segmentation_samples(const SegmentationSampleOptions& opt, int count, const std::string& dir,
                                                 const std::function<void(int, int)>& progress = {});

}  // namespace popslam::synth
