#include "popslam/eval/popup_eval.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <optional>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "popslam/core/error.h"
#include "popslam/core/progress.h"
#include "popslam/core/timing.h"
#include "popslam/eval/gt_planes.h"
#include "popslam/io/calibration.h"
#include "popslam/io/image_io.h"
#include "popslam/io/sequence.h"
#include "popslam/popup/popup.h"
#include "popslam/popup/popup_io.h"
#include "popslam/popup/synthetic_manhattan.h"
#include "popslam/segment/ceiling_segmentation.h"

namespace popslam {

namespace {

double median_of(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
double mean_of(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / v.size();
}

}  // namespace

PopupEvalReport evaluate_popup_sequence(const std::string& dir, const std::string& camera,
                                        const PopupEvalOptions& opt) {
  opt.popup.check();
  opt.lines.check();
  opt.edges.check();
  opt.vp.check();
  Camera cam = load_camera(camera);
  Sequence seq = read_sequence(dir);
  to_standard_convention(cam, seq);
  if (!cam.is_standard()) throw InputError(camera, 0, "pop-up evaluation needs an undistorted camera");
  std::unique_ptr<GroundSegmenter> segmenter, ceiling_segmenter;
  if (opt.ground != PopupEvalGround::kGt) {
    SegmentOptions so = opt.segment;
    so.backend = segment_backend_of(opt.ground);
    segmenter = make_ground_segmenter(so);
  }
  if (opt.ceiling == PopupEvalCeiling::kClassical) {
    SegmentOptions so = opt.segment;
    so.backend = SegmentBackend::kClassical;
    ceiling_segmenter = make_ground_segmenter(so);
  }

  const FloorAlignment floor = estimate_floor(seq, cam, opt.floor);
  PopupEvalReport rep;
  rep.dataset = dir;
  rep.ground = opt.ground;
  rep.ceiling = opt.ceiling;
  if (opt.ceiling == PopupEvalCeiling::kSegmenter && !segmenter)
    throw Error("popup-eval: --ceiling segmenter needs a segmenter (--seg learned or onnx), not --seg gt");
  if (opt.ceiling != PopupEvalCeiling::kNone && !floor.ceiling_height &&
      (opt.ceiling == PopupEvalCeiling::kGt || opt.ceiling_height == PopupEvalCeilingHeight::kGt))
    throw Error("popup-eval: " + dir + ": the GT depth shows no ceiling (needed by ceiling gt)");
  if (floor.ceiling_height) rep.notes.push_back("ceiling: " + std::to_string(*floor.ceiling_height) + " m above the floor (GT)");
  std::vector<double> ceiling_h_err, ceiling_iou;
  {
    std::ostringstream s;
    s << "floor: support " << floor.support << " pts, rms " << floor.rms << " m, normal vs axis "
      << floor.axis_angle_deg << " deg";
    rep.notes.push_back(s.str());
  }
  std::vector<double> normal_err, gnd_err, wall_err, vp_err, ms;
  std::vector<Eigen::Matrix3d> vp_R_mc, vp_R_wc;
  std::size_t n = seq.frames.size();
  if (opt.max_frames > 0) n = std::min<std::size_t>(n, opt.max_frames);
  Progress progress("popup-eval", n);
  for (std::size_t i = 0; i < n; ++i, progress.step()) {
    const SequenceFrame& f = seq.frames[i];
    if (!f.T_world_cam_gt || f.depth_path.empty()) continue;
    const cv::Mat rgb = load_rgb(f.rgb_path);
    const cv::Mat gt = load_depth(f.depth_path, seq.depth_scale);
    const SE3 T = floor.T_floor_world * *f.T_world_cam_gt;
    cv::Mat mask;
    if (!segmenter) {
      mask = gt_floor_mask(gt, cam, *f.T_world_cam_gt, floor.floor_world);
      if (opt.trim_gt_feet)
        trim_floor_mask_at_feet(mask, gt, cam, floor.floor_world.transformed_to(*f.T_world_cam_gt));
      // Sensors miss depth in the bottom rows: a column's missing-depth run
      // that ends (going up) at a floor pixel is floor too.
      for (int u = 0; u < mask.cols; ++u) {
        int v = mask.rows - 1;
        while (v >= 0 && !(gt.at<float>(v, u) > 0)) --v;
        if (v >= 0 && mask.at<std::uint8_t>(v, u))
          for (int w = v + 1; w < mask.rows; ++w) mask.at<std::uint8_t>(w, u) = 255;
      }
    }
    const auto t0 = std::chrono::steady_clock::now();
    cv::Mat segmenter_ceiling;
    if (segmenter) {
      SegmentationHints hints;
      hints.camera = cam;
      hints.T_world_cam = T;
      hints.stem = f.stem();
      hints.timestamp = f.timestamp;
      SegmentationResult sr = segmenter->segment(rgb, hints);
      if (sr.ok) {
        mask = sr.mask;
        segmenter_ceiling = sr.ceiling_mask;
      }
    }
    const LineSegments lines = detect_lines(rgb, opt.lines);
    const Eigen::Vector3d vvp = vertical_vanishing_point(cam, T);
    const EdgeSelection sel = select_ground_edges(lines, mask, opt.edges, &vvp);
    // The VP frame is part of the pop-up when walls are snapped to it.
    std::optional<VanishingPointResult> vp;
    if (opt.popup.snap_walls_to_manhattan) vp = estimate_manhattan_rotation(cam, lines, opt.vp);
    std::optional<CeilingEvidence> ceiling;
    cv::Mat gt_ceiling;
    if (opt.ceiling != PopupEvalCeiling::kNone) {
      ceiling.emplace();
      ceiling->image = rgb;
      if (floor.ceiling_height)
        gt_ceiling =
            gt_floor_mask(gt, cam, T, Plane(Eigen::Vector4d(0, 0, 1, -*floor.ceiling_height)), opt.ceiling_mask_tol);
      if (opt.ceiling == PopupEvalCeiling::kGt) {
        ceiling->mask = gt_ceiling;
      } else {
        if (opt.ceiling == PopupEvalCeiling::kSegmenter) {
          ceiling->mask = segmenter_ceiling;
        } else {
          SegmentationHints hints;
          hints.camera = cam;
          hints.T_world_cam = T;
          SegmentationResult sr = segment_ceiling(*ceiling_segmenter, rgb, hints);
          if (sr.ok) ceiling->mask = sr.mask;
        }
        if (!gt_ceiling.empty() && !ceiling->mask.empty()) {
          const double inter = cv::countNonZero(gt_ceiling & ceiling->mask);
          const double uni = cv::countNonZero(gt_ceiling | ceiling->mask);
          if (uni > 0) ceiling_iou.push_back(inter / uni);
        }
      }
      const EdgeSelection cs = select_ceiling_edges(lines, ceiling->mask, opt.edges, &vvp, opt.ceiling_edges);
      ceiling->edges = cs.edges;
      if (!opt.overlay_dir.empty() && opt.overlay_every > 0 && i % opt.overlay_every == 0) {
        std::filesystem::create_directories(opt.overlay_dir);
        cv::imwrite((std::filesystem::path(opt.overlay_dir) / ("ceiling_" + f.stem() + ".png")).string(),
                    draw_edge_selection(rgb, cs));
      }
      if (opt.ceiling_height == PopupEvalCeilingHeight::kGt) ceiling->height = *floor.ceiling_height;
    }
    const PopupModel model =
        pop_up(cam, T, sel.edges, mask, opt.popup, lines, vp ? &*vp : nullptr, ceiling ? &*ceiling : nullptr);
    ms.push_back(ms_since(t0));
    ++rep.frames;
    for (const std::string& w : model.warnings) spdlog::debug("{} pop-up: {}", f.stem(), w);

    rep.depth.add(depth_error_stats(model.depth, model.labels, gt, {1, 2}));
    rep.ceiling_depth.add(depth_error_stats(model.depth, model.labels, gt, {3}));
    rep.all_depth.add(depth_error_stats(model.depth, model.labels, gt, {1, 2, 3}));
    for (const auto& p : model.planes) {
      rep.ceiling_walls += p.label == PlaneLabel::kWall && p.good && p.edge_height > 0;
      if (p.label == PlaneLabel::kCeiling) {
        ++rep.ceiling_frames;
        if (floor.ceiling_height) {
          ceiling_h_err.push_back(std::abs(-p.plane_world.offset() - *floor.ceiling_height));
          spdlog::debug("popup-eval {} ceiling at {:.3f} m (GT {:.3f} m)", f.stem(), -p.plane_world.offset(),
                        *floor.ceiling_height);
        }
      }
    }
    if (spdlog::should_log(spdlog::level::debug)) {
      // Per-plane depth error: which planes carry the frame's error.
      std::vector<double> sum(model.planes.size(), 0.0), signed_sum(model.planes.size(), 0.0);
      std::vector<int> cnt(model.planes.size(), 0);
      for (int v = 0; v < gt.rows; ++v)
        for (int u = 0; u < gt.cols; ++u) {
          const int k = model.plane_index.at<std::int16_t>(v, u);
          const float zg = gt.at<float>(v, u), zp = model.depth.at<float>(v, u);
          if (k < 0 || !(zg > 0) || !(zp > 0)) continue;
          sum[k] += std::abs(zp - zg);
          signed_sum[k] += zp - zg;
          ++cnt[k];
        }
      for (std::size_t k = 0; k < model.planes.size(); ++k)
        if (cnt[k] > 0)
          spdlog::debug("popup-eval {} plane {} depth: {} px, mean abs error {:.3f} m, sum {:.0f} m, mean {:+.3f} m{}",
                        f.stem(), k, cnt[k], sum[k] / cnt[k], sum[k], signed_sum[k] / cnt[k],
                        model.planes[k].edge_height > 0 ? " (from the ceiling)" : "");
    }
    int walls = 0;
    for (const auto& p : model.planes) {
      walls += p.label == PlaneLabel::kWall && p.good;
      rep.walls_snapped += p.label == PlaneLabel::kWall && p.good && !p.manhattan_dir_cam.isZero();
    }
    rep.walls_total += walls;
    if (walls == 0) ++rep.frames_without_walls;

    const PlaneLabels gl = gt_plane_labels(gt, cam, opt.gt_planes);
    std::vector<Eigen::Vector3d> pn, gn;
    for (const auto& p : model.planes) pn.push_back(p.plane_cam.normal());
    for (const auto& p : gl.planes_cam) gn.push_back(p.normal());
    // The GT plane must cover half of the popped plane (the shared rule).
    for (const auto& m : match_plane_normals(model.plane_index, pn, gl.labels, gn, opt.min_plane_overlap, 0.5,
                                             &rep.planes_unmatched)) {
      {
        const PoppedPlane& pp = model.planes[m.pred_index];
        spdlog::debug("popup-eval {} plane {} ({}): normal error {:.2f} deg, {} px, overlap {:.2f}, edge ({:.0f},{:.0f})-({:.0f},{:.0f}){}",
                      f.stem(), m.pred_index, pp.label == PlaneLabel::kGround ? "ground" : "wall", m.angle_deg,
                      m.pred_pixels, double(m.overlap) / m.pred_pixels, pp.ground_edge.p0.x(), pp.ground_edge.p0.y(),
                      pp.ground_edge.p1.x(), pp.ground_edge.p1.y(), pp.manhattan_dir_cam.isZero() ? "" : ", snapped");
      }
      normal_err.push_back(m.angle_deg);
      (model.planes[m.pred_index].label == PlaneLabel::kGround ? gnd_err : wall_err).push_back(m.angle_deg);
    }
    if (opt.use_vp) {
      if (!vp) vp = estimate_manhattan_rotation(cam, lines, opt.vp);
      if (vp->ok) {
        ++rep.vp_ok;
        vp_err.push_back(gravity_angle_error(vp->R_world_cam, T.rotation()) * 180 / M_PI);
        spdlog::debug("popup-eval {} vp: gravity error {:.2f} deg, {} inlier segments", f.stem(), vp_err.back(),
                      vp->inliers);
        vp_R_mc.push_back(vp->R_world_cam);
        vp_R_wc.push_back(T.rotation());
      }
    }
    if (!opt.overlay_dir.empty() && opt.overlay_every > 0 && i % opt.overlay_every == 0) {
      std::filesystem::create_directories(opt.overlay_dir);
      cv::imwrite((std::filesystem::path(opt.overlay_dir) / ("overlay_" + f.stem() + ".png")).string(),
                  draw_popup_overlay(rgb, model));
      if (!mask.empty())
        cv::imwrite((std::filesystem::path(opt.overlay_dir) / ("mask_" + f.stem() + ".png")).string(), mask);
    }
  }
  progress.finish();
  rep.planes_matched = static_cast<int>(normal_err.size());
  rep.normal_error_mean_deg = mean_of(normal_err);
  rep.normal_error_median_deg = median_of(normal_err);
  rep.ground_normal_error_mean_deg = mean_of(gnd_err);
  rep.wall_normal_error_mean_deg = mean_of(wall_err);
  rep.vp_gravity_median_deg = median_of(vp_err);
  rep.vp_gravity_mean_deg = mean_of(vp_err);
  std::vector<double> rot_err = manhattan_rotation_errors_fitted_yaw(vp_R_mc, vp_R_wc);
  for (double& e : rot_err) e *= 180 / M_PI;
  rep.vp_rotation_median_deg = median_of(rot_err);
  rep.vp_rotation_mean_deg = mean_of(rot_err);
  rep.popup_ms_mean = mean_of(ms);
  rep.ceiling_height_error_mean = mean_of(ceiling_h_err);
  if (!ceiling_iou.empty()) rep.ceiling_mask_iou = mean_of(ceiling_iou);
  return rep;
}

std::string PopupEvalReport::to_text() const {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(2);
  s << "dataset: " << dataset << " (ground: " << enum_name(ground) << ")\n";
  s << "frames: " << frames << " (without a good wall: " << frames_without_walls << ", good walls: " << walls_total
    << ", snapped to the VP Manhattan frame: " << walls_snapped << ")\n";
  s << "depth over ground+wall pixels: mean abs error " << 100 * depth.mean_abs_error() << " cm, within 0.1 m "
    << 100 * depth.fraction_within() << " %, compared " << depth.compared << " px\n";
  s << "coverage (labelled ground/wall pixels / image): " << 100 * depth.coverage() << " %\n";
  if (ceiling != PopupEvalCeiling::kNone) {
    s << "ceiling (" << enum_name(ceiling) << "): " << ceiling_frames << " frames popped with one, " << ceiling_walls
      << " good walls from ceiling edges, height error mean " << 100 * ceiling_height_error_mean << " cm";
    if (ceiling_mask_iou >= 0) s << ", mask IoU vs GT " << ceiling_mask_iou;
    s << "\n  ceiling pixels: mean abs error " << 100 * ceiling_depth.mean_abs_error() << " cm, within 0.1 m "
      << 100 * ceiling_depth.fraction_within() << " %, coverage " << 100 * ceiling_depth.coverage() << " %\n"
      << "  ground+wall+ceiling: mean abs error " << 100 * all_depth.mean_abs_error() << " cm, within 0.1 m "
      << 100 * all_depth.fraction_within() << " %, coverage " << 100 * all_depth.coverage() << " %\n";
  }
  s << "plane normal error vs GT RANSAC planes: mean " << normal_error_mean_deg << " deg, median "
    << normal_error_median_deg << " deg over " << planes_matched << " plane observations (" << planes_unmatched
    << " more have no GT plane covering half of their pixels; ground mean "
    << ground_normal_error_mean_deg << ", walls mean " << wall_normal_error_mean_deg << ")\n";
  s << "VP rotation (gravity direction, roll+pitch) error: median " << vp_gravity_median_deg << " deg, mean "
    << vp_gravity_mean_deg << " deg (" << vp_ok << "/" << frames << " frames solved); full rotation (the dataset's"
    << " Manhattan yaw fitted once, mod 90 deg): median " << vp_rotation_median_deg << " deg, mean "
    << vp_rotation_mean_deg << " deg\n";
  s << "pop-up time (lines + edges + pop-up + dense maps, this run): " << popup_ms_mean << " ms/frame\n";
  for (const auto& n : notes) s << "note: " << n << "\n";
  return s.str();
}

VpSyntheticReport evaluate_vp_synthetic(int n, const VanishingPointOptions& opt) {
  const Camera cam(500, 500, 319.5, 239.5, 640, 480);
  VpSyntheticReport r;
  std::vector<double> g, rot;
  for (int i = 1; i <= n; ++i) {
    SyntheticManhattanOptions so;
    so.seed = static_cast<std::uint32_t>(i);
    const auto f = make_synthetic_manhattan_frame(cam, so);
    const auto vp = estimate_manhattan_rotation(cam, f.segments, opt);
    ++r.frames;
    if (!vp.ok) continue;
    ++r.ok;
    g.push_back(gravity_angle_error(vp.R_world_cam, f.T_world_cam.rotation()) * 180 / M_PI);
    rot.push_back(manhattan_rotation_error(vp.R_world_cam, f.T_world_cam.rotation()) * 180 / M_PI);
  }
  r.gravity_median_deg = median_of(g);
  r.rotation_median_deg = median_of(rot);
  r.gravity_max_deg = g.empty() ? 0 : *std::max_element(g.begin(), g.end());
  return r;
}

std::string VpSyntheticReport::to_text() const {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(3);
  s << "synthetic VP frames: " << frames << " (" << ok << " solved), gravity error median " << gravity_median_deg
    << " deg (max " << gravity_max_deg << "), full rotation error (mod 90 deg yaw) median " << rotation_median_deg
    << " deg\n";
  return s.str();
}

}  // namespace popslam
