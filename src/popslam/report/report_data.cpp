#include "popslam/report/report_data.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <map>
#include <optional>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "popslam/core/error.h"
#include "popslam/eval/ate.h"
#include "popslam/eval/map_eval.h"
#include "popslam/eval/rpe.h"
#include "popslam/geometry/plane_label.h"
#include "popslam/io/image_io.h"
#include "popslam/io/sequence.h"
#include "popslam/io/trajectory.h"
#include "popslam/report/base64.h"
#include "popslam/report/edge_overlay.h"
#include "popslam/report/ply_cloud.h"

namespace popslam {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw InputError(p.string(), 0, "cannot read file");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

json read_json(const fs::path& p) {
  try {
    return json::parse(slurp(p));
  } catch (const json::parse_error& e) {
    throw InputError(p.string(), 0, std::string("not valid JSON: ") + e.what());
  }
}

// Seconds from the first keyframe, so that every plot starts at 0.
struct Clock0 {
  double t0 = 0;
  double operator()(double t) const { return t - t0; }
};

std::string hex_rgb(const cv::Vec3b& bgr) { return fmt::format("#{:02x}{:02x}{:02x}", bgr[2], bgr[1], bgr[0]); }

// planes.json: ids, labels and polygons checked, as the viewer draws them.
void add_planes(const fs::path& path, json& data) {
  const json root = read_json(path);
  const auto bad = [&](const std::string& what) { throw InputError(path.string(), 0, what); };
  if (!root.is_object() || !root.contains("planes") || !root["planes"].is_array()) bad("no \"planes\" array");
  const auto polygon = [&](const json& poly, const std::string& where) {
    if (!poly.is_array()) bad(where + ": \"polygon\" is not an array");
    json out = json::array();
    for (const json& X : poly) {
      if (!X.is_array() || X.size() != 3 || !X[0].is_number() || !X[1].is_number() || !X[2].is_number())
        bad(where + ": a polygon corner is not 3 numbers");
      out.push_back({X[0].get<float>(), X[1].get<float>(), X[2].get<float>()});
    }
    return out;
  };
  json planes = json::array();
  for (std::size_t i = 0; i < root["planes"].size(); ++i) {
    const json& p = root["planes"][i];
    const std::string where = "planes[" + std::to_string(i) + "]";
    if (!p.is_object() || !p.contains("id") || !p["id"].is_number_integer()) bad(where + ": no integer \"id\"");
    if (!p.contains("label") || !p["label"].is_string()) bad(where + ": no \"label\" string");
    json q = {{"id", p["id"]}, {"label", p["label"]}, {"polygon", polygon(p.value("polygon", json::array()), where)}};
    for (const char* k : {"observations", "first_keyframe", "last_keyframe"})
      if (p.contains(k)) q[k] = p[k];
    planes.push_back(std::move(q));
  }
  json tops = json::array();
  if (root.contains("object_tops")) {
    if (!root["object_tops"].is_array()) bad("\"object_tops\" is not an array");
    for (std::size_t i = 0; i < root["object_tops"].size(); ++i) {
      const json& t = root["object_tops"][i];
      if (!t.is_object()) bad("object_tops[" + std::to_string(i) + "] is not an object");
      tops.push_back({{"height", t.value("height", 0.0)},
                      {"polygon", polygon(t.value("polygon", json::array()), "object_tops[" + std::to_string(i) + "]")}});
    }
  }
  data["planes"] = std::move(planes);
  data["object_tops"] = std::move(tops);
}

json positions(const Trajectory& traj, const PointAlignment* to_est = nullptr) {
  std::vector<float> p;
  for (const StampedPose& s : traj) {
    Eigen::Vector3d X = s.T_world_cam.translation();
    // GT into the run's world: the inverse of p_gt = s R p_est + t.
    if (to_est) X = to_est->R.transpose() * (X - to_est->t) / to_est->s;
    for (int i = 0; i < 3; ++i) p.push_back(static_cast<float>(X[i]));
  }
  return p;
}

json keyframes_json(const Trajectory& kf, const Clock0& clock, const std::vector<std::string>& stems) {
  std::vector<double> t;
  std::vector<float> q;
  for (const StampedPose& s : kf) {
    t.push_back(clock(s.t));
    const Eigen::Quaterniond r = s.T_world_cam.quaternion();
    for (const double c : {r.x(), r.y(), r.z(), r.w()}) q.push_back(static_cast<float>(c));
  }
  std::vector<std::string> st = stems;
  st.resize(kf.size());
  return {{"t", t}, {"p", positions(kf)}, {"q", q}, {"stem", st}};
}

// stats.json "per_keyframe" (pipeline/outputs.h) for the plots: the stage
// timings kept are those with one value per keyframe, in pipeline order;
// the motion sources become category codes.
json per_keyframe_json(const json& pk, std::size_t n, const Clock0& clock, const Trajectory& kf, std::vector<std::string>& notes) {
  const auto column = [&](const char* k) { return pk.contains(k) && pk[k].is_array() && pk[k].size() == n; };
  for (const char* k : {"source", "landmarks", "factors", "planes_measured"})
    if (!column(k)) {
      notes.push_back(fmt::format("stats.json: per_keyframe.{} is missing or does not have the {} keyframes: no timing, "
                                  "graph or tracking plots", k, n));
      return nullptr;
    }
  std::vector<double> t;
  for (const StampedPose& s : kf) t.push_back(clock(s.t));
  json out = {{"t", t}, {"planes", pk["landmarks"]}, {"factors", pk["factors"]}, {"planes_measured", pk["planes_measured"]}};
  json ms = json::object();
  std::vector<std::string> names;
  const json empty = json::object();
  const json& src = pk.contains("ms") && pk["ms"].is_object() ? pk["ms"] : empty;
  for (const char* s : {"odometry", "segmentation", "lines_edges", "popup", "association", "optimisation", "keyframe_depth"})
    if (src.contains(s) && src[s].is_array() && src[s].size() == n) {
      names.emplace_back(s);
      ms[s] = src[s];
    }
  out["stage_names"] = names;
  out["stage_ms"] = ms;
  std::vector<std::string> cats = {"motion_model", "features", "photometric", "file", "direct"};
  std::vector<int> codes;
  for (const json& s : pk["source"]) {
    const std::string name = s.is_string() ? s.get<std::string>() : "?";
    auto it = std::find(cats.begin(), cats.end(), name);
    if (it == cats.end()) it = cats.insert(cats.end(), name);
    codes.push_back(static_cast<int>(it - cats.begin()));
  }
  out["source"] = codes;
  out["source_names"] = cats;
  return out;
}

// Keyframe stems: stats.json's per_keyframe.stem, else the names in labels/
// when there is one per keyframe (sorted: the run's stems sort in time
// order for the datasets it reads by name).
std::vector<std::string> keyframe_stems(const fs::path& run, const json& stats, std::size_t n) {
  std::vector<std::string> stems;
  if (stats.is_object() && stats.contains("per_keyframe") && stats["per_keyframe"].contains("stem") &&
      stats["per_keyframe"]["stem"].is_array() && stats["per_keyframe"]["stem"].size() == n) {
    for (const json& s : stats["per_keyframe"]["stem"]) stems.push_back(s.is_string() ? s.get<std::string>() : "");
    return stems;
  }
  std::error_code ec;
  if (!fs::is_directory(run / "labels", ec)) return {};
  for (const fs::directory_entry& e : fs::directory_iterator(run / "labels"))
    if (e.path().extension() == ".png") stems.push_back(e.path().stem().string());
  // By value when every name is a number (synthetic "10.000000" after
  // "9.833333", TUM stamps), else by text.
  const auto number = [](const std::string& s) {
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    return !s.empty() && end == s.c_str() + s.size() ? std::optional<double>(v) : std::nullopt;
  };
  if (std::all_of(stems.begin(), stems.end(), [&](const std::string& s) { return number(s).has_value(); }))
    std::sort(stems.begin(), stems.end(), [&](const std::string& a, const std::string& b) { return *number(a) < *number(b); });
  else
    std::sort(stems.begin(), stems.end());
  if (stems.size() != n) return {};
  return stems;
}

AlignMode alignment_mode(const std::string& align, const json& stats) {
  if (align != "auto") return parse_enum<AlignMode>(align, "--align");
  // A run started from the GT shares its frame: any alignment would hide drift.
  return stats.is_object() && stats.value("init", std::string()) == "gt" ? AlignMode::kNone : AlignMode::kSim3;
}

json error_stats_json(const ErrorStats& s) {
  return {{"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median}, {"std", s.std}, {"min", s.min}, {"max", s.max}};
}

void add_evaluation(const Trajectory& gt, const std::string& gt_source, const Trajectory& kf, AlignMode align,
                    const Clock0& clock, json& data, std::vector<std::string>& notes) {
  json ev = {{"gt_source", gt_source}};
  try {
    AteOptions ao;
    ao.align = align;
    const AteResult a = compute_ate(gt, kf, ao);
    json st = error_stats_json(a.stats);
    st["pairs"] = a.pairs;
    st["scale"] = a.scale;
    st["gt_length"] = a.gt_length;
    ev["ate"] = {{"align", enum_name(align)}, {"stats", st}};
    // Over time, in the estimate's order.
    std::vector<std::pair<double, double>> te;
    for (std::size_t i = 0; i < a.matches.size(); ++i) te.emplace_back(clock(kf[a.matches[i].second].t), a.errors[i]);
    std::sort(te.begin(), te.end());
    std::vector<double> t, e;
    for (const auto& [ti, ei] : te) t.push_back(ti), e.push_back(ei);
    ev["ate_series"] = {{"t", t}, {"e", e}};
    data["gt"] = {{"p", positions(gt, &a.alignment)}, {"alignment", enum_name(align) + std::string(" alignment")}};
  } catch (const Error& e) {
    notes.push_back(std::string("ground truth (") + gt_source + "): no ATE: " + e.what());
  }
  try {
    RpeOptions ro;
    ro.delta = 1;
    ro.delta_unit = DeltaUnit::kFrames;
    const RpeResult r = compute_rpe(gt, kf, ro);
    json st;
    const json trans_st = error_stats_json(r.trans), rot_st = error_stats_json(r.rot_deg);  // named: items() does not own
    for (const auto& [k, v] : trans_st.items()) st["trans_" + k + "_m"] = v;
    for (const auto& [k, v] : rot_st.items()) st["rot_" + k + "_deg"] = v;
    st["pairs"] = r.pairs.size();
    ev["rpe"] = {{"stats", st}};
    std::vector<double> t, tr, rot;
    for (const RpePair& p : r.pairs) t.push_back(clock(p.t_i)), tr.push_back(p.trans_error), rot.push_back(p.rot_error_deg);
    ev["rpe_series"] = {{"t", t}, {"trans", tr}, {"rot", rot}};
  } catch (const Error& e) {
    notes.push_back(std::string("ground truth (") + gt_source + "): no RPE: " + e.what());
  }
  data["eval"] = ev;
}

// The camera the run used: config.yaml names it (pipeline/run_sequence.cpp).
std::string run_camera(const fs::path& run) {
  std::ifstream in(run / "config.yaml");
  const std::string key = "# camera: ";
  for (std::string line; std::getline(in, line);)
    if (line.rfind(key, 0) == 0) return line.substr(key.size());
  return {};
}

// `popslam eval-depth`'s and `eval-planes`' figures (eval/map_eval.h) of
// the run's depth/ and planes where the dataset has GT depth (the
// per-keyframe depth list is left out: the plots have the keyframes). Where
// they cannot be had, map_eval_missing says why (no ground truth is not an
// error).
void add_map_evaluation(const ReportOptions& opt, const fs::path& run, json& data, std::vector<std::string>& notes) {
  const auto said = [&](const std::string& why) { data["map_eval_missing"] = why; };
  if (opt.dataset.empty()) return said("no --dataset: no depth or plane-normal figures against GT depth");
  const std::string camera = run_camera(run);
  if (camera.empty()) return said("config.yaml names no camera: no depth or plane-normal figures");
  try {
    if (fs::is_directory(run / "depth")) {
      const DepthEvalResult r = evaluate_depth_dir(opt.dataset, DatasetFormat::kAuto, camera, (run / "depth").string());
      if (r.frames == 0) return said("the dataset has no GT depth for the keyframes: no depth or plane-normal figures");
      json d = json::parse(depth_eval_report(r, true));
      d.erase("per_frame");
      data["eval"]["depth"] = d;
    }
    if (fs::exists(run / "planes.json") && fs::exists(run / "trajectory.txt")) {
      const PlaneEvalResult r = evaluate_planes_dir(opt.dataset, DatasetFormat::kAuto, camera, run.string());
      if (r.frames == 0) return said("the dataset has no GT depth for the keyframes: no plane-normal figures");
      data["eval"]["planes"] = json::parse(plane_eval_report(r, true));
    }
  } catch (const Error& e) {
    notes.push_back(std::string("depth and planes against the dataset's GT depth: not evaluated: ") + e.what());
  }
}

}  // namespace

json report_data(const ReportOptions& opt) {
  const fs::path run(opt.run_dir);
  std::error_code ec;
  if (!fs::is_directory(run, ec)) throw InputError(opt.run_dir, 0, "not a folder (give the output folder of popslam run)");
  std::vector<std::string> notes;
  const auto missing = [&](const char* file, const char* what) {
    notes.push_back(std::string("missing ") + file + ": " + what);
  };
  json data = {{"title", fs::absolute(run).lexically_normal().filename().string()},
               {"run_dir", opt.run_dir},
               {"dataset", opt.dataset},
               {"planes", json::array()},
               {"object_tops", json::array()},
               {"gt", nullptr},
               {"eval", nullptr},
               {"map_eval_missing", nullptr},
               {"cloud", nullptr},
               {"per_keyframe", nullptr},
               {"stats", nullptr},
               {"config", nullptr},
               {"thumbs", json::object()}};
  if (data["title"] == "" || data["title"] == ".") data["title"] = fs::absolute(run).parent_path().filename().string();
  json colors = json::object();
  for (const PlaneLabel l : {PlaneLabel::kNone, PlaneLabel::kGround, PlaneLabel::kWall, PlaneLabel::kCeiling})
    colors[label_name(l)] = hex_rgb(label_color(l));
  colors["object_top"] = "#9b59b6";  // the label set has no class for them: a colour of their own
  data["label_colors"] = colors;

  if (fs::exists(run / "planes.json")) add_planes(run / "planes.json", data);
  else missing("planes.json", "no plane landmarks in the map");

  json stats;
  if (fs::exists(run / "stats.json")) {
    stats = read_json(run / "stats.json");
    if (!stats.is_object()) throw InputError((run / "stats.json").string(), 0, "not a JSON object");
  } else {
    missing("stats.json", "no run figures, timings or tracking state (a run that did not finish?)");
  }

  Trajectory kf;
  if (fs::exists(run / "keyframes.txt")) kf = read_trajectory((run / "keyframes.txt").string());
  else if (fs::exists(run / "trajectory.txt")) kf = read_trajectory((run / "trajectory.txt").string());
  else missing("keyframes.txt and trajectory.txt", "no cameras or trajectory");
  const Trajectory traj = fs::exists(run / "trajectory.txt") ? read_trajectory((run / "trajectory.txt").string()) : kf;
  const Clock0 clock{kf.empty() ? 0.0 : kf.front().t};
  std::vector<std::string> stems = keyframe_stems(run, stats, kf.size());
  data["keyframes"] = keyframes_json(kf, clock, stems);
  data["trajectory"] = {{"p", positions(traj)}};

  if (!stats.is_null()) {
    if (stats.contains("per_keyframe") && stats["per_keyframe"].is_object())
      data["per_keyframe"] = per_keyframe_json(stats["per_keyframe"], kf.size(), clock, kf, notes);
    else
      notes.push_back("stats.json has no per_keyframe (a run of an older popslam): no timing, graph or tracking plots");
    stats.erase("per_keyframe");
    data["stats"] = stats;
  }
  if (fs::exists(run / "config.yaml")) data["config"] = slurp(run / "config.yaml");

  // Ground truth: --gt, else the run's own copy of it.
  const fs::path run_gt = run / "groundtruth_keyframes.txt";
  const std::string gt_path = !opt.gt.empty() ? opt.gt : fs::exists(run_gt) ? run_gt.string() : "";
  if (!gt_path.empty() && !kf.empty()) {
    const Trajectory gt = read_trajectory(gt_path);
    add_evaluation(gt, opt.gt.empty() ? "groundtruth_keyframes.txt" : gt_path, kf, alignment_mode(opt.align, stats),
                   clock, data, notes);
  }

  add_map_evaluation(opt, run, data, notes);

  if (fs::exists(run / "cloud.ply")) {
    const PlyCloud c = read_ply_cloud((run / "cloud.ply").string(), opt.max_cloud_points);
    data["cloud"] = {{"total", c.total},
                     {"count", c.xyz.size() / 3},
                     {"positions", base64_encode(c.xyz.data(), c.xyz.size() * sizeof(float))},
                     {"colors", base64_encode(c.rgb.data(), c.rgb.size())}};
  } else {
    missing("cloud.ply", "no dense cloud");
  }

  // Images: the dataset's frames by stem (--dataset), the run's labels/ and depth/.
  std::vector<std::string> rgb(stems.size());
  if (!opt.dataset.empty()) {
    const Sequence seq = read_sequence(opt.dataset);
    std::map<std::string, std::string> by_stem;
    for (const SequenceFrame& f : seq.frames)
      if (seq.video.empty()) by_stem.emplace(f.stem(), f.rgb_path);
    for (std::size_t k = 0; k < stems.size(); ++k)
      if (const auto it = by_stem.find(stems[k]); it != by_stem.end()) rgb[k] = it->second;
    if (!seq.video.empty()) notes.push_back("--dataset is a video: the report shows no input images");
  }
  if (stems.empty() && !kf.empty())
    notes.push_back("no keyframe names (stats.json per_keyframe.stem, or one labels/ image per keyframe): no keyframe images");
  const auto thumbs = keyframe_thumbnails(opt.run_dir, stems, rgb, opt.thumbnails);
  if (!stems.empty() && !fs::is_directory(run / "labels", ec)) missing("labels/", "no label overlays");
  if (!stems.empty() && !fs::is_directory(run / "depth", ec)) missing("depth/", "no depth images");
  double aspect = 4.0 / 3.0;
  for (const auto& [k, t] : thumbs) {
    data["thumbs"][std::to_string(k)] = {{"rgb", t.rgb}, {"labels", t.labels}, {"depth", t.depth}};
  }
  data["edges"] = edge_overlays(opt.run_dir, stems, thumbnail_keyframes(static_cast<int>(stems.size()), opt.thumbnails.max_keyframes), notes);
  // The frustums' shape: the first image the report can size.
  for (std::size_t k = 0; k < stems.size() && k < 1; ++k) {
    const std::string probe = !rgb[k].empty() ? rgb[k] : (run / "labels" / (stems[k] + ".png")).string();
    if (const auto sz = image_file_size(probe)) aspect = static_cast<double>(sz->width) / sz->height;
  }
  data["image_aspect"] = aspect;
  data["notes"] = notes;
  return data;
}

}  // namespace popslam
