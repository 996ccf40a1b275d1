#include "popslam/pipeline/outputs.h"

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "popslam/core/error.h"
#include "popslam/core/error_stats.h"
#include "popslam/mapping/object_top.h"

namespace popslam {

TimingSummary summarize(std::vector<double> v) {
  TimingSummary s;
  s.count = static_cast<int>(v.size());
  if (v.empty()) return s;
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / static_cast<double>(v.size());
  s.max = *std::max_element(v.begin(), v.end());
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  s.median = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  return s;
}

cv::Vec3b plane_color(int id) {
  // Golden-angle hue walk: neighbouring ids get well separated colours.
  const double h = std::fmod(static_cast<double>(id) * 137.508, 360.0);
  const double s = 0.65, v = 0.9, c = v * s, x = c * (1 - std::abs(std::fmod(h / 60.0, 2.0) - 1)), m = v - c;
  double r = 0, g = 0, b = 0;
  if (h < 60) r = c, g = x;
  else if (h < 120) r = x, g = c;
  else if (h < 180) g = c, b = x;
  else if (h < 240) g = x, b = c;
  else if (h < 300) r = x, b = c;
  else r = c, b = x;
  auto u8 = [&](double t) { return static_cast<std::uint8_t>(std::lround(255.0 * (t + m))); };
  return {u8(b), u8(g), u8(r)};
}

namespace {
std::ofstream open_out(const std::string& path, std::ios::openmode mode = std::ios::out) {
  std::ofstream os(path, mode);
  if (!os) throw InputError(path, 0, "cannot write file");
  return os;
}
// Accepted loops, by appearance or by proximity.
nlohmann::json loop_records(const std::vector<SlamStats::LoopRecord>& loops) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& l : loops)
    a.push_back({{"keyframe", l.keyframe}, {"from", l.from}, {"score", l.score}, {"error_vs_gt_m", l.error_m},
                 {"error_vs_gt_deg", l.error_deg}});
  return a;
}

// SlamStats::per_keyframe, one array per field, and the stage timings that
// have one value per keyframe ("tracking" is per frame) as "ms".
nlohmann::json per_keyframe_columns(const SlamStats& s) {
  using Row = SlamStats::KeyframeRow;
  const auto column = [&](auto Row::*field) {
    nlohmann::json a = nlohmann::json::array();
    for (const Row& r : s.per_keyframe) a.push_back(r.*field);
    return a;
  };
  nlohmann::json c = {{"t", column(&Row::t)},
                      {"stem", column(&Row::stem)},
                      {"source", column(&Row::source)},
                      {"reason", column(&Row::reason)},
                      {"planes_measured", column(&Row::planes_measured)},
                      {"landmarks", column(&Row::landmarks)},
                      {"factors", column(&Row::factors)},
                      {"under_constrained", column(&Row::under_constrained)}};
  nlohmann::json ms = nlohmann::json::object();
  for (const auto& [name, v] : s.stage_ms)
    if (v.size() == s.per_keyframe.size()) ms[name] = v;
  c["ms"] = ms;
  return c;
}

}  // namespace

void write_planes_json(const std::string& path, const std::vector<Landmark>& landmarks) {
  nlohmann::json arr = nlohmann::json::array();
  for (const Landmark& L : landmarks) {
    if (L.merged_into >= 0) continue;  // its measurements are another landmark's
    const Plane p = L.plane_world.oriented_towards(L.normal_hint);
    nlohmann::json poly = nlohmann::json::array();
    for (const auto& X : L.polygon_world) poly.push_back({X.x(), X.y(), X.z()});
    const Eigen::Vector3d n = p.normal();
    arr.push_back({{"id", L.id},
                   {"label", label_name(L.label)},
                   {"n", {n.x(), n.y(), n.z()}},
                   {"d", p.offset()},
                   {"polygon", poly},
                   {"top_height", L.top_height},
                   {"top_group", L.top_group},
                   {"observations", L.observations},
                   {"first_keyframe", L.first_seen},
                   {"last_keyframe", L.last_seen}});
  }
  // Object tops: each rectangle's corners at its height (mapping/object_top.h).
  nlohmann::json tops = nlohmann::json::array();
  for (const ObjectTop& t : object_tops(landmarks)) {
    nlohmann::json corners = nlohmann::json::array();
    for (const Eigen::Vector3d& X : t.corners()) corners.push_back({X.x(), X.y(), X.z()});
    tops.push_back({{"height", t.height}, {"polygon", corners}});
  }
  nlohmann::json root = {
      {"frame", "world (z up, floor z = 0); plane n.X + d = 0"}, {"planes", arr}, {"object_tops", tops}};
  auto os = open_out(path);
  os << root.dump(1) << "\n";
}

