#include "popslam/eval/segmentation_eval.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "popslam/core/timing.h"
#include "popslam/eval/gt_planes.h"
#include "popslam/io/calibration.h"
#include "popslam/io/floor_alignment.h"
#include "popslam/io/image_io.h"
#include "popslam/io/sequence.h"
#include "popslam/segment/segment_classes.h"

namespace popslam {

namespace fs = std::filesystem;

double mask_iou(const cv::Mat& pred, const cv::Mat& gt, const cv::Mat& valid, double* precision, double* recall) {
  CV_Assert(pred.size() == gt.size() && pred.type() == CV_8UC1 && gt.type() == CV_8UC1);
  cv::Mat p = pred > 127, g = gt > 127;
  if (!valid.empty()) {
    const cv::Mat v = valid > 127;
    p &= v;
    g &= v;
  }
  const double inter = cv::countNonZero(p & g), np = cv::countNonZero(p), ng = cv::countNonZero(g);
  const double uni = np + ng - inter;
  if (precision) *precision = np > 0 ? inter / np : 1.0;
  if (recall) *recall = ng > 0 ? inter / ng : 1.0;
  return uni > 0 ? inter / uni : 1.0;
}

SegmentationScore summarize_segmentation(const std::vector<FrameSegmentationScore>& frames,
                                         const std::string& set_name, const std::function<bool(size_t)>& keep) {
  SegmentationScore s;
  s.set = set_name;
  for (size_t i = 0; i < frames.size(); ++i)
    if (!keep || keep(i)) s.frames.push_back(frames[i]);
  if (s.frames.empty()) return s;
  std::vector<double> ious;
  for (const auto& f : s.frames) {
    ious.push_back(f.iou);
    s.mean_iou += f.iou;
    s.mean_precision += f.precision;
    s.mean_recall += f.recall;
    s.n_failed += !f.ok;
    if (f.wall_iou) s.mean_wall_iou += *f.wall_iou, ++s.wall_frames;
    if (f.ceiling_iou) s.mean_ceiling_iou += *f.ceiling_iou, ++s.ceiling_frames;
  }
  if (s.wall_frames > 0) s.mean_wall_iou /= s.wall_frames;
  if (s.ceiling_frames > 0) s.mean_ceiling_iou /= s.ceiling_frames;
  const double n = static_cast<double>(s.frames.size());
  s.mean_iou /= n;
  s.mean_precision /= n;
  s.mean_recall /= n;
  std::sort(ious.begin(), ious.end());
  s.min_iou = ious.front();
  s.median_iou = ious[ious.size() / 2];
  return s;
}

void score_classes(const SegmentationResult& r, const SegmentationSample& s, FrameSegmentationScore& f) {
  if (r.labels.empty() || r.labels.size() != s.gt.size()) return;
  const cv::Mat& valid = s.class_valid.empty() ? s.valid : s.class_valid;
  const auto score = [&](const cv::Mat& gt, const cv::Mat& pred) -> std::optional<double> {
    if (gt.empty() || cv::countNonZero(valid.empty() ? gt : (gt & valid)) == 0) return std::nullopt;
    return mask_iou(pred, gt, valid);
  };
  f.wall_iou = score(s.gt_wall, r.labels == kClassWall);
  f.ceiling_iou = score(s.gt_ceiling, r.ceiling_mask.empty() ? cv::Mat(r.labels == kClassCeiling) : r.ceiling_mask);
}

namespace {

using ResultSegmentation = std::function<SegmentationResult(const SegmentationSample&)>;

SegmentationScore evaluate_results(const ResultSegmentation& seg, const std::vector<SegmentationSample>& samples,
                                   const std::string& set_name, const SegmentationFrameCallback& on_frame) {
  SegmentationScore s;
  s.set = set_name;
  double total_ms = 0;
  for (const auto& smp : samples) {
    FrameSegmentationScore f;
    f.name = smp.name;
    const auto t0 = std::chrono::steady_clock::now();
    const SegmentationResult r = seg(smp);
    total_ms += ms_since(t0);
    const cv::Mat& mask = r.mask;
    f.ok = r.ok && !mask.empty() && mask.size() == smp.gt.size() && mask.type() == CV_8UC1;
    if (f.ok) f.iou = mask_iou(mask, smp.gt, smp.valid, &f.precision, &f.recall);
    if (f.ok) score_classes(r, smp, f);
    if (on_frame) on_frame(smp, f.ok ? mask : cv::Mat(), f);
    s.frames.push_back(f);
  }
  s = summarize_segmentation(s.frames, set_name);
  if (!s.frames.empty()) s.mean_ms = total_ms / static_cast<double>(s.frames.size());
  return s;
}

}  // namespace

SegmentationScore evaluate_segmentation(const SampleSegmentation& seg, const std::vector<SegmentationSample>& samples,
                                        const std::string& set_name, const SegmentationFrameCallback& on_frame) {
  return evaluate_results(
      [&seg](const SegmentationSample& smp) {
        SegmentationResult r;
        r.mask = seg(smp);
        r.ok = !r.mask.empty();
        return r;
      },
      samples, set_name, on_frame);
}

SegmentationScore evaluate_segmentation(GroundSegmenter& seg, const std::vector<SegmentationSample>& samples,
                                        const std::string& set_name, const SegmentationFrameCallback& on_frame) {
  return evaluate_results([&seg](const SegmentationSample& smp) { return seg.segment(smp.bgr, smp.hints); }, samples,
                          set_name, on_frame);
}

std::vector<SegmentationSample> load_labelled_samples(const std::string& dir) {
  if (!fs::is_directory(dir)) throw InputError(dir, 0, "sample folder not found");
  std::vector<fs::path> rgbs;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string stem = e.path().stem().string();
    if (e.is_regular_file() && stem.rfind("rgb_", 0) == 0) rgbs.push_back(e.path());
  }
  std::sort(rgbs.begin(), rgbs.end());
  std::vector<SegmentationSample> out;
  for (const auto& p : rgbs) {
    const std::string id = p.stem().string().substr(4);
    const fs::path label = fs::path(dir) / ("label_" + id + ".png");
    if (!fs::exists(label)) continue;
    SegmentationSample s;
    s.name = p.stem().string();
    s.bgr = load_rgb(p.string());
    s.gt = load_mask(label.string());
    require(s.gt.size() == s.bgr.size(), label.string(), 0, "mask size differs from its image");
    const fs::path classes = fs::path(dir) / ("classes_" + id + ".png");
    if (fs::exists(classes)) {
      const cv::Mat c = cv::imread(classes.string(), cv::IMREAD_UNCHANGED);
      require(!c.empty() && c.type() == CV_8UC1, classes.string(), 0, "not an 8-bit single-channel class image");
      require(c.size() == s.bgr.size(), classes.string(), 0, "class image size differs from its image");
      s.gt_wall = c == kClassWall;
      s.gt_ceiling = c == kClassCeiling;
      s.class_valid = c != 255;
    }
    s.hints.stem = s.name;
    out.push_back(std::move(s));
  }
  if (out.empty()) throw InputError(dir, 0, "no rgb_<id> / label_<id>.png pairs");
  return out;
}

