#pragma once
// Synthetic sequences: render a scene along a generated walk, in memory or
// streamed to a TUM RGB-D folder (docs/synth.md for the folder layout).
#include <functional>
#include <string>
#include <vector>

#include "popslam/synth/renderer.h"
#include "popslam/synth/scene.h"
#include "popslam/synth/walk.h"

namespace popslam::synth {

/// Everything `popslam synth` reads from a config file (--config).
struct SynthOptions {
  TrajectoryOptions trajectory;
  RenderOptions render;
  template <class V>
  void visit(V& v) {
    v("trajectory", trajectory, "camera walk");
    v("render", render, "image formation");
  }
  void check() const {
    trajectory.check();
    render.check();
  }
};

struct SynthFrame {
  double timestamp = 0;
  SE3 T_world_cam;
  cv::Mat rgb;          // CV_8UC3, BGR
  cv::Mat depth;        // CV_32F, camera z [m], 0 = no surface
  cv::Mat ground_mask;  // CV_8U, 255 = floor
  cv::Mat plane_ids;    // CV_16U, PlaneInfo::id, 0 = none
};

struct SynthSequence {
  std::string name;
  Camera camera;
  std::vector<PlaneInfo> planes;  // planes[i].id == i + 1, world equations
  std::vector<SynthFrame> frames;
};

/// Renders every frame in memory (use small sizes / frame counts: a 640x480
/// frame takes about 3 MB).
SynthSequence render_sequence(const Scene& scene, const TrajectoryOptions& traj, const RenderOptions& render);

/// Streams frames into a TUM RGB-D folder: rgb/ depth/ masks/ planes/,
/// rgb.txt depth.txt groundtruth.txt calib.yaml planes.json.
class TumFolderWriter {
 public:
  TumFolderWriter(const std::string& dir, const std::string& name, const Camera& camera,
                  const std::vector<PlaneInfo>& planes);
  ~TumFolderWriter();
  void add(const SynthFrame& frame);
  /// Writes the index files; called by the destructor if not called before.
  void finish();

 private:
  std::string dir_, name_;
  Camera camera_;
  std::vector<PlaneInfo> planes_;
  std::vector<std::pair<double, SE3>> poses_;
  std::vector<std::string> stems_;
  bool finished_ = false;
};

void write_tum_folder(const std::string& dir, const SynthSequence& seq);

/// Renders and writes frame by frame (constant memory); progress(i, n) is
/// called after each frame. Returns the number of frames written.
int render_to_folder(const Scene& scene, const SynthOptions& opt, const std::string& dir,
                     const std::function<void(int, int)>& progress = {});

/// 16-bit TUM depth: round(z * 5000), 0 where z is 0 or beyond 65535 / 5000 m.
cv::Mat depth_to_tum16(const cv::Mat& depth_m);

/// planes.json text for a set of planes.
std::string planes_json(const std::vector<PlaneInfo>& planes);

}  // namespace popslam::synth