void write_cloud_ply(const std::string& path, const std::vector<CloudPoint>& cloud) {
  auto os = open_out(path, std::ios::out | std::ios::binary);
  os << "ply\nformat binary_little_endian 1.0\n"
     << "comment popslam dense semantic model (world frame, z up)\n"
     << "element vertex " << cloud.size() << "\n"
     << "property float x\nproperty float y\nproperty float z\n"
     << "property uchar red\nproperty uchar green\nproperty uchar blue\n"
     << "property uchar label\nproperty int plane\nend_header\n";
  for (const CloudPoint& c : cloud) {
    os.write(reinterpret_cast<const char*>(c.p.data()), 3 * sizeof(float));
    const std::uint8_t rgbl[4] = {c.r, c.g, c.b, c.label};
    os.write(reinterpret_cast<const char*>(rgbl), 4);
    const std::int32_t pl = c.plane;
    os.write(reinterpret_cast<const char*>(&pl), 4);
  }
}

void write_stats_json(const std::string& path, const SlamStats& s) {
  nlohmann::json timing = nlohmann::json::object();
  for (const auto& [name, v] : s.stage_ms) {
    const TimingSummary t = summarize(v);
    timing[name] = {{"mean_ms", t.mean}, {"median_ms", t.median}, {"max_ms", t.max}, {"count", t.count}};
  }
  nlohmann::json root = {{"timing_per_keyframe", timing},
                         {"frames", s.frames},
                         {"frames_undecodable", s.frames_undecodable},
                         {"keyframes", s.keyframes},
                         {"poses", s.poses},
                         {"planes", s.planes},
                         {"factors", s.factors},
                         {"keyframes_without_ground", s.keyframes_without_ground},
                         {"keyframes_without_planes", s.keyframes_without_planes},
                         {"keyframes_popup_warnings", s.keyframes_popup_warnings},
                         {"keyframes_feature_odometry", s.keyframes_feature_odometry},
                         {"keyframes_file_odometry", s.keyframes_file_odometry},
                         {"keyframes_photometric_odometry", s.keyframes_photometric_odometry},
                         {"keyframes_direct_odometry", s.keyframes_direct_odometry},
                         {"frames_tracked", s.frames_tracked},
                         {"keyframes_direct_overruled", s.keyframes_direct_overruled},
                         {"keyframe_reasons", s.keyframe_reasons},
                         {"keyframes_map_depth_odometry", s.keyframes_map_depth_odometry},
                         {"backward_rotation_factors", s.backward_rotation_factors},
                         {"backward_rotation_vp_dropped", s.backward_rotation_vp_dropped},
                         {"odometry_skip_factors", s.odometry_skip_factors},
                         {"loop_closures", s.loop_closures},
                         {"loop_attempts", s.loop_attempts},
                         {"proximity_loops", loop_records(s.proximity_loops)},
                         {"loop_plane_merges",
                          {{"merges", s.loop_plane_merges},
                           {"measurements_dropped", s.loop_merge_measurements_dropped}}},
                         {"appearance_loops",
                          {{"queries", s.appearance.queries},
                           {"scored", s.appearance.scored},
                           {"candidates", s.appearance.candidates},
                           {"accepted", s.appearance.accepted},
                           {"rejected", s.appearance.rejected},
                           {"loops", loop_records(s.appearance.loops)}}},
                         {"odometry_rejections", s.odometry_rejections},
                         {"keyframes_under_constrained", s.keyframes_under_constrained},
                         {"top_edge_factors", s.top_edge_factors},
                         {"rejected_solves", s.rejected_solves},
                         {"degenerate_landmarks", s.degenerate_landmarks},
                         {"init", s.init},
                         {"start",
                          {{"frame", s.start.frame},
                           {"skipped", s.start.skipped},
                           {"skipped_because", s.start.skipped_because},
                           {"restarts", s.start.restarts},
                           {"samples", s.start.samples},
                           {"outliers", s.start.outliers},
                           {"correction_deg", s.start.correction_deg},
                           {"sigma_deg", s.start.sigma_deg},
                           {"confirmed", s.start.confirmed},
                           {"message", s.start.message},
                           {"gravity_error_vs_gt_deg", s.start.gravity_error_vs_gt_deg}}},
                         {"match_kernel", s.match_kernel}};
  if (!s.motion_error_vs_gt.empty()) {
    nlohmann::json me = nlohmann::json::object();
    for (const auto& [source, e] : s.motion_error_vs_gt) {
      const ErrorStats t = compute_error_stats(e.translation_m), r = compute_error_stats(e.rotation_deg);
      me[source] = {{"count", t.count},
                    {"rms_translation_m", t.rmse},
                    {"median_translation_m", t.median},
                    {"rms_rotation_deg", r.rmse}};
    }
    root["motion_error_vs_gt"] = me;
  }
  root["per_keyframe"] = per_keyframe_columns(s);
  auto os = open_out(path);
  os << root.dump(1) << "\n";
}