namespace {

// |distance| of each pixel's GT 3D point to plane_cam [m], +inf without depth.
cv::Mat plane_distances(const cv::Mat& depth, const Camera& cam, const Plane& plane_cam) {
  cv::Mat d(depth.size(), CV_64F, cv::Scalar(std::numeric_limits<double>::infinity()));
  for (int v = 0; v < depth.rows; ++v)
    for (int u = 0; u < depth.cols; ++u) {
      const double z = depth.at<float>(v, u);
      if (!(z > 0) || !std::isfinite(z)) continue;
      d.at<double>(v, u) = std::abs(plane_cam.signed_distance(cam.back_project(Eigen::Vector2d(u, v), z)));
    }
  return d;
}

// The depth-dependent tolerance of DepthGtOptions per pixel [m].
cv::Mat plane_tolerances(const cv::Mat& depth, const DepthGtOptions& opt) {
  cv::Mat t(depth.size(), CV_64F);
  for (int v = 0; v < depth.rows; ++v)
    for (int u = 0; u < depth.cols; ++u)
      t.at<double>(v, u) = std::max(opt.floor_tol, opt.k_sigma * kinect_axial_sigma(depth.at<float>(v, u)));
  return t;
}

// Pixels whose GT 3D point lies on plane_cam within the tolerance.
cv::Mat plane_pixels(const cv::Mat& depth, const Camera& cam, const Plane& plane_cam, const DepthGtOptions& opt) {
  return plane_distances(depth, cam, plane_cam) < plane_tolerances(depth, opt);
}

}  // namespace

