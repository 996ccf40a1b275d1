#include "popslam/eval/map_eval.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "popslam/core/error.h"
#include "popslam/eval/gt_planes.h"
#include "popslam/io/calibration.h"
#include "popslam/io/image_io.h"
#include "popslam/io/sequence.h"
#include "popslam/io/trajectory.h"
#include "popslam/popup/plane_render.h"

namespace popslam {

namespace fs = std::filesystem;

namespace {
void load_dataset(const std::string& dataset, DatasetFormat format, const std::string& camera, Camera& cam,
                  Sequence& seq) {
  cam = load_camera(camera);
  seq = read_sequence(dataset, format);
  to_standard_convention(cam, seq);
}
}  // namespace

DepthEvalResult evaluate_depth_dir(const std::string& dataset, DatasetFormat format, const std::string& camera,
                                   const std::string& pred_dir) {
  Camera cam;
  Sequence seq;
  load_dataset(dataset, format, camera, cam, seq);
  const fs::path labels_dir = fs::path(pred_dir).parent_path() / "labels";
  DepthEvalResult r;
  for (const SequenceFrame& f : seq.frames) {
    const fs::path pp = fs::path(pred_dir) / (f.stem() + ".png");
    if (f.depth_path.empty() || !fs::exists(pp)) continue;
    const cv::Mat pred = load_depth(pp.string(), kTumDepthScale);
    const cv::Mat gt = load_depth(f.depth_path, seq.depth_scale);
    if (pred.size() != gt.size()) throw InputError(pp.string(), 0, "predicted depth size differs from the GT depth");
    cv::Mat labels;
    const fs::path lp = labels_dir / (f.stem() + ".png");
    if (fs::exists(lp)) {
      labels = cv::imread(lp.string(), cv::IMREAD_UNCHANGED);
    } else {
      labels = cv::Mat(pred.size(), CV_8U, cv::Scalar(0));
      labels.setTo(1, pred > 0);
    }
    const DepthErrorStats fs_stats = depth_error_stats(pred, labels, gt, {1, 2, 3});
    r.stats.add(fs_stats);
    r.per_frame.push_back({f.stem(), fs_stats});
    ++r.frames;
  }
  if (r.frames == 0) throw InputError(pred_dir, 0, "no predicted depth matches a frame with GT depth");
  return r;
}

PlaneEvalResult evaluate_planes_dir(const std::string& dataset, DatasetFormat format, const std::string& camera,
                                    const std::string& run_dir) {
  Camera cam;
  Sequence seq;
  load_dataset(dataset, format, camera, cam, seq);
  const std::string pj = (fs::path(run_dir) / "planes.json").string();
  std::ifstream is(pj);
  if (!is) throw InputError(pj, 0, "cannot open planes.json");
  nlohmann::json root;
  try {
    root = nlohmann::json::parse(is);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(pj, 0, std::string("bad JSON: ") + e.what());
  }
  std::vector<PoppedPlane> planes;
  std::map<int, std::size_t> plane_of_id;  // landmark id -> index into planes
  for (const auto& p : root.at("planes")) {
    PoppedPlane pp;
    const std::string l = p.at("label");
    pp.label = parse_plane_label(l).value_or(PlaneLabel::kNone);
    const auto& n = p.at("n");
    pp.plane_world = Plane(Eigen::Vector3d(n[0], n[1], n[2]), p.at("d").get<double>());
    for (const auto& X : p.at("polygon")) pp.polygon_world.emplace_back(X[0], X[1], X[2]);
    if (pp.polygon_world.size() >= 3 || p.contains("id")) {
      if (p.contains("id")) plane_of_id[p.at("id").get<int>()] = planes.size();
      planes.push_back(pp);
    }
  }
  std::vector<PoppedPlane> with_extent;  // the hull rendering needs polygons
  std::vector<std::size_t> extent_index;
  for (std::size_t i = 0; i < planes.size(); ++i)
    if (planes[i].polygon_world.size() >= 3) {
      with_extent.push_back(planes[i]);
      extent_index.push_back(i);
    }
  const Trajectory traj = read_trajectory((fs::path(run_dir) / "trajectory.txt").string());
  std::map<long long, const SequenceFrame*> by_stamp;  // stamp in microseconds
  for (const SequenceFrame& f : seq.frames) by_stamp[std::llround(f.timestamp * 1e6)] = &f;
  PlaneEvalResult r;
  std::vector<double> angles;
  double wsum = 0, asum = 0;
  for (const StampedPose& sp : traj) {
    const auto it = by_stamp.find(std::llround(sp.t * 1e6));
    if (it == by_stamp.end() || it->second->depth_path.empty()) continue;
    const cv::Mat gt = load_depth(it->second->depth_path, seq.depth_scale);
    // The run's own per-keyframe support (OUT/planes/<stem>.png, landmark id
    // + 1) when present, else the map's extents rendered at the pose.
    cv::Mat index;
    const fs::path support = fs::path(run_dir) / "planes" / (it->second->stem() + ".png");
    if (fs::exists(support)) {
      const cv::Mat ids = cv::imread(support.string(), cv::IMREAD_UNCHANGED);
      if (ids.empty() || ids.type() != CV_16U || ids.size() != gt.size())
        throw InputError(support.string(), 0, "expected a 16-bit landmark-id image of the camera's size");
      index = cv::Mat(ids.size(), CV_16S, cv::Scalar(-1));
      for (int v = 0; v < ids.rows; ++v)
        for (int u = 0; u < ids.cols; ++u) {
          const int id = static_cast<int>(ids.at<std::uint16_t>(v, u)) - 1;
          const auto f = plane_of_id.find(id);
          if (id >= 0 && f != plane_of_id.end()) index.at<short>(v, u) = static_cast<short>(f->second);
        }
    } else {
      index = depth_from_planes(cam, sp.T_world_cam, with_extent).plane_index;
      index.forEach<short>([&](short& i, const int*) { i = i < 0 ? i : static_cast<short>(extent_index[static_cast<std::size_t>(i)]); });
    }
    std::vector<Eigen::Vector3d> pn;
    for (const PoppedPlane& p : planes) pn.push_back(p.plane_world.transformed_to(sp.T_world_cam).normal());
    const PlaneLabels gl = gt_plane_labels(gt, cam);
    std::vector<Eigen::Vector3d> gn;
    for (const Plane& p : gl.planes_cam) gn.push_back(p.normal());
    for (const PlaneNormalMatch& m : match_plane_normals(index, pn, gl.labels, gn)) {
      angles.push_back(m.angle_deg);
      asum += m.angle_deg * m.overlap;
      wsum += m.overlap;
    }
    ++r.frames;
  }
  r.matches = static_cast<int>(angles.size());
  if (wsum > 0) r.mean_angle_deg = asum / wsum;
  if (!angles.empty()) {
    std::sort(angles.begin(), angles.end());
    r.median_angle_deg = angles[angles.size() / 2];
  }
  return r;
}

std::string depth_eval_report(const DepthEvalResult& r, bool json) {
  std::ostringstream os;
  if (json) {
    nlohmann::json frames = nlohmann::json::array();
    for (const DepthEvalFrame& f : r.per_frame)
      frames.push_back({{"stem", f.stem},
                        {"mean_abs_error_m", f.stats.mean_abs_error()},
                        {"within_0.1m", f.stats.fraction_within()},
                        {"coverage", f.stats.coverage()},
                        {"compared_pixels", f.stats.compared}});
    os << nlohmann::json{{"mean_abs_error_m", r.stats.mean_abs_error()},
                         {"within_0.1m", r.stats.fraction_within()},
                         {"coverage", r.stats.coverage()},
                         {"frames", r.frames},
                         {"compared_pixels", r.stats.compared},
                         {"per_frame", frames}}
              .dump()
       << "\n";
  } else {
    os << "mean_abs_error " << r.stats.mean_abs_error() << " m\n"
       << "within_0.1m    " << 100.0 * r.stats.fraction_within() << " %\n"
       << "coverage       " << 100.0 * r.stats.coverage() << " %\n"
       << "frames         " << r.frames << "\n";
  }
  return os.str();
}

std::string plane_eval_report(const PlaneEvalResult& r, bool json) {
  std::ostringstream os;
  if (json) {
    os << nlohmann::json{{"mean_normal_error_deg", r.mean_angle_deg},
                         {"median_normal_error_deg", r.median_angle_deg},
                         {"matches", r.matches},
                         {"frames", r.frames}}
              .dump()
       << "\n";
  } else {
    os << "mean_normal_error   " << r.mean_angle_deg << " deg (overlap-weighted)\n"
       << "median_normal_error " << r.median_angle_deg << " deg\n"
       << "matches             " << r.matches << "\n"
       << "frames              " << r.frames << "\n";
  }
  return os.str();
}

}  // namespace popslam