void write_labels_png(const std::string& path, const cv::Mat& labels) {
  if (labels.type() != CV_8U) throw Error("write_labels_png: labels must be CV_8U");
  if (!cv::imwrite(path, labels)) throw InputError(path, 0, "cannot write PNG");
}

void write_plane_ids_png(const std::string& path, const cv::Mat& plane_index) {
  if (plane_index.type() != CV_16S) throw Error("write_plane_ids_png: plane_index must be CV_16S");
  cv::Mat ids;
  plane_index.convertTo(ids, CV_16U, 1.0, 1.0);  // -1 (none) -> 0, id -> id + 1
  if (!cv::imwrite(path, ids)) throw InputError(path, 0, "cannot write PNG");
}

void OutputOptions::check() const {
  if (cloud_step < 1) throw Error("outputs options: cloud_step must be >= 1");
  // Below 1 mm the cubes are finer than any pop-up depth; 1 m would keep a point per metre.
  if (!(cloud_voxel == 0 || (cloud_voxel >= 0.001 && cloud_voxel <= 1)))
    throw Error("outputs options: cloud_voxel must be 0 or in [0.001, 1] m");
}

std::vector<PoppedPlane> renderable_planes(const std::vector<Landmark>& landmarks) {
  std::vector<PoppedPlane> out;
  for (const Landmark& L : landmarks) {
    if (!L.plane_world.coeffs().allFinite() || L.polygon_world.size() < 3) continue;
    PoppedPlane p;
    p.label = L.label;
    p.plane_world = L.plane_world;
    p.polygon_world = L.polygon_world;
    p.good = true;
    out.push_back(std::move(p));
  }
  // Object tops (mapping/object_top.h), labelled ground: the label set has
  // no horizontal surface above the floor.
  for (const ObjectTop& t : object_tops(landmarks)) {
    PoppedPlane p;
    p.label = PlaneLabel::kGround;
    p.plane_world = Plane(Eigen::Vector4d(0, 0, 1, -t.height));
    for (const Eigen::Vector3d& X : t.corners()) p.polygon_world.push_back(X);
    p.good = true;
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace popslam