void add_depth_class_gt(SegmentationSample& s, const cv::Mat& depth, const Camera& cam, const SE3& T_up_cam,
                        std::optional<double> ceiling_height, const DepthGtOptions& opt) {
  // Candidate planes: the ceiling (when known) and the large vertical ones;
  // a pixel within tolerance of several (along their intersections) goes to
  // the nearest. Floor pixels stay floor.
  std::vector<cv::Mat> dist;
  std::vector<uchar> cls;
  if (ceiling_height) {
    const Plane ceiling_up(Eigen::Vector4d(0, 0, 1, -*ceiling_height));
    Plane ceiling_cam = ceiling_up.transformed_to(T_up_cam);
    if (opt.refine_per_frame) gt_floor_mask_refined(depth, cam, T_up_cam, ceiling_up, opt.floor_tol, 0.15, &ceiling_cam);
    dist.push_back(plane_distances(depth, cam, ceiling_cam));
    cls.push_back(kClassCeiling);
  }
  // Sequential RANSAC with more, smaller planes than the default: a wall can
  // come after floor, ceiling, desk and cabinet tops; the support test below
  // decides what is large.
  const RansacPlaneOptions ro{.min_inliers = 500, .max_planes = 10};
  const double n_valid = cv::countNonZero(depth > 0);
  const double max_up = std::sin(opt.wall_max_tilt_deg * M_PI / 180.0);
  for (const FittedPlane& p : fit_planes_ransac(depth, cam, ro)) {
    const double up = std::abs((T_up_cam.rotation() * p.plane.normal()).z());
    if (up > max_up || cv::countNonZero(p.mask) < opt.min_wall_fraction * n_valid) continue;
    dist.push_back(plane_distances(depth, cam, p.plane));
    cls.push_back(kClassWall);
  }
  const cv::Mat tol = plane_tolerances(depth, opt);
  s.gt_wall = cv::Mat(depth.size(), CV_8UC1, cv::Scalar(0));
  s.gt_ceiling = ceiling_height ? s.gt_wall.clone() : cv::Mat();
  for (int v = 0; v < depth.rows; ++v)
    for (int u = 0; u < depth.cols; ++u) {
      if (!s.gt.empty() && s.gt.at<uchar>(v, u)) continue;
      int best = -1;
      for (size_t k = 0; k < dist.size(); ++k) {
        const double d = dist[k].at<double>(v, u);
        if (d < tol.at<double>(v, u) && (best < 0 || d < dist[best].at<double>(v, u))) best = static_cast<int>(k);
      }
      if (best >= 0) (cls[best] == kClassCeiling ? s.gt_ceiling : s.gt_wall).at<uchar>(v, u) = 255;
    }
}

std::vector<SegmentationSample> load_depth_gt_samples(const std::string& seq_dir, const DepthGtOptions& opt) {
  Sequence seq = read_sequence(seq_dir, opt.format);
  std::string preset = opt.camera;
  if (preset.empty()) preset = fs::exists(fs::path(seq_dir) / "associations.txt") &&
                                       !fs::exists(fs::path(seq_dir) / "rgb.txt")
                                   ? "icl"
                                   : "tum-fr3";
  Camera cam = load_camera(preset);
  to_standard_convention(cam, seq);
  const FloorAlignment floor = estimate_floor(seq, cam);
  std::vector<SegmentationSample> out;
  for (const auto& fr : seq.frames) {
    if (opt.max_frames > 0 && static_cast<int>(out.size()) >= opt.max_frames) break;
    if (fr.depth_path.empty() || !fr.T_world_cam_gt) continue;
    SegmentationSample s;
    s.name = fr.stem();
    s.bgr = load_rgb(fr.rgb_path);
    const cv::Mat depth = load_depth(fr.depth_path, seq.depth_scale);
    const SE3& T = *fr.T_world_cam_gt;
    {
      // The floor plane in this camera: the fused one moved by the GT pose,
      // or (refine_per_frame) re-fitted to this frame's depth near it.
      Plane floor_cam = floor.floor_world.transformed_to(T);
      if (opt.refine_per_frame)
        gt_floor_mask_refined(depth, cam, T, floor.floor_world, opt.floor_tol, 0.15, &floor_cam);
      s.gt = plane_pixels(depth, cam, floor_cam, opt);
      if (opt.trim_feet) trim_floor_mask_at_feet(s.gt, depth, cam, floor_cam);
    }
    if (opt.class_gt) add_depth_class_gt(s, depth, cam, floor.T_floor_world * T, floor.ceiling_height, opt);
    s.valid = depth > 0;
    s.hints.camera = cam;
    s.hints.stem = s.name;
    s.hints.timestamp = fr.timestamp;
    if (opt.pose_prior) s.hints.T_world_cam = floor.T_floor_world * *fr.T_world_cam_gt;
    out.push_back(std::move(s));
  }
  if (out.empty()) throw InputError(seq_dir, 0, "no frames with depth and GT pose");
  return out;
}

