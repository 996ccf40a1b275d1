#include "popslam/synth/synth_sequence.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "popslam/core/error.h"
#include "popslam/io/calibration.h"
#include "popslam/io/trajectory.h"

namespace popslam::synth {
namespace fs = std::filesystem;

SynthSequence render_sequence(const Scene& scene, const TrajectoryOptions& traj, const RenderOptions& render) {
  const Trajectory poses = generate_trajectory(scene, traj);
  Renderer r(compile_scene(scene), render);
  SynthSequence seq;
  seq.name = scene.name;
  seq.camera = r.camera();
  seq.planes = r.scene().planes;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    RenderedFrame f = r.render(poses[i].T_world_cam, poses[i].t - traj.start_time, static_cast<int>(i),
                               i > 0 ? &poses[i - 1].T_world_cam : nullptr);
    seq.frames.push_back({poses[i].t, poses[i].T_world_cam, f.rgb, f.depth, f.ground_mask, f.plane_ids});
  }
  return seq;
}

cv::Mat depth_to_tum16(const cv::Mat& depth) {
  cv::Mat_<std::uint16_t> out(depth.rows, depth.cols, static_cast<std::uint16_t>(0));
  for (int v = 0; v < depth.rows; ++v)
    for (int u = 0; u < depth.cols; ++u) {
      const double z = depth.at<float>(v, u) * 5000.0;
      if (z > 0 && z < 65535.5) out(v, u) = static_cast<std::uint16_t>(std::lround(z));
    }
  return out;
}

std::string planes_json(const std::vector<PlaneInfo>& planes) {
  nlohmann::ordered_json j;
  j["frame"] = "world: z up, floor at z = 0, metres; plane n . X + d = 0 with unit n";
  j["planes"] = nlohmann::ordered_json::array();
  for (const auto& p : planes) {
    nlohmann::ordered_json e;
    e["id"] = p.id;
    e["label"] = label_name(p.label);
    const Eigen::Vector3d n = p.plane.normal();
    e["equation"] = {n.x(), n.y(), n.z(), p.plane.offset()};
    auto polys = nlohmann::ordered_json::array();
    for (const auto& poly : p.polygons) {
      auto a = nlohmann::ordered_json::array();
      for (const auto& v : poly) a.push_back({v.x(), v.y(), v.z()});
      polys.push_back(a);
    }
    e["polygons"] = polys;
    j["planes"].push_back(e);
  }
  return j.dump(1);
}

TumFolderWriter::TumFolderWriter(const std::string& dir, const std::string& name, const Camera& camera,
                                 const std::vector<PlaneInfo>& planes)
    : dir_(dir), name_(name), camera_(camera), planes_(planes) {
  std::error_code ec;
  for (const char* sub : {"rgb", "depth", "masks", "planes"}) {
    fs::create_directories(fs::path(dir) / sub, ec);
    if (ec) throw Error("cannot create " + (fs::path(dir) / sub).string() + ": " + ec.message());
  }
}

TumFolderWriter::~TumFolderWriter() {
  try {
    finish();
  } catch (...) {
  }
}

void TumFolderWriter::add(const SynthFrame& f) {
  char stem[64];
  std::snprintf(stem, sizeof stem, "%.6f", f.timestamp);
  const fs::path d(dir_);
  auto write = [&](const char* sub, const cv::Mat& img) {
    const std::string p = (d / sub / (std::string(stem) + ".png")).string();
    if (!cv::imwrite(p, img)) throw Error("cannot write " + p);
  };
  write("rgb", f.rgb);
  write("depth", depth_to_tum16(f.depth));
  write("masks", f.ground_mask);
  write("planes", f.plane_ids);
  stems_.push_back(stem);
  poses_.emplace_back(f.timestamp, f.T_world_cam);
}

void TumFolderWriter::finish() {
  if (finished_) return;
  finished_ = true;
  const fs::path d(dir_);
  auto open = [&](const char* file) {
    std::ofstream o(d / file);
    if (!o) throw Error("cannot write " + (d / file).string());
    return o;
  };
  {
    std::ofstream rgb = open("rgb.txt"), depth = open("depth.txt");
    rgb << "# color images\n# synthetic sequence '" << name_ << "' (popslam synth)\n# timestamp filename\n";
    depth << "# depth maps (16-bit PNG, metres * 5000)\n# synthetic sequence '" << name_
          << "' (popslam synth)\n# timestamp filename\n";
    for (const auto& s : stems_) {
      rgb << s << " rgb/" << s << ".png\n";
      depth << s << " depth/" << s << ".png\n";
    }
  }
  // Project writers: the TUM reader (io/sequence.h) and load_camera read these.
  Trajectory gt;
  for (const auto& [t, T] : poses_) gt.push_back({t, T});
  write_trajectory((d / "groundtruth.txt").string(), gt, TrajectoryFormat::kTum);
  write_camera_yaml((d / "calib.yaml").string(), camera_);
  open("planes.json") << planes_json(planes_) << "\n";
}

void write_tum_folder(const std::string& dir, const SynthSequence& seq) {
  TumFolderWriter w(dir, seq.name, seq.camera, seq.planes);
  for (const auto& f : seq.frames) w.add(f);
  w.finish();
}

int render_to_folder(const Scene& scene, const SynthOptions& opt, const std::string& dir,
                     const std::function<void(int, int)>& progress) {
  opt.check();
  const Trajectory poses = generate_trajectory(scene, opt.trajectory);
  Renderer r(compile_scene(scene), opt.render);
  TumFolderWriter w(dir, scene.name, r.camera(), r.scene().planes);
  const int n = static_cast<int>(poses.size());
  for (int i = 0; i < n; ++i) {
    RenderedFrame f = r.render(poses[i].T_world_cam, poses[i].t - opt.trajectory.start_time, i,
                               i > 0 ? &poses[i - 1].T_world_cam : nullptr);
    w.add({poses[i].t, poses[i].T_world_cam, f.rgb, f.depth, f.ground_mask, f.plane_ids});
    if (progress) progress(i + 1, n);
  }
  w.finish();
  return n;
}

}  // namespace popslam::synth
