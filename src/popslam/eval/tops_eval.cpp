#include "popslam/eval/tops_eval.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "popslam/core/error.h"
#include "popslam/core/order_statistics.h"
#include "popslam/popup/popup.h"
#include "popslam/popup/popup_io.h"
#include "popslam/popup/vanishing_points.h"

namespace popslam {

namespace {

using synth::CompiledScene;
using synth::Face;

double point_segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double L2 = ab.squaredNorm();
  const double t = L2 > 0 ? std::clamp((p - a).dot(ab) / L2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

double polygon_distance(const Eigen::Vector3d& p, const std::vector<Eigen::Vector3d>& poly) {
  double best = 1e300;
  for (std::size_t i = 0; i < poly.size(); ++i)
    best = std::min(best, point_segment_distance(p, poly[i], poly[(i + 1) % poly.size()]));
  return best;
}

// The plane id most pixels of popped plane k show (0 = none).
int majority_plane_id(const cv::Mat& plane_index, const cv::Mat& plane_ids, int k) {
  std::map<int, int> votes;
  for (int v = 0; v < plane_index.rows; ++v)
    for (int u = 0; u < plane_index.cols; ++u)
      if (plane_index.at<std::int16_t>(v, u) == k)
        if (const int id = plane_ids.at<std::uint16_t>(v, u)) ++votes[id];
  int best = 0, n = 0;
  for (const auto& [id, c] : votes)
    if (c > n) best = id, n = c;
  return best;
}

// Share of the face's top edge, 2 cm below it on the face, that the image
// shows (its plane id at the projected pixel) among the points above the
// wall's columns [u0, u1]; -1 when none projects there.
double top_visible_share(const Face& face, const Camera& cam, const SE3& T_world_cam, const cv::Mat& plane_ids,
                         double u0, double u1) {
  double zmax = -1e300;
  for (const auto& q : face.polygon) zmax = std::max(zmax, q.z());
  const SE3 T_cam_world = T_world_cam.inverse();
  int in_columns = 0, seen = 0;
  for (std::size_t i = 0; i < face.polygon.size(); ++i) {
    const Eigen::Vector3d& a = face.polygon[i];
    const Eigen::Vector3d& b = face.polygon[(i + 1) % face.polygon.size()];
    if (std::abs(a.z() - zmax) > 1e-6 || std::abs(b.z() - zmax) > 1e-6) continue;
    constexpr int kSamples = 60;
    for (int s = 0; s < kSamples; ++s) {
      const Eigen::Vector3d X = a + (b - a) * ((s + 0.5) / kSamples) - Eigen::Vector3d(0, 0, 0.02);
      const Eigen::Vector3d Xc = T_cam_world * X;
      if (!(Xc.z() > 0.05)) continue;
      const Eigen::Vector2d uv = *cam.project(Xc);
      if (uv.x() < u0 || uv.x() > u1) continue;
      ++in_columns;
      const int u = static_cast<int>(std::lround(uv.x())), v = static_cast<int>(std::lround(uv.y()));
      if (u >= 0 && v >= 0 && u < plane_ids.cols && v < plane_ids.rows &&
          plane_ids.at<std::uint16_t>(v, u) == face.plane_id)
        ++seen;
    }
  }
  return in_columns ? double(seen) / in_columns : -1.0;
}

}  // namespace

TopsEvalReport evaluate_tops(const TopsEvalOptions& opt, const std::function<void(int, int)>& progress) {
  if (opt.count < 1) throw Error("eval-tops: count must be >= 1");
  if (!(opt.match_tol > 0)) throw Error("eval-tops: match_tol must be > 0");
  opt.popup.check();
  opt.lines.check();
  opt.edges.check();
  opt.vp.check();
  synth::SegmentationSampleOptions so;
  so.width = opt.width;
  so.height = opt.height;
  so.seed = opt.seed;
  so.scene = opt.scene;
  so.check();
  synth::SegmentTrainingSampler sampler(so);
  std::unique_ptr<GroundSegmenter> segmenter;
  if (opt.ground != PopupEvalGround::kGt) {
    if (opt.ground == PopupEvalGround::kMasks) throw Error("eval-tops: ground 'masks' needs mask files; use gt");
    SegmentOptions seg = opt.segment;
    seg.backend = segment_backend_of(opt.ground);
    segmenter = make_ground_segmenter(seg);
  }
  TopsEvalReport rep;
  for (int id = 0; id < opt.count; ++id) {
    const synth::SegmentTrainingSample s = sampler.sample(id);
    const CompiledScene& scene = sampler.compiled_scene();
    const Camera& cam = s.camera;
    const SE3& T = s.T_world_cam;
    cv::Mat mask;
    if (segmenter) {
      SegmentationHints hints;
      hints.camera = cam;
      hints.T_world_cam = T;
      const SegmentationResult sr = segmenter->segment(s.rgb, hints);
      if (sr.ok) mask = sr.mask;
    } else {
      mask = s.classes == synth::kClassFloor;
    }
    const LineSegments lines = detect_lines(s.rgb, opt.lines);
    const auto vp = estimate_manhattan_rotation(cam, lines, opt.vp);
    const Eigen::Vector3d vvp = vertical_vanishing_point(cam, T);
    const EdgeSelection sel = select_ground_edges(lines, mask, opt.edges, &vvp);
    const PopupModel model = pop_up(cam, T, sel.edges, mask, opt.popup, lines, &vp, nullptr);
    ++rep.images;
    rep.labelled_sum += double(cv::countNonZero(model.labels)) / model.labels.total();
    const double full = opt.popup.full_wall_height();
    bool wrong = false;
    for (std::size_t k = 0; k < model.planes.size(); ++k) {
      const PoppedPlane& w = model.planes[k];
      if (w.label != PlaneLabel::kWall || w.edge_height > 0) continue;
      const int pid = majority_plane_id(model.plane_index, s.plane_ids, static_cast<int>(k));
      // The foot: the edge's midpoint on the floor at the true pose.
      const auto foot = back_project_to_ground(cam, T, 0.5 * (w.ground_edge.p0 + w.ground_edge.p1));
      const Face* face = nullptr;
      if (pid > 0 && foot) {
        const Eigen::Vector3d& X = *foot;
        double best = 1e300;
        for (const Face& f : scene.faces)
          if (f.plane_id == pid && std::abs(f.normal.z()) < 0.2)
            if (const double dist = polygon_distance(X, f.polygon); dist < best) best = dist, face = &f;
      }
      // A door or baseboard (wall class, object label) is part of the room
      // wall it stands proud of: the wall's top is the one to find.
      if (face && face->label == synth::FaceLabel::kObject && face->segment_class == synth::FaceLabel::kWall) {
        const Eigen::Vector3d X = face->polygon[0];
        const Face* wall = nullptr;
        double best = 0.1;  // doors and baseboards stand 1.5-3 cm proud
        for (const Face& f : scene.faces)
          if (f.label == synth::FaceLabel::kWall && std::abs(f.normal.dot(face->normal)) > 0.98)
            if (const double dist = std::abs(f.normal.dot(X) + f.offset); dist < best &&
                                                                           polygon_distance(X, f.polygon) < 0.1)
              best = dist, wall = &f;
        if (wall) face = wall;
      }
      if (!face) {
        ++rep.unmatched;
        continue;
      }
      TopsEvalWall row;
      row.image = id;
      row.object = face->segment_class == synth::FaceLabel::kObject;
      for (const auto& q : face->polygon) row.true_top = std::max(row.true_top, q.z());
      const double share = top_visible_share(*face, cam, T, s.plane_ids, w.ground_edge.u_min(), w.ground_edge.u_max());
      row.top_visible = share >= opt.top_visible_fraction;
      row.cut = w.top_height > 0 && w.top_height < full - 1e-9 ? w.top_height : 0.0;
      // A room wall cut at its own top (a wall-ceiling line) is right too.
      row.right = row.cut > 0 && std::abs(row.cut - row.true_top) <= opt.match_tol;
      ++rep.walls;
      rep.cuts += row.cut > 0;
      rep.right_cuts += row.right;
      rep.right_object_cuts += row.right && row.object;
      if (row.right && row.object) rep.height_errors.push_back(std::abs(row.cut - row.true_top));
      if (row.object) {
        ++rep.object_faces;
        rep.object_tops_visible += row.top_visible;
        wrong |= row.top_visible && !row.right;
      } else {
        ++rep.room_walls;
        rep.room_walls_cut_low += row.cut > 0 && row.cut < row.true_top - opt.match_tol;
      }
      wrong |= row.cut > 0 && !row.right;  // on a room wall: cut low (or high)
      spdlog::debug("eval-tops {}: wall {} on {} face (plane {}, top {:.3f} m, {}visible): cut {:.3f}{}", id, k,
                    row.object ? "object" : "room", face->plane_id, row.true_top, row.top_visible ? "" : "not ",
                    row.cut, row.right ? " right" : "");
      rep.rows.push_back(row);
    }
    if (wrong && !opt.overlay_dir.empty()) {
      std::filesystem::create_directories(opt.overlay_dir);
      const std::string path = (std::filesystem::path(opt.overlay_dir) / ("overlay_" + std::to_string(id) + ".png")).string();
      if (!cv::imwrite(path, draw_popup_overlay(s.rgb, model))) throw InputError(path, 0, "cannot write image");
      // The image itself, to pop it up again (`popslam popup`).
      const std::string rgb = (std::filesystem::path(opt.overlay_dir) / ("rgb_" + std::to_string(id) + ".png")).string();
      if (!cv::imwrite(rgb, s.rgb)) throw InputError(rgb, 0, "cannot write image");
    }
    if (progress) progress(id + 1, opt.count);
  }
  return rep;
}

std::string format_tops_report(const TopsEvalReport& r) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(3);
  std::vector<double> e = r.height_errors;
  double mean = 0;
  for (double x : e) mean += x;
  mean = e.empty() ? 0 : mean / e.size();
  const double med = e.empty() ? 0 : upper_median(e);
  os << "images " << r.images << ", walls matched " << r.walls << " (unmatched " << r.unmatched << ")\n"
     << "object faces " << r.object_faces << ", with the top visible " << r.object_tops_visible << "\n"
     << "walls cut " << r.cuts << ", at the face's true top " << r.right_cuts << " (objects " << r.right_object_cuts
     << "): precision " << r.precision() << ", recall " << r.recall() << "\n"
     << "height error of the right tops: median " << med << " m, mean " << mean << " m\n"
     << "room walls " << r.room_walls << ", cut below their height " << r.room_walls_cut_low << "\n"
     << "labelled share (mean) " << (r.images ? r.labelled_sum / r.images : 0.0) << "\n";
  return os.str();
}

}  // namespace popslam