std::vector<SegmentationSample> load_segmentation_dataset(const std::string& dir, const SegmentDatasetOptions& opt) {
  if (!fs::is_directory(dir)) throw InputError(dir, 0, "dataset folder not found");
  if (!(opt.level_height >= 0)) throw Error("level height must be >= 0");
  bool labelled = false;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && e.path().filename().string().rfind("label_", 0) == 0) labelled = true;
  if (!labelled) {
    DepthGtOptions dg;
    dg.camera = opt.camera;
    dg.format = opt.format;
    dg.pose_prior = opt.pose_prior;
    dg.max_frames = opt.max_frames;
    dg.class_gt = opt.class_gt;
    return load_depth_gt_samples(dir, dg);
  }
  std::vector<SegmentationSample> out = load_labelled_samples(dir);
  if (opt.max_frames > 0 && static_cast<int>(out.size()) > opt.max_frames) out.resize(opt.max_frames);
  if (opt.level_height > 0 && opt.camera.empty())
    throw Error("a level camera prior needs --camera (the horizon row comes from the intrinsics)");
  if (!opt.camera.empty()) {
    const Camera cam = load_camera(opt.camera);
    // Level camera (x right, y down, z forward) in the z-up floor world.
    Eigen::Matrix3d R;
    R << 1, 0, 0, 0, 0, 1, 0, -1, 0;
    const SE3 level(Eigen::Quaterniond(R), Eigen::Vector3d(0, 0, opt.level_height));
    for (auto& smp : out) {
      if (cam.width() != smp.bgr.cols || cam.height() != smp.bgr.rows || !cam.is_standard()) continue;
      smp.hints.camera = cam;
      if (opt.level_height > 0) smp.hints.T_world_cam = level;
    }
  }
  return out;
}

std::string segmentation_report(const SegmentationScore& s, const std::string& segmenter, bool json) {
  if (json) {
    nlohmann::json j;
    j["set"] = s.set;
    j["segmenter"] = segmenter;
    j["frames"] = s.frames.size();
    j["mean_iou"] = s.mean_iou;
    j["median_iou"] = s.median_iou;
    j["min_iou"] = s.min_iou;
    j["mean_precision"] = s.mean_precision;
    j["mean_recall"] = s.mean_recall;
    j["failed"] = s.n_failed;
    j["mean_ms"] = s.mean_ms;
    const auto value = [](const std::optional<double>& x) { return x ? nlohmann::json(*x) : nlohmann::json(); };
    j["wall_iou"] = value(s.wall_frames > 0 ? std::optional(s.mean_wall_iou) : std::nullopt);
    j["wall_frames"] = s.wall_frames;
    j["ceiling_iou"] = value(s.ceiling_frames > 0 ? std::optional(s.mean_ceiling_iou) : std::nullopt);
    j["ceiling_frames"] = s.ceiling_frames;
    nlohmann::json pf = nlohmann::json::array();
    for (const auto& f : s.frames)
      pf.push_back({{"name", f.name},
                    {"iou", f.iou},
                    {"precision", f.precision},
                    {"recall", f.recall},
                    {"ok", f.ok},
                    {"wall_iou", value(f.wall_iou)},
                    {"ceiling_iou", value(f.ceiling_iou)}});
    j["per_frame"] = pf;
    return j.dump(2) + "\n";
  }
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(4);
  os << "set " << s.set << "\nsegmenter " << segmenter << "\nframes " << s.frames.size() << "\nmean_iou "
     << s.mean_iou << "\nmedian_iou " << s.median_iou << "\nmin_iou " << s.min_iou << "\nmean_precision "
     << s.mean_precision << "\nmean_recall " << s.mean_recall << "\nfailed " << s.n_failed << "\n";
  os.precision(2);
  os << "mean_ms " << s.mean_ms << "\n";
  os.precision(4);
  const auto line = [&](const char* key, double iou, int n) {
    os << key << "_iou ";
    if (n > 0)
      os << iou;
    else
      os << "n/a";
    os << "\n" << key << "_frames " << n << "\n";
  };
  line("wall", s.mean_wall_iou, s.wall_frames);
  line("ceiling", s.mean_ceiling_iou, s.ceiling_frames);
  return os.str();
}

cv::Mat draw_segmentation_overlay(const cv::Mat& bgr, const cv::Mat& pred, const cv::Mat& gt, const cv::Mat& valid) {
  cv::Mat out;
  if (bgr.channels() == 1)
    cv::cvtColor(bgr, out, cv::COLOR_GRAY2BGR);
  else
    out = bgr.clone();
  for (int v = 0; v < out.rows; ++v)
    for (int u = 0; u < out.cols; ++u) {
      cv::Vec3b& px = out.at<cv::Vec3b>(v, u);
      const bool p = !pred.empty() && pred.at<uchar>(v, u) > 127, g = !gt.empty() && gt.at<uchar>(v, u) > 127;
      const bool ok = valid.empty() || valid.at<uchar>(v, u) > 127;
      cv::Vec3b tint(0, 0, 0);
      if (!ok) {
        px = px * 0.4;
        if (p) tint = {0, 160, 0};
      } else if (p && g) {
        tint = {0, 200, 0};
      } else if (g) {
        tint = {0, 0, 255};
      } else if (p) {
        tint = {255, 0, 0};
      }
      if (tint != cv::Vec3b(0, 0, 0)) px = px * 0.55 + tint * 0.45;
    }
  return out;
}

}  // namespace popslam
