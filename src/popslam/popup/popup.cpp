#include "popslam/popup/popup.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "popslam/core/error.h"
#include "popslam/core/order_statistics.h"
#include "popslam/lines/edge_selection.h"
#include "popslam/popup/plane_render.h"

namespace popslam {

void PopupOptions::check() const {
  auto pos = [](double v, const char* name) {
    if (!(std::isfinite(v) && v > 0)) throw Error(std::string("popup option '") + name + "' must be positive");
  };
  auto nonneg = [](double v, const char* name) {
    if (!(std::isfinite(v) && v >= 0)) throw Error(std::string("popup option '") + name + "' must be >= 0");
  };
  pos(ceiling_height, "ceiling_height");
  pos(wall_height, "wall_height");
  pos(plane_cam_dist_thre, "plane_cam_dist_thre");
  pos(max_depth, "max_depth");
  pos(near_clip, "near_clip");
  nonneg(min_edge_length, "min_edge_length");
  nonneg(ceiling_wall_bottom, "ceiling_wall_bottom");
  pos(grow_colour_tol, "grow_colour_tol");
  pos(grow_edge_tol, "grow_edge_tol");
  if (grow_ref_px < 1) throw Error("popup option 'grow_ref_px' must be >= 1");
  pos(grow_drift_tol, "grow_drift_tol");
  if (!(grow_follow >= 0 && grow_follow <= 1)) throw Error("popup option 'grow_follow' must be in [0, 1]");
  nonneg(corner_max_gap, "corner_max_gap");
  if (!(corner_min_angle_deg > 0 && corner_min_angle_deg < 90))
    throw Error("popup option 'corner_min_angle_deg' must be in (0, 90)");
  nonneg(object_top_min_depth, "object_top_min_depth");
  pos(object_top_max_depth, "object_top_max_depth");
  if (!(object_top_parallel_deg > 0 && object_top_parallel_deg < 90))
    throw Error("popup option 'object_top_parallel_deg' must be in (0, 90)");
  if (!(object_top_min_overlap > 0 && object_top_min_overlap <= 1))
    throw Error("popup option 'object_top_min_overlap' must be in (0, 1]");
  if (!(min_wall_image_fraction >= 0 && min_wall_image_fraction < 1))
    throw Error("popup option 'min_wall_image_fraction' must be in [0, 1)");
  nonneg(sigma_px, "sigma_px");
  nonneg(sigma_roll_deg, "sigma_roll_deg");
  nonneg(sigma_pitch_deg, "sigma_pitch_deg");
  nonneg(sigma_height, "sigma_height");
  nonneg(floor_gap_px, "floor_gap_px");
  if (floor_run_px < 1) throw Error("popup option 'floor_run_px' must be >= 1");
  if (!(object_min_fraction > 0 && object_min_fraction <= 1))
    throw Error("popup option 'object_min_fraction' must be in (0, 1]");
  if (!(object_height_quantile >= 0 && object_height_quantile <= 1))
    throw Error("popup option 'object_height_quantile' must be in [0, 1]");
  nonneg(min_object_height, "min_object_height");
  if (!(top_line_min_overlap > 0 && top_line_min_overlap <= 1))
    throw Error("popup option 'top_line_min_overlap' must be in (0, 1]");
  if (!(top_line_max_slope_deg >= 0 && top_line_max_slope_deg < 90))
    throw Error("popup option 'top_line_max_slope_deg' must be in [0, 90)");
  nonneg(top_line_min_height, "top_line_min_height");
  nonneg(top_line_min_piece_px, "top_line_min_piece_px");
  nonneg(top_line_group_tol, "top_line_group_tol");
  nonneg(border_margin_px, "border_margin_px");
  nonneg(top_line_lip_band, "top_line_lip_band");
  nonneg(floor_below_px, "floor_below_px");
  nonneg(refine_edge_px, "refine_edge_px");
  nonneg(contact_drop_px, "contact_drop_px");
  if (!(contact_drop_angle_deg > 0 && contact_drop_angle_deg < 90))
    throw Error("popup option 'contact_drop_angle_deg' must be in (0, 90)");
  nonneg(trim_gap_px, "trim_gap_px");
  if (!(floor_below_fraction >= 0 && floor_below_fraction <= 1))
    throw Error("popup option 'floor_below_fraction' must be in [0, 1]");
  if (near_clip >= max_depth) throw Error("popup option 'near_clip' must be below max_depth");
  if (!(manhattan_snap_deg >= 0 && manhattan_snap_deg < 45))
    throw Error("popup option 'manhattan_snap_deg' must be in [0, 45)");
  if (!(manhattan_max_gravity_deg >= 0 && manhattan_max_gravity_deg <= 90))
    throw Error("popup option 'manhattan_max_gravity_deg' must be in [0, 90]");
}

namespace {

Eigen::Matrix3d level_rotation() {
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, 0, 1, 0, -1, 0;  // columns: cam x = x_w, cam y = -z_w, cam z = y_w
  return R;
}

// Small right perturbation of the pose in pitch, roll and height, the
// parameters the pop-up depends on (exact in pitch when roll = 0).
SE3 perturbed(const SE3& T, double d_pitch, double d_roll, double d_height) {
  const Eigen::Matrix3d R = T.rotation() * Eigen::AngleAxisd(-d_pitch, Eigen::Vector3d::UnitX()).toRotationMatrix() *
                            Eigen::AngleAxisd(d_roll, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Eigen::Vector3d t = T.translation();
  t.z() += d_height;
  return SE3(R, t);
}

// Unit (n, d) of a camera-frame plane oriented like ref.
Eigen::Vector4d unit_coeffs(const Plane& p, const Eigen::Vector4d& ref) {
  Eigen::Vector4d c;
  c << p.normal(), p.offset();
  if (c.dot(ref) < 0) c = -c;
  return c;
}

double xy_distance_to_segment(const Eigen::Vector2d& c, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double L2 = ab.squaredNorm();
  const double t = L2 > 0 ? std::clamp((c - a).dot(ab) / L2, 0.0, 1.0) : 0.0;
  return (a + t * ab - c).norm();
}

Plane ceiling_plane_world(double h) { return Plane(Eigen::Vector4d(0, 0, 1, -h)); }

// Image columns [min u, max u] of a plane's image polygon (non-empty).
std::pair<double, double> column_span(const PoppedPlane& p) {
  double lo = 1e30, hi = -1e30;
  for (const auto& q : p.polygon_image) lo = std::min(lo, q.x()), hi = std::max(hi, q.x());
  return {lo, hi};
}

// Area of a convex image polygon inside the image rectangle [px^2].
double visible_image_area(const Camera& cam, const std::vector<Eigen::Vector2d>& poly) {
  if (poly.size() < 3) return 0;
  std::vector<cv::Point2f> p, frame = {{0, 0}, {static_cast<float>(cam.width()), 0},
                                       {static_cast<float>(cam.width()), static_cast<float>(cam.height())},
                                       {0, static_cast<float>(cam.height())}};
  for (const auto& q : poly) {
    if (!q.allFinite()) return 0;
    p.emplace_back(static_cast<float>(q.x()), static_cast<float>(q.y()));
  }
  std::vector<cv::Point2f> hull, inside;
  cv::convexHull(p, hull);  // orientation as intersectConvexConvex needs it
  return hull.size() < 3 ? 0 : std::max(0.0, static_cast<double>(cv::intersectConvexConvex(hull, frame, inside)));
}

// Recorded, not logged: a single image's pop-up (popslam popup) prints
// them, the SLAM logs them at debug level and counts the keyframes (object
// top edges skipped on a quarter of TUM cabinet's keyframes: routine there,
// and interleaved with the progress they read as trouble).
void warn(PopupModel& m, const std::string& msg) { m.warnings.push_back(msg); }

bool any_corner_below_horizon(const Camera& cam, const SE3& T) {
  const double W = cam.width() - 1, H = cam.height() - 1;
  const Eigen::Vector2d corners[4] = {{0, 0}, {W, 0}, {0, H}, {W, H}};
  for (const auto& c : corners)
    if (back_project_to_ground(cam, T, c)) return true;
  return false;
}

}  // namespace

SE3 pose_from_roll_pitch_height(double roll, double pitch, double height, double yaw) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * level_rotation() *
                            Eigen::AngleAxisd(-pitch, Eigen::Vector3d::UnitX()).toRotationMatrix() *
                            Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return SE3(R, Eigen::Vector3d(0, 0, height));
}

RollPitchHeight roll_pitch_height(const SE3& T) {
  // u_c = R^T e_z = (-sin r cos p, -cos r cos p, -sin p) in this convention.
  const Eigen::Vector3d u = T.rotation().transpose() * Eigen::Vector3d::UnitZ();
  RollPitchHeight o;
  o.pitch = -std::asin(std::clamp(u.z(), -1.0, 1.0));
  o.roll = std::atan2(-u.x(), -u.y());
  o.height = T.translation().z();
  return o;
}

Plane ground_plane_cam(const SE3& T_world_cam) { return Plane(Eigen::Vector4d(0, 0, 1, 0)).transformed_to(T_world_cam); }

Eigen::Vector3d vertical_vanishing_point(const Camera& cam, const SE3& T_world_cam) {
  const Eigen::Vector3d up = T_world_cam.rotation().transpose() * Eigen::Vector3d::UnitZ();
  return Eigen::Vector3d(cam.fx() * up.x() + cam.cx() * up.z(), cam.fy() * up.y() + cam.cy() * up.z(), up.z());
}

std::optional<Eigen::Vector3d> back_project_to_ground(const Camera& cam, const SE3& T, const Eigen::Vector2d& uv) {
  const Eigen::Vector3d t = T.translation();
  if (!(t.z() > 0)) return std::nullopt;
  const Eigen::Vector3d r_w = T.rotation() * cam.ray(uv);
  if (!(r_w.z() < -1e-12)) return std::nullopt;
  const double lambda = -t.z() / r_w.z();  // eq. (3) with the floor
  if (!std::isfinite(lambda)) return std::nullopt;
  Eigen::Vector3d P = t + lambda * r_w;
  P.z() = 0;
  return P;
}

std::optional<Eigen::Vector3d> back_project_to_height(const Camera& cam, const SE3& T, const Eigen::Vector2d& uv,
                                                      double h) {
  const Eigen::Vector3d t = T.translation();
  const Eigen::Vector3d r_w = T.rotation() * cam.ray(uv);
  if (!(std::abs(r_w.z()) > 1e-12)) return std::nullopt;
  const double lambda = (h - t.z()) / r_w.z();
  if (!(lambda > 0) || !std::isfinite(lambda)) return std::nullopt;
  Eigen::Vector3d P = t + lambda * r_w;
  P.z() = h;
  return P;
}

std::optional<PoppedPlane> pop_up_wall(const Camera& cam, const SE3& T, const LineSegment& edge_in,
                                       const PopupOptions& opt, double edge_height) {
  const LineSegment edge = edge_in.left_to_right();
  if (!edge.p0.allFinite() || !edge.p1.allFinite()) return std::nullopt;
  const bool on_ceiling = edge_height > 0;
  const auto P0 = on_ceiling ? back_project_to_height(cam, T, edge.p0, edge_height) : back_project_to_ground(cam, T, edge.p0);
  const auto P1 = on_ceiling ? back_project_to_height(cam, T, edge.p1, edge_height) : back_project_to_ground(cam, T, edge.p1);
  if (!P0 || !P1) return std::nullopt;
  const Eigen::Vector3d D = *P1 - *P0;
  if (D.head<2>().norm() < 1e-9) return std::nullopt;
  // Eq. (4), world frame; for a ceiling edge left to right in the image the
  // same product points away from the camera.
  const Eigen::Vector3d n_w = Eigen::Vector3d::UnitZ().cross(D);
  PoppedPlane w;
  w.label = PlaneLabel::kWall;
  w.ground_edge = edge;
  w.edge_height = on_ceiling ? edge_height : 0.0;
  w.plane_world = Plane(n_w, -n_w.dot(*P0));
  w.plane_cam = w.plane_world.transformed_to(T);
  const double H = on_ceiling ? edge_height : opt.full_wall_height();
  const Eigen::Vector3d F0(P0->x(), P0->y(), 0), F1(P1->x(), P1->y(), 0), up(0, 0, H);
  w.polygon_world = {F0, F1, F1 + up, F0 + up};
  w.polygon_image = project_polygon(cam, T, w.polygon_world, opt.near_clip);
  w.top_height = 0;
  const Eigen::Vector3d c = T.translation();
  w.distance_to_camera = std::abs(w.plane_world.signed_distance(c));
  w.good = xy_distance_to_segment(c.head<2>(), P0->head<2>(), P1->head<2>()) < opt.plane_cam_dist_thre;
  return w;
}

bool snap_wall_to_manhattan(const Camera& cam, const SE3& T, const std::vector<Eigen::Vector3d>& dirs_cam,
                            double gate_deg, const PopupOptions& opt, PoppedPlane& w) {
  if (w.label != PlaneLabel::kWall || w.polygon_world.size() < 2) return false;
  const Eigen::Vector3d n_edge = w.plane_world.normal();
  const double cos_gate = std::cos(gate_deg * M_PI / 180.0);
  double best_cos = -1;
  Eigen::Vector3d best_n = Eigen::Vector3d::Zero(), best_dir = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& d : dirs_cam) {
    Eigen::Vector3d a = T.rotation() * d;
    a.z() = 0;  // walls are vertical: only the direction's floor component matters
    if (!(a.norm() > 1e-6) || !a.allFinite()) continue;
    a.normalize();
    double c = a.dot(n_edge);
    const double sign = c < 0 ? -1.0 : 1.0;
    c = std::abs(c);
    if (c > best_cos) best_cos = c, best_n = sign * a, best_dir = sign * d;
  }
  if (!(best_cos >= cos_gate)) return false;
  const Eigen::Vector3d P0 = w.polygon_world[0], P1 = w.polygon_world[1];
  const double d = -best_n.dot(0.5 * (P0 + P1));
  const Eigen::Vector3d Q0 = P0 - (best_n.dot(P0) + d) * best_n, Q1 = P1 - (best_n.dot(P1) + d) * best_n;
  w.plane_world = Plane(best_n, d);
  w.plane_cam = w.plane_world.transformed_to(T);
  // The bottom stays at its height (Q0, Q1 keep P0's, P1's z).
  const double H = w.top_height > 0 ? w.top_height : w.edge_height > 0 ? w.edge_height : opt.full_wall_height();
  const Eigen::Vector3d up(0, 0, H - Q0.z());
  w.polygon_world = {Q0, Q1, Q1 + up, Q0 + up};
  w.polygon_image = project_polygon(cam, T, w.polygon_world, opt.near_clip);
  const Eigen::Vector3d c = T.translation();
  w.distance_to_camera = std::abs(w.plane_world.signed_distance(c));
  w.good = xy_distance_to_segment(c.head<2>(), Q0.head<2>(), Q1.head<2>()) < opt.plane_cam_dist_thre;
  w.manhattan_dir_cam = best_dir.normalized();
  return true;
}

namespace {

// Moves a wall's polygon top to height h above the floor.
void set_polygon_top(const Camera& cam, const SE3& T, double h, const PopupOptions& opt, PoppedPlane& w) {
  const Eigen::Vector3d P0 = w.polygon_world[0], P1 = w.polygon_world[1];
  const Eigen::Vector3d up(0, 0, h - P0.z());
  w.polygon_world = {P0, P1, P1 + up, P0 + up};
  w.polygon_image = project_polygon(cam, T, w.polygon_world, opt.near_clip);
}

// Lowers a wall's top to height h: the wall is cut there (an object face).
void set_wall_top(const Camera& cam, const SE3& T, double h, const PopupOptions& opt, PoppedPlane& w) {
  set_polygon_top(cam, T, h, opt, w);
  w.top_height = h;
}

// Raises a wall's polygon bottom to height h above the floor.
void set_wall_bottom(const Camera& cam, const SE3& T, double h, const PopupOptions& opt, PoppedPlane& w) {
  for (int k = 0; k < 2; ++k) w.polygon_world[k].z() = h;
  w.polygon_image = project_polygon(cam, T, w.polygon_world, opt.near_clip);
  w.bottom_height = h;
}

// Object face test (rule: a wall hides everything above its edge up to its
// top, so floor seen above the edge inside the wall's column span means the
// plane ends below that floor). Per column of the edge: go up from the edge,
// skip floor (the edge may lie inside the mask), then the face, and find the
// first run of floor_run_px mask rows; the height on the wall plane of the
// last face row is an upper bound of the face's top. Returns the
// object_height_quantile of these bounds when enough columns have one.
std::optional<double> object_top_height(const Camera& cam, const SE3& T, const PoppedPlane& w, const cv::Mat& mask,
                                        const PopupOptions& opt) {
  const double H = opt.full_wall_height();
  const Eigen::Vector3d n = w.plane_cam.normal();
  const double d = w.plane_cam.offset();
  const Eigen::Matrix3d R = T.rotation();
  const Eigen::Vector3d t = T.translation();
  // Height above the floor of the wall point seen at (u, v); nullopt when the
  // ray misses the plane in front of the camera.
  const auto height_at = [&](double u, double v) -> std::optional<double> {
    const Eigen::Vector3d r((u - cam.cx()) / cam.fx(), (v - cam.cy()) / cam.fy(), 1.0);
    const double s = n.dot(r);
    if (std::abs(s) < 1e-12) return std::nullopt;
    const double lambda = -d / s;
    if (!(lambda > 0)) return std::nullopt;
    return (R * (lambda * r) + t).z();
  };
  const LineSegment& e = w.ground_edge;
  const int u0 = std::max(0, static_cast<int>(std::ceil(e.u_min())));
  const int u1 = std::min(cam.width() - 1, static_cast<int>(std::floor(e.u_max())));
  if (u1 < u0 || std::abs(e.p1.x() - e.p0.x()) < 1e-9) return std::nullopt;
  std::vector<double> tops;
  int columns = 0;
  for (int u = u0; u <= u1; ++u) {
    const double ve = e.row_at(u);
    int v = std::min(cam.height() - 1, static_cast<int>(std::floor(ve - opt.floor_gap_px)));
    if (v < 0) continue;
    ++columns;
    const auto on = [&](int row) { return mask.at<std::uint8_t>(row, u) != 0; };
    while (v >= 0 && on(v)) --v;  // floor just above the edge (edge inside the mask)
    int face = 0, run = 0, last_face = -1;
    for (; v >= 0; --v) {
      if (on(v)) {
        if (face >= opt.floor_run_px && ++run >= opt.floor_run_px) break;
        if (face < opt.floor_run_px) face = 0;  // a few face rows are mask noise
      } else {
        ++face;
        run = 0;
        last_face = v;
        const auto h = height_at(u, v);
        if (!h || *h > H) break;  // above the wall's full height: nothing to bound
      }
    }
    if (v < 0 || run < opt.floor_run_px || last_face < 0) continue;
    if (const auto h = height_at(u, last_face - 0.5)) tops.push_back(std::max(0.0, *h));
  }
  if (columns == 0 || tops.size() < opt.object_min_fraction * columns) return std::nullopt;
  const std::size_t k = static_cast<std::size_t>(std::floor(opt.object_height_quantile * (tops.size() - 1)));
  const double top = kth_smallest(tops, k);
  if (top < opt.min_object_height || top >= H) return std::nullopt;
  return top;
}

// Per column of the edge (ceil(u_min) .. floor(u_max)): a run of
// floor_run_px mask rows within floor_below_px below it (columns whose search
// leaves the image count as floor: nothing contradicts it).
std::vector<char> floor_below_columns(const LineSegment& e, const cv::Mat& mask, const PopupOptions& opt, int& u0) {
  return ground_below_columns(e, mask, opt.floor_below_px, opt.floor_run_px, u0);
}

// The edge cut to its longest run of columns with floor below (gaps up to
// trim_gap_px bridged): beyond it the line is not where floor meets the
// plane (an occluder such as a desk front stands there), and a wall popped
// over those columns covers the occluder. nullopt when no column has floor.
std::optional<LineSegment> trim_edge_to_floor(const LineSegment& e_in, const cv::Mat& mask, const PopupOptions& opt) {
  const LineSegment e = e_in.left_to_right();
  int u0 = 0;
  const std::vector<char> ok = floor_below_columns(e, mask, opt, u0);
  if (ok.empty()) return e_in;
  const int n = static_cast<int>(ok.size());
  int best_a = -1, best_b = -1, a = -1, last = -1;
  for (int i = 0; i < n; ++i) {
    if (!ok[i]) continue;
    if (a < 0 || i - last - 1 > opt.trim_gap_px) a = i;
    last = i;
    if (best_a < 0 || i - a > best_b - best_a) best_a = a, best_b = i;
  }
  if (best_a < 0) return std::nullopt;
  if (best_a == 0 && best_b == n - 1) return e_in;
  const auto at = [&](double u) { return Eigen::Vector2d(u, e.row_at(u)); };
  return LineSegment{best_a == 0 ? e.p0 : at(u0 + best_a), best_b == n - 1 ? e.p1 : at(u0 + best_b)};
}

// True when at least floor_below_fraction of the edge's columns have floor
// below it (floor_below_columns).
bool floor_below_edge(const LineSegment& e, const cv::Mat& mask, const PopupOptions& opt) {
  return ground_below_edge(e, mask, opt.floor_below_px, opt.floor_run_px, opt.floor_below_fraction);
}

std::optional<LineSegment> contact_below_edge(const LineSegment& e_in, const LineSegments& lines, const cv::Mat& mask,
                                              const PopupOptions& opt) {
  const LineSegment e = e_in.left_to_right();
  if (!(std::abs(e.p1.x() - e.p0.x()) > 1e-9)) return std::nullopt;
  double lowest = 1.0;  // at least a pixel below: the edge itself is among the lines
  std::optional<LineSegment> best;
  for (const LineSegment& raw : lines) {
    const LineSegment b = raw.left_to_right();
    if (!b.p0.allFinite() || !b.p1.allFinite() || !(b.length() >= opt.min_edge_length)) continue;
    if (b.u_min() < e.u_min() - 1 || b.u_max() > e.u_max() + 1) continue;
    // Parallel to the edge (so not vertical: row_at is defined).
    if (!(angle_between_deg(b, e) < opt.contact_drop_angle_deg)) continue;
    const double um = 0.5 * (b.u_min() + b.u_max());
    const double below = b.row_at(um) - e.row_at(um);
    if (!(below > lowest && below <= opt.contact_drop_px)) continue;
    if (!mask.empty() && !floor_below_edge(b, mask, opt)) continue;
    lowest = below;
    best = LineSegment{Eigen::Vector2d(e.p0.x(), b.row_at(e.p0.x())), Eigen::Vector2d(e.p1.x(), b.row_at(e.p1.x()))};
  }
  return best;
}

// The edge moved onto the mask's floor boundary (see refine_edges_to_mask):
// per column, the non-floor to floor transition (floor_run_px floor rows
// below it) nearest the line within refine_edge_px; the median offsets of the
// left and right halves of the columns define the shift of the endpoints
// (linear along the edge). Unchanged when fewer than half of the columns
// find the boundary or both offsets are below a pixel.
LineSegment refine_edge_to_mask(const LineSegment& e_in, const cv::Mat& mask, const PopupOptions& opt) {
  const LineSegment e = e_in.left_to_right();
  const int W = mask.cols, Hh = mask.rows;
  const int u0 = std::max(0, static_cast<int>(std::ceil(e.p0.x())));
  const int u1 = std::min(W - 1, static_cast<int>(std::floor(e.p1.x())));
  const double dx = e.p1.x() - e.p0.x();
  if (u1 < u0 || std::abs(dx) < 1e-9) return e_in;
  const double R = opt.refine_edge_px;
  std::vector<double> off_l, off_r;
  const double u_mid = 0.5 * (u0 + u1);
  int columns = 0;
  for (int u = u0; u <= u1; ++u) {
    ++columns;
    const double vl = e.row_at(u);
    const int va = std::max(1, static_cast<int>(std::floor(vl - R)));
    const int vb = std::min(Hh - opt.floor_run_px, static_cast<int>(std::ceil(vl + R)));
    double best = R + 1;
    for (int v = va; v <= vb; ++v) {
      if (mask.at<std::uint8_t>(v - 1, u) || !mask.at<std::uint8_t>(v, u)) continue;
      bool run = true;
      for (int k = 1; k < opt.floor_run_px && run; ++k) run = mask.at<std::uint8_t>(v + k, u) != 0;
      if (!run) continue;
      const double o = (v - 0.5) - vl;  // the boundary lies between rows v-1 and v
      if (std::abs(o) < std::abs(best)) best = o;
    }
    if (std::abs(best) <= R) (u < u_mid ? off_l : off_r).push_back(best);
  }
  if (2 * (off_l.size() + off_r.size()) < static_cast<std::size_t>(columns) || off_l.empty() || off_r.empty())
    return e_in;
  const double ol = upper_median(off_l), orr = upper_median(off_r);
  // The mask locates its boundary between two rows: offsets below a pixel
  // are within its resolution, the line is the better estimate there.
  if (std::max(std::abs(ol), std::abs(orr)) < 1.0) return e_in;
  // The halves' medians stand for their centres (quarter points of the span).
  const double ul = u0 + 0.25 * (u1 - u0), ur = u0 + 0.75 * (u1 - u0);
  const auto offset_at = [&](double u) { return ur > ul ? ol + (orr - ol) * (u - ul) / (ur - ul) : 0.5 * (ol + orr); };
  LineSegment out = e;
  out.p0.y() += offset_at(e.p0.x());
  out.p1.y() += offset_at(e.p1.x());
  if (std::abs(out.p0.y() - e.p0.y()) > R || std::abs(out.p1.y() - e.p1.y()) > R) return e_in;
  return out;
}

// Top edge of an object face from the image lines: the lowest segment that,
// back-projected on the wall plane, is a horizontal 3D line (slope below
// top_line_max_slope_deg) between top_line_min_height and the wall top,
// overlapping top_line_min_overlap of the edge's columns (or the highest
// such within top_line_lip_band above it); a line is judged by its piece
// above the edge.
std::optional<double> top_line_height(const Camera& cam, const SE3& T, const PoppedPlane& w,
                                      const LineSegments& lines, const PopupOptions& opt) {
  const double H = w.top_height > 0 ? w.top_height : opt.full_wall_height();
  const Eigen::Vector3d n = w.plane_cam.normal();
  const double d = w.plane_cam.offset();
  const auto on_plane = [&](const Eigen::Vector2d& uv) -> std::optional<Eigen::Vector3d> {
    const Eigen::Vector3d r = cam.ray(uv);
    const double s = n.dot(r);
    if (std::abs(s) < 1e-12) return std::nullopt;
    const double lambda = -d / s;
    if (!(lambda > opt.near_clip)) return std::nullopt;
    return T * (lambda * r);
  };
  const LineSegment& e = w.ground_edge;
  const double span = e.u_max() - e.u_min();
  if (!(span > 0)) return std::nullopt;
  const double max_slope = std::tan(opt.top_line_max_slope_deg * M_PI / 180.0);
  struct Piece {
    double h, u0, u1;
  };
  std::vector<Piece> pieces;
  for (const LineSegment& l : lines) {
    if (!l.p0.allFinite() || !l.p1.allFinite()) continue;
    const double u0 = std::max(l.u_min(), e.u_min()), u1 = std::min(l.u_max(), e.u_max());
    if (u1 <= u0 || u1 - u0 < opt.top_line_min_piece_px) continue;
    // Only the part of the line above this wall's edge lies on it: a top
    // line running over several walls (faces at one height, a line along
    // the horizon) is tested on its piece above each wall.
    const Eigen::Vector2d dl = l.p1 - l.p0;
    const auto at_u = [&](double u) -> Eigen::Vector2d { return l.p0 + dl * ((u - l.p0.x()) / dl.x()); };
    const auto A = on_plane(at_u(u0)), B = on_plane(at_u(u1));
    if (!A || !B) continue;
    const double horiz = (*B - *A).head<2>().norm();
    if (!(horiz > 0) || std::abs(B->z() - A->z()) > max_slope * horiz) continue;
    const double h = 0.5 * (A->z() + B->z());
    if (h < opt.top_line_min_height || h >= H) continue;
    pieces.push_back({h, u0, u1});
  }
  // A top edge is often detected in pieces (broken at drawers, objects on
  // top): pieces within top_line_group_tol in height add up their column
  // overlap.
  std::sort(pieces.begin(), pieces.end(), [](const Piece& a, const Piece& b) { return a.h < b.h; });
  const double tol = opt.top_line_group_tol;
  // Coverage of the pieces within tol of p's height and above min_h.
  const auto covered = [&](const Piece& p, double min_h = -1e300) {
    std::vector<std::pair<double, double>> iv;
    for (const Piece& q : pieces)
      if (std::abs(q.h - p.h) <= tol && q.h > min_h) iv.emplace_back(q.u0, q.u1);
    std::sort(iv.begin(), iv.end());
    double cover = 0, end = -1e300;
    for (const auto& [a, b] : iv) {
      if (b <= end) continue;
      cover += b - std::max(a, end);
      end = b;
    }
    return cover >= opt.top_line_min_overlap * span;
  };
  const auto lowest = std::find_if(pieces.begin(), pieces.end(), [&](const Piece& p) { return covered(p); });
  if (lowest == pieces.end()) return std::nullopt;
  // A top plate overhanging the face (cabinet, desk) shows two lines: the
  // plate's lower edge and its top. The band between them is the plate's
  // front, nearly in the face's plane, and the top is the upper line (TUM
  // cabinet keyframes 15-17: 0.485 against 0.557 m, the height other views
  // measure). The upper line must span the face by itself: pieces of the
  // lowest line's group do not count, or a tray standing on the top, a few
  // cm up with the top's own pieces, would pass (ICL kt3's filing cabinet).
  double h = lowest->h;
  for (auto it = lowest + 1; it != pieces.end() && it->h <= lowest->h + opt.top_line_lip_band; ++it)
    if (it->h > lowest->h + tol && covered(*it, lowest->h + tol)) h = it->h;
  return h;
}

// True when walls a and b meet at a convex corner seen from camera centre c:
// floor endpoints within max_gap, normals at least min_angle apart, and each
// wall's far endpoint behind the other's plane (a room's concave corner has
// them on the camera's side).
bool convex_corner(const PoppedPlane& a, const PoppedPlane& b, const Eigen::Vector3d& c, const PopupOptions& opt) {
  if (a.polygon_world.size() < 2 || b.polygon_world.size() < 2) return false;
  int ia = 0, ib = 0;
  double gap = 1e300;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) {
      const double g = (a.polygon_world[i] - b.polygon_world[j]).head<2>().norm();
      if (g < gap) gap = g, ia = i, ib = j;
    }
  if (gap > opt.corner_max_gap) return false;
  const Eigen::Vector3d na = a.plane_world.normal(), nb = b.plane_world.normal();
  if (std::abs(na.dot(nb)) > std::cos(opt.corner_min_angle_deg * M_PI / 180.0)) return false;
  const auto behind = [&](const PoppedPlane& p, const Eigen::Vector3d& x) {
    const double sc = p.plane_world.signed_distance(c), sx = p.plane_world.signed_distance(x);
    return sc * sx < 0;
  };
  return behind(a, b.polygon_world[1 - ib]) && behind(b, a.polygon_world[1 - ia]);
}

// The top of an object face cut at height h below the camera: the nearest
// image line that lies on the plane z = h behind the face's top edge,
// parallel to it and overlapping it (the top's far edge), gives the top's
// world polygon (front edge, far edge's depth). nullopt without such a line.
std::optional<std::vector<Eigen::Vector3d>> object_top_polygon(const Camera& cam, const SE3& T, const PoppedPlane& w,
                                                               const LineSegments& lines, const PopupOptions& opt) {
  const double h = w.top_height;
  const Eigen::Vector3d c = T.translation();
  if (!(h > 0 && h < c.z()) || w.polygon_world.size() < 2) return std::nullopt;
  const Eigen::Vector3d Q0 = w.polygon_world[0] + Eigen::Vector3d(0, 0, h);
  const Eigen::Vector3d Q1 = w.polygon_world[1] + Eigen::Vector3d(0, 0, h);
  const Eigen::Vector2d a = (Q1 - Q0).head<2>();
  const double len = a.norm();
  if (!(len > 0)) return std::nullopt;
  const Eigen::Vector2d along = a / len;
  Eigen::Vector2d into(-along.y(), along.x());  // horizontal, away from the camera
  if (into.dot((Q0 - c).head<2>()) < 0) into = -into;
  // Ray through uv meets z = h in front of the camera: the floor
  // back-projection from the camera lowered by h, raised again.
  const SE3 T_low(Eigen::Matrix3d(T.rotation()), Eigen::Vector3d(c - Eigen::Vector3d(0, 0, h)));
  const auto on_top = [&](const Eigen::Vector2d& uv) -> std::optional<Eigen::Vector3d> {
    const auto P = back_project_to_ground(cam, T_low, uv);
    if (!P) return std::nullopt;
    return Eigen::Vector3d(*P + Eigen::Vector3d(0, 0, h));
  };
  const double cos_par = std::cos(opt.object_top_parallel_deg * M_PI / 180.0);
  std::optional<double> best;
  for (const LineSegment& l : lines) {
    if (!l.p0.allFinite() || !l.p1.allFinite()) continue;
    const auto A = on_top(l.p0), B = on_top(l.p1);
    if (!A || !B) continue;
    const Eigen::Vector2d ab = (*B - *A).head<2>();
    if (!(ab.norm() > 0) || std::abs(ab.normalized().dot(along)) < cos_par) continue;
    const double da = into.dot((*A - Q0).head<2>()), db = into.dot((*B - Q0).head<2>());
    const double depth = 0.5 * (da + db);
    if (depth < opt.object_top_min_depth || depth > opt.object_top_max_depth) continue;
    const double s0 = along.dot((*A - Q0).head<2>()), s1 = along.dot((*B - Q0).head<2>());
    const double overlap = std::min(std::max(s0, s1), len) - std::max(std::min(s0, s1), 0.0);
    if (overlap < opt.object_top_min_overlap * len) continue;
    if (!best || depth < *best) best = depth;
  }
  if (!best) return std::nullopt;
  const Eigen::Vector3d back(into.x() * *best, into.y() * *best, 0);
  return std::vector<Eigen::Vector3d>{Q0, Q1, Q1 + back, Q0 + back};
}

// Ground (or ceiling at height h) polygon: the fan from the camera's foot
// point through the walls' floor endpoints in image order.
std::vector<Eigen::Vector3d> floor_fan(const SE3& T, const std::vector<PoppedPlane>& walls, double h) {
  std::vector<Eigen::Vector3d> fan;
  if (walls.empty()) return fan;
  const Eigen::Vector3d c = T.translation();
  fan.emplace_back(c.x(), c.y(), h);
  for (const auto& w : walls) {
    fan.emplace_back(w.polygon_world[0].x(), w.polygon_world[0].y(), h);
    fan.emplace_back(w.polygon_world[1].x(), w.polygon_world[1].y(), h);
  }
  return fan;
}

// True when the image shows floor right below the wall's floor line (z = 0)
// in floor_below_fraction of the columns where that line is in the image
// with room for a floor run below it (floor_below_columns): the wall is seen
// down to the floor. Elsewhere the image shows nothing either way, and a
// line below the image must not count as floor.
bool foot_on_floor(const Camera& cam, const SE3& T, const PoppedPlane& w, const cv::Mat& mask, const PopupOptions& opt) {
  if (mask.empty()) return false;
  const Eigen::Vector3d F0(w.polygon_world[0].x(), w.polygon_world[0].y(), 0);
  const Eigen::Vector3d F1(w.polygon_world[1].x(), w.polygon_world[1].y(), 0);
  const std::vector<Eigen::Vector2d> img = project_polygon(cam, T, {F0, F1}, opt.near_clip);
  if (img.size() < 2) return false;
  const Eigen::Vector2d a = img.front(), b = img.back();
  if (!(std::abs(b.x() - a.x()) >= 1)) return false;
  // v is linear in u: the columns with 0 <= v <= rows - 1 - floor_run_px.
  const double slope = (b.y() - a.y()) / (b.x() - a.x()), v_max = mask.rows - 1.0 - opt.floor_run_px;
  double lo = std::max(0.0, std::min(a.x(), b.x())), hi = std::min(mask.cols - 1.0, std::max(a.x(), b.x()));
  const auto v_at = [&](double u) { return a.y() + slope * (u - a.x()); };
  if (std::abs(slope) < 1e-12) {
    if (!(a.y() >= 0 && a.y() <= v_max)) return false;
  } else {
    const double u_top = a.x() - a.y() / slope, u_bottom = a.x() + (v_max - a.y()) / slope;
    lo = std::max(lo, std::min(u_top, u_bottom));
    hi = std::min(hi, std::max(u_top, u_bottom));
  }
  if (!(hi - lo >= 1)) return false;
  int u0 = 0;
  const std::vector<char> ok = floor_below_columns({{lo, v_at(lo)}, {hi, v_at(hi)}}, mask, opt, u0);
  return !ok.empty() && std::count(ok.begin(), ok.end(), 1) >= opt.floor_below_fraction * static_cast<double>(ok.size());
}

// A floor wall already covers this ceiling wall: the same plane (within
// 5 deg and 0.15 m at the ceiling edge's ends, about the pop-up's error at a
// few metres) and the ceiling edge's columns inside its image span.
bool covered_by_floor_wall(const PoppedPlane& c, const std::vector<PoppedPlane>& walls) {
  const double cos_max = std::cos(5.0 * M_PI / 180.0);
  for (const auto& w : walls) {
    if (w.edge_height != 0 || !w.good || w.top_height > 0 || w.polygon_image.empty()) continue;
    if (std::abs(w.plane_world.normal().dot(c.plane_world.normal())) < cos_max) continue;
    if (std::abs(w.plane_world.signed_distance(c.polygon_world[2])) > 0.15 ||
        std::abs(w.plane_world.signed_distance(c.polygon_world[3])) > 0.15)
      continue;
    const auto [lo, hi] = column_span(w);
    if (c.ground_edge.u_min() >= lo - 10 && c.ground_edge.u_max() <= hi + 10) return true;
  }
  return false;
}

// Walls popped from the ceiling's edges (see PopupOptions::walls_from_ceiling).
void add_ceiling_walls(const Camera& cam, const SE3& T, const LineSegments& edges, const cv::Mat& floor_mask,
                       const std::vector<Eigen::Vector3d>& manhattan_dirs, const PopupOptions& opt,
                       std::vector<PoppedPlane>& walls) {
  const double bottom = std::max(0.0, T.translation().z() - opt.ceiling_wall_bottom);
  const double min_area = opt.min_wall_image_fraction * cam.width() * cam.height();
  std::vector<PoppedPlane> added;
  for (const auto& e : edges) {
    if (!(e.length() >= opt.min_edge_length)) continue;
    auto w = pop_up_wall(cam, T, e, opt, opt.ceiling_height);
    if (!w) continue;
    if (!manhattan_dirs.empty()) snap_wall_to_manhattan(cam, T, manhattan_dirs, opt.manhattan_snap_deg, opt, *w);
    if (covered_by_floor_wall(*w, walls)) continue;
    if (!foot_on_floor(cam, T, *w, floor_mask, opt)) set_wall_bottom(cam, T, bottom, opt, *w);
    if (w->good && min_area > 0 && visible_image_area(cam, w->polygon_image) < min_area) w->good = false;
    added.push_back(std::move(*w));
  }
  for (auto& w : added) walls.push_back(std::move(w));
}

// A wall popped from the ceiling whose foot is hidden ends at its bottom
// height (PopupOptions::ceiling_wall_bottom); below it the wall is usually
// still in view down to the first occluder's outline. Per column, from the
// wall's lowest pixel down: a pixel is the wall while it is unlabelled,
// above the wall's floor line, on no image edge (grey gradient above
// grow_edge_tol), and within grow_colour_tol of a reference colour that
// starts as the wall's just above its bottom and follows the column's
// shading (lights on the ceiling darken walls towards the floor), by at most
// grow_drift_tol in all. The occluder's outline is such an edge or colour
// step; a same-coloured occluder without one would be taken for wall. Only
// the dense maps grow: the plane's polygon still ends at its bottom.
void grow_walls_down(const Camera& cam, const SE3& T, const cv::Mat& image, const std::vector<PoppedPlane>& planes,
                     const PopupOptions& opt, PlaneRender& r) {
  if (image.empty() || image.type() != CV_8UC3 || image.cols != cam.width() || image.rows != cam.height()) return;
  const auto grows = [](const PoppedPlane& p) {
    return p.good && p.label == PlaneLabel::kWall && p.edge_height > 0 && p.bottom_height > 0;
  };
  if (std::none_of(planes.begin(), planes.end(), grows)) return;
  // Each plane's lowest pixel per column, in one pass.
  const int W = cam.width();
  std::vector<int> lowest(planes.size() * static_cast<std::size_t>(W), -1);
  for (int v = 0; v < cam.height(); ++v) {
    const std::int16_t* idx = r.plane_index.ptr<std::int16_t>(v);
    for (int u = 0; u < W; ++u)
      if (idx[u] >= 0) lowest[static_cast<std::size_t>(idx[u]) * W + u] = v;
  }
  // The gradient is needed only below the highest bottom (the 3x3 filters
  // read 2 rows above it).
  int first = cam.height();
  for (std::size_t i = 1; i < planes.size(); ++i)
    if (grows(planes[i]))
      for (int u = 0; u < W; ++u)
        if (lowest[i * W + u] >= 0) first = std::min(first, lowest[i * W + u]);
  first = std::max(0, first - 2);
  if (first >= cam.height()) return;
  cv::Mat grey, blurred, gx, gy, grad;
  cv::cvtColor(image.rowRange(first, cam.height()), grey, cv::COLOR_BGR2GRAY);
  cv::GaussianBlur(grey, blurred, cv::Size(3, 3), 0);
  cv::Sobel(blurred, gx, CV_32F, 1, 0, 3, 0.25);
  cv::Sobel(blurred, gy, CV_32F, 0, 1, 3, 0.25);
  cv::magnitude(gx, gy, grad);
  const Eigen::Matrix3d R = T.rotation();
  const Eigen::Vector3d t = T.translation();
  const int ref_rows = opt.grow_ref_px;
  for (std::size_t i = 1; i < planes.size(); ++i) {
    const PoppedPlane& p = planes[i];
    if (!grows(p)) continue;
    const Eigen::Vector3d n = p.plane_cam.normal();
    const double d = p.plane_cam.offset();
    const auto idx_at = [&](int v, int u) { return r.plane_index.at<std::int16_t>(v, u); };
    for (int u = 0; u < W; ++u) {
      const int vb = lowest[i * W + u];
      if (vb < ref_rows) continue;
      cv::Vec3d ref(0, 0, 0);
      int nref = 0;
      for (int v = vb - ref_rows + 1; v <= vb; ++v)
        if (idx_at(v, u) == static_cast<int>(i)) {
          const cv::Vec3b c = image.at<cv::Vec3b>(v, u);
          ref += cv::Vec3d(c[0], c[1], c[2]);
          ++nref;
        }
      if (nref < ref_rows) continue;
      ref /= nref;
      const cv::Vec3d start = ref;
      const auto dist = [](const cv::Vec3d& a, const cv::Vec3b& c) {
        return std::max({std::abs(c[0] - a[0]), std::abs(c[1] - a[1]), std::abs(c[2] - a[2])});
      };
      for (int v = vb + 1; v < cam.height(); ++v) {
        if (idx_at(v, u) >= 0) break;
        if (grad.at<float>(v - first, u) > opt.grow_edge_tol) break;
        const cv::Vec3b c = image.at<cv::Vec3b>(v, u);
        if (dist(ref, c) > opt.grow_colour_tol || dist(start, c) > opt.grow_drift_tol) break;
        ref = (1 - opt.grow_follow) * ref + opt.grow_follow * cv::Vec3d(c[0], c[1], c[2]);
        const Eigen::Vector3d ray((u - cam.cx()) / cam.fx(), (v - cam.cy()) / cam.fy(), 1.0);
        const double s = n.dot(ray);
        if (s == 0) break;
        const double z = -d / s;
        if (!(z > opt.near_clip && z <= opt.max_depth)) break;
        if ((R * (z * ray) + t).z() < 0) break;  // below the wall's floor line
        r.depth.at<float>(v, u) = static_cast<float>(z);
        r.labels.at<std::uint8_t>(v, u) = static_cast<std::uint8_t>(PlaneLabel::kWall);
        r.plane_index.at<std::int16_t>(v, u) = static_cast<std::int16_t>(i);
      }
    }
  }
}

// Unit camera-frame plane as a function of (pitch, roll, height) perturbations
// and, for walls, edge endpoint perturbations.
Eigen::Vector4d plane_coeffs_perturbed(const Camera& cam, const SE3& T, const PoppedPlane& p, const PopupOptions& opt,
                                       const Eigen::Matrix<double, 7, 1>& x, const Eigen::Vector4d& ref, bool& ok) {
  const SE3 Tp = perturbed(T, x(4), x(5), x(6));
  ok = true;
  if (p.label == PlaneLabel::kGround) return unit_coeffs(ground_plane_cam(Tp), ref);
  if (p.label == PlaneLabel::kCeiling) return unit_coeffs(ceiling_plane_world(opt.ceiling_height).transformed_to(Tp), ref);
  LineSegment e = p.ground_edge;
  e.p0 += x.segment<2>(0);
  e.p1 += x.segment<2>(2);
  auto w = pop_up_wall(cam, Tp, e, opt, p.edge_height);
  if (!w) {
    ok = false;
    return ref;
  }
  // A snapped wall's normal follows the Manhattan direction, not the edge.
  if (!p.manhattan_dir_cam.isZero()) snap_wall_to_manhattan(cam, Tp, {p.manhattan_dir_cam}, 90.0, opt, *w);
  return unit_coeffs(w->plane_cam, ref);
}

// Covariance of the unit camera plane (n, d) by central differences.
Eigen::Matrix4d plane_covariance(const Camera& cam, const SE3& T, const PoppedPlane& p, const PopupOptions& opt) {
  const double deg = M_PI / 180.0;
  const Eigen::Matrix<double, 7, 1> sigma =
      (Eigen::Matrix<double, 7, 1>() << opt.sigma_px, opt.sigma_px, opt.sigma_px, opt.sigma_px,
       opt.sigma_pitch_deg * deg, opt.sigma_roll_deg * deg, opt.sigma_height)
          .finished();
  const Eigen::Matrix<double, 7, 1> step = (Eigen::Matrix<double, 7, 1>() << 0.1, 0.1, 0.1, 0.1, 1e-5, 1e-5, 1e-5).finished();
  Eigen::Vector4d ref;
  ref << p.plane_cam.normal(), p.plane_cam.offset();
  Eigen::Matrix<double, 4, 7> J = Eigen::Matrix<double, 4, 7>::Zero();
  const int first = p.label == PlaneLabel::kWall ? 0 : 4;
  for (int k = first; k < 7; ++k) {
    Eigen::Matrix<double, 7, 1> x = Eigen::Matrix<double, 7, 1>::Zero();
    x(k) = step(k);
    bool ok1 = false, ok2 = false;
    const Eigen::Vector4d a = plane_coeffs_perturbed(cam, T, p, opt, x, ref, ok1);
    x(k) = -step(k);
    const Eigen::Vector4d b = plane_coeffs_perturbed(cam, T, p, opt, x, ref, ok2);
    if (ok1 && ok2) J.col(k) = (a - b) / (2 * step(k));
  }
  return J * sigma.array().square().matrix().asDiagonal() * J.transpose();
}

void fill_sigma(const Camera& cam, const SE3& T, const PopupOptions& opt, PopupModel& m) {
  m.depth_sigma.create(cam.height(), cam.width(), CV_32F);
  m.depth_sigma.setTo(0);
  std::vector<Eigen::Matrix4d> cov(m.planes.size());
  for (std::size_t i = 0; i < m.planes.size(); ++i) cov[i] = plane_covariance(cam, T, m.planes[i], opt);
  const double sp2 = opt.sigma_px * opt.sigma_px;
  for (int v = 0; v < cam.height(); ++v) {
    const float* dep = m.depth.ptr<float>(v);
    const std::int16_t* idx = m.plane_index.ptr<std::int16_t>(v);
    float* sig = m.depth_sigma.ptr<float>(v);
    for (int u = 0; u < cam.width(); ++u) {
      if (idx[u] < 0) continue;
      const PoppedPlane& p = m.planes[idx[u]];
      const Eigen::Vector3d n = p.plane_cam.normal();
      const Eigen::Vector3d r((u - cam.cx()) / cam.fx(), (v - cam.cy()) / cam.fy(), 1.0);
      const double s = n.dot(r), z = dep[u];
      if (s == 0) continue;
      // z = -d / (n . r): dz/dn = -z r / s, dz/dd = -1 / s, dz/du = -z n_x / (s fx).
      Eigen::Vector4d g;
      g << -z * r / s, -1.0 / s;
      const double ju = -z * n.x() / (s * cam.fx()), jv = -z * n.y() / (s * cam.fy());
      const double var = g.dot(cov[idx[u]] * g) + sp2 * (ju * ju + jv * jv);
      sig[u] = static_cast<float>(std::sqrt(std::max(0.0, var)));
    }
  }
}

}  // namespace

PopupModel pop_up(const Camera& cam, const SE3& T, const LineSegments& ground_edges, const cv::Mat& ground_mask,
                  const PopupOptions& opt, const LineSegments& image_lines, const VanishingPointResult* manhattan,
                  const CeilingEvidence* ceiling) {
  PopupModel m;
  pop_up_into(cam, T, ground_edges, ground_mask, opt, m, image_lines, manhattan, ceiling);
  return m;
}

void pop_up_into(const Camera& cam, const SE3& T, const LineSegments& ground_edges, const cv::Mat& ground_mask_in,
                 const PopupOptions& opt_in, PopupModel& m, const LineSegments& image_lines,
                 const VanishingPointResult* manhattan, const CeilingEvidence* ceiling) {
  opt_in.check();
  if (!cam.is_standard())
    throw Error("pop-up needs a pinhole camera with fy > 0 and no distortion (see io to_standard_convention)");
  m.T_world_cam = T;
  m.planes.clear();
  m.warnings.clear();
  // With ceiling evidence every wall ends at the ceiling; its height is
  // given, or estimated below once the floor walls are known.
  PopupOptions opt = opt_in;
  cv::Mat ceiling_mask;
  if (ceiling) {
    ceiling_mask = ceiling->mask;
    if (!ceiling_mask.empty() &&
        (ceiling_mask.cols != cam.width() || ceiling_mask.rows != cam.height() || ceiling_mask.type() != CV_8U)) {
      warn(m, "ceiling mask does not match the 8-bit image size: ignored");
      ceiling_mask = cv::Mat();
    }
    const cv::Mat& im = ceiling->image;
    if (!im.empty() && (im.cols != cam.width() || im.rows != cam.height() || im.type() != CV_8UC3))
      warn(m, "ceiling evidence image is not a BGR image of the camera's size: walls from the ceiling do not grow");
    if (!std::isfinite(ceiling->height)) {
      warn(m, "ceiling height is not finite: ceiling ignored");
      ceiling = nullptr;
      ceiling_mask = cv::Mat();
    } else if (ceiling->height > 0) {
      if (ceiling->height > T.translation().z()) {
        opt.use_ceiling = true;
        opt.ceiling_height = ceiling->height;
      } else {
        warn(m, "ceiling height " + std::to_string(ceiling->height) + " m is not above the camera: ceiling ignored");
        ceiling = nullptr;
      }
    }
  }
  // Reuse the caller's buffers: fresh 1 MB images cost page faults.
  PlaneRender r{m.depth, m.labels, m.plane_index};
  r.depth.create(cam.height(), cam.width(), CV_32F);
  r.depth.setTo(0);
  r.labels.create(cam.height(), cam.width(), CV_8U);
  r.labels.setTo(0);
  r.plane_index.create(cam.height(), cam.width(), CV_16S);
  r.plane_index.setTo(-1);
  const auto finish = [&]() {
    m.depth = r.depth;
    m.labels = r.labels;
    m.plane_index = r.plane_index;
    if (opt.compute_sigma) {
      fill_sigma(cam, T, opt, m);
    } else {
      m.depth_sigma.create(cam.height(), cam.width(), CV_32F);
      m.depth_sigma.setTo(0);
    }
  };
  if (!T.translation().allFinite() || !T.quaternion().coeffs().allFinite()) {
    warn(m, "pose is not finite: empty model");
    finish();
    return;
  }
  if (!(T.translation().z() > 0)) {
    warn(m, "camera is not above the floor (height <= 0): empty model");
    finish();
    return;
  }
  if (!any_corner_below_horizon(cam, T)) {
    warn(m, "no floor visible (the whole image is above the horizon): empty model");
    finish();
    return;
  }
  cv::Mat mask = ground_mask_in;
  if (!mask.empty() && (mask.cols != cam.width() || mask.rows != cam.height() || mask.type() != CV_8U)) {
    warn(m, "ground mask of size " + std::to_string(mask.cols) + "x" + std::to_string(mask.rows) +
                " (type " + std::to_string(mask.type()) + ") does not match the " + std::to_string(cam.width()) + "x" +
                std::to_string(cam.height()) + " 8-bit image: ignored");
    mask = cv::Mat();
  }

  PoppedPlane ground;
  ground.label = PlaneLabel::kGround;
  ground.plane_world = Plane(Eigen::Vector4d(0, 0, 1, 0));
  ground.plane_cam = ground_plane_cam(T);
  ground.distance_to_camera = T.translation().z();

  // An all-zero mask says nothing about where the floor is: no floor tests.
  const bool mask_has_floor = !mask.empty() && cv::countNonZero(mask) > 0;
  std::vector<PoppedPlane> walls;
  int rejected = 0;
  int no_floor_below = 0;
  for (std::size_t edge = 0; edge < ground_edges.size(); ++edge) {
    const LineSegment& e_in = ground_edges[edge];
    if (!(e_in.length() >= opt.min_edge_length)) continue;
    const std::optional<LineSegment> contact =
        opt.contact_drop_px > 0 ? contact_below_edge(e_in, image_lines, mask_has_floor ? mask : cv::Mat(), opt)
                                : std::nullopt;
    LineSegment e = contact                                        ? *contact
                    : opt.refine_edges_to_mask && mask_has_floor ? refine_edge_to_mask(e_in, mask, opt)
                                                                   : e_in;
    if (opt.require_floor_below && mask_has_floor) {
      if (!floor_below_edge(e, mask, opt)) {
        ++no_floor_below;
        continue;
      }
      if (opt.trim_edges_to_floor) {
        const auto t = trim_edge_to_floor(e, mask, opt);
        if (!t || !(t->length() >= opt.min_edge_length)) {
          ++no_floor_below;
          continue;
        }
        e = *t;
      }
    }
    auto w = pop_up_wall(cam, T, e, opt);
    if (!w) {
      ++rejected;
      continue;
    }
    w->source_edge = static_cast<int>(edge);
    walls.push_back(std::move(*w));
  }
  const bool ceiling_walls = ceiling && opt.walls_from_ceiling && !ceiling->edges.empty();  // may come below
  // The ceiling mask upside down is a floor mask: its edges are moved onto
  // its boundary as the floor's are (refine_edge_to_mask), for the height
  // estimate and the walls alike.
  LineSegments ceiling_edges;
  if (ceiling) {
    ceiling_edges = ceiling->edges;
    if (opt.refine_ceiling_edges_to_mask && !ceiling_mask.empty() && cv::countNonZero(ceiling_mask) > 0) {
      cv::Mat flipped;
      cv::flip(ceiling_mask, flipped, 0);
      const double last = cam.height() - 1.0;
      for (auto& e : ceiling_edges) e = refine_edge_to_mask(e.flipped_rows(last), flipped, opt).flipped_rows(last);
    }
  }
  std::vector<Eigen::Vector3d> manhattan_dirs;
  if (opt.snap_walls_to_manhattan && (!walls.empty() || ceiling_walls)) {
    VanishingPointResult own;
    if (!manhattan && !image_lines.empty()) {
      own = estimate_manhattan_rotation(cam, image_lines);
      manhattan = &own;
    }
    // A VP frame whose vertical disagrees with the pose is a wrong frame
    // (or a wrong pose): its horizontal axes are not trusted either.
    if (manhattan && manhattan->ok &&
        gravity_angle_error(manhattan->R_world_cam, T.rotation()) <= opt.manhattan_max_gravity_deg * M_PI / 180.0) {
      manhattan_dirs = {manhattan->R_world_cam.row(0).transpose(), manhattan->R_world_cam.row(1).transpose()};
      for (auto& w : walls) snap_wall_to_manhattan(cam, T, manhattan_dirs, opt.manhattan_snap_deg, opt, w);
    }
  }
  if (no_floor_below > 0)
    warn(m, std::to_string(no_floor_below) + " ground edge(s) have no floor below them (object top/back edges): skipped");
  if (opt.bound_walls_by_floor && mask_has_floor)
    for (auto& w : walls)
      if (const auto top = object_top_height(cam, T, w, mask, opt)) set_wall_top(cam, T, *top, opt, w);
  if (opt.bound_walls_by_lines && !image_lines.empty()) {
    // A wall whose edge runs from image border to image border shows no
    // end, as a room wall does: a line cuts it only with other evidence of
    // an object, the floor reappearing above it (cut already) or a convex
    // corner with another wall. Else a baseboard, a picture rail or a
    // shelf's edge along a room wall is taken for a top.
    const auto at_border = [&](const Eigen::Vector2d& p) {
      const double b = opt.border_margin_px;
      return p.x() < b || p.y() < b || p.x() > cam.width() - 1 - b || p.y() > cam.height() - 1 - b;
    };
    const auto object_extent = [&](const PoppedPlane& w) {
      if (!opt.border_walls_need_corner || w.top_height > 0) return true;
      if (!(at_border(w.ground_edge.p0) && at_border(w.ground_edge.p1))) return true;
      for (const auto& o : walls)
        if (&o != &w && o.good && convex_corner(w, o, T.translation(), opt)) return true;
      return false;
    };
    std::vector<bool> extent(walls.size());
    for (std::size_t i = 0; i < walls.size(); ++i) extent[i] = object_extent(walls[i]);
    for (std::size_t i = 0; i < walls.size(); ++i)
      if (extent[i])
        if (const auto top = top_line_height(cam, T, walls[i], image_lines, opt)) set_wall_top(cam, T, *top, opt, walls[i]);
  }
  if (opt.share_tops_at_corners) {
    // The lower top wins (a face's own top line may be missed, and a higher
    // line taken, e.g. the object's far top edge); repeated so that a top
    // passes along a chain of faces. Tops only decrease: it terminates.
    for (bool changed = true; changed;) {
      changed = false;
      for (auto& b : walls) {
        if (!b.good) continue;
        for (const auto& a : walls) {
          if (&a == &b || !a.good || !(a.top_height > 0)) continue;
          if (b.top_height > 0 && a.top_height >= b.top_height - opt.top_line_group_tol) continue;
          if (!convex_corner(a, b, T.translation(), opt)) continue;
          set_wall_top(cam, T, a.top_height, opt, b);
          changed = true;
        }
      }
    }
  }
  {
    // Faces of one object: tops at a convex corner within top_line_group_tol
    // of each other form a top group (the SLAM gives it one top variable).
    std::vector<int> group(walls.size());
    for (std::size_t i = 0; i < walls.size(); ++i) group[i] = static_cast<int>(i);
    const auto find = [&](int i) {
      while (group[static_cast<std::size_t>(i)] != i) i = group[static_cast<std::size_t>(i)];
      return i;
    };
    const auto has_top = [](const PoppedPlane& w) { return w.good && w.top_height > 0; };
    for (std::size_t i = 0; i < walls.size(); ++i)
      for (std::size_t j = i + 1; j < walls.size(); ++j)
        if (has_top(walls[i]) && has_top(walls[j]) &&
            std::abs(walls[i].top_height - walls[j].top_height) <= opt.top_line_group_tol &&
            convex_corner(walls[i], walls[j], T.translation(), opt))
          group[static_cast<std::size_t>(find(static_cast<int>(j)))] = find(static_cast<int>(i));
    for (std::size_t i = 0; i < walls.size(); ++i) walls[i].top_group = has_top(walls[i]) ? find(static_cast<int>(i)) : -1;
  }
  if (opt.clear_floor_on_object_tops && mask_has_floor && !image_lines.empty()) {
    cv::Mat top_px;  // object-top pixels, drawn once any is found
    for (const auto& w : walls) {
      if (!w.good) continue;
      const auto top = object_top_polygon(cam, T, w, image_lines, opt);
      if (!top) continue;
      const std::vector<Eigen::Vector2d> img = project_polygon(cam, T, *top, opt.near_clip);
      if (img.size() < 3) continue;
      std::vector<cv::Point> pts;
      for (const auto& q : img) pts.emplace_back(cvRound(q.x()), cvRound(q.y()));
      if (top_px.empty()) top_px = cv::Mat::zeros(mask.size(), CV_8U);
      cv::fillConvexPoly(top_px, pts, cv::Scalar(255));
    }
    if (!top_px.empty()) {
      cv::Mat cleared = mask.clone();  // the caller's mask stays as it is
      cleared.setTo(0, top_px);
      mask = cleared;
    }
  }
  if (opt.min_wall_image_fraction > 0) {
    const double min_area = opt.min_wall_image_fraction * cam.width() * cam.height();
    int tiny = 0;
    for (auto& w : walls)
      if (w.good && visible_image_area(cam, w.polygon_image) < min_area) {
        w.good = false;
        ++tiny;
      }
    if (tiny > 0) warn(m, std::to_string(tiny) + " wall(s) cover too little of the image to be trusted: not good");
  }
  if (ceiling && !(ceiling->height > 0)) {
    // Unknown height: from walls seen at both their floor and ceiling
    // contacts; else the configured one when the options say there is a
    // ceiling; else no ceiling.
    const auto h = estimate_ceiling_height(cam, T, walls, ceiling_edges);
    if (h && *h > T.translation().z() + 0.1) {
      opt.use_ceiling = true;
      opt.ceiling_height = *h;
    } else if (!(opt.use_ceiling && opt.ceiling_height > T.translation().z())) {
      warn(m, "ceiling height unknown (no wall shows its floor and ceiling contacts): ceiling ignored");
      ceiling = nullptr;
      ceiling_mask = cv::Mat();
    }
  }
  if (ceiling) {
    // Every wall ends at the ceiling; a top found within 5 % of it (the
    // ceiling line taken as the wall's top line) is the ceiling, not a cut.
    for (auto& w : walls) {
      if (w.top_height > 0 && std::abs(w.top_height - opt.ceiling_height) > 0.05 * opt.ceiling_height) continue;
      set_polygon_top(cam, T, opt.ceiling_height, opt, w);
      w.top_height = 0;
      w.top_group = -1;
    }
  }
  if (ceiling && opt.walls_from_ceiling && !ceiling->edges.empty())
    add_ceiling_walls(cam, T, ceiling_edges, mask_has_floor ? mask : cv::Mat(), manhattan_dirs, opt, walls);
  std::sort(walls.begin(), walls.end(),
            [](const PoppedPlane& a, const PoppedPlane& b) { return a.ground_edge.p0.x() < b.ground_edge.p0.x(); });
  if (rejected > 0)
    warn(m, std::to_string(rejected) + " ground edge(s) do not meet the floor in front of the camera: skipped");
  if (ground_edges.empty()) warn(m, "no ground-wall edges: ground-only model");

  std::vector<PoppedPlane> good_walls, good_floor_walls;
  for (auto& w : walls)
    if (w.good) {
      good_walls.push_back(w);
      if (w.edge_height == 0) good_floor_walls.push_back(w);
    }
  // A ceiling wall's floor line may be hidden: the fan ends at seen feet.
  ground.polygon_world = floor_fan(T, good_floor_walls, 0.0);
  ground.polygon_image = project_polygon(cam, T, ground.polygon_world, opt.near_clip);
  m.planes.push_back(ground);
  for (auto& w : walls) m.planes.push_back(std::move(w));
  const bool ceiling_pixels = !ceiling_mask.empty() && opt.ceiling_from_mask;
  int ceiling_index = -1;
  if (opt.use_ceiling && (!good_walls.empty() || ceiling_pixels)) {
    ceiling_index = static_cast<int>(m.planes.size());
    PoppedPlane ceil;
    ceil.label = PlaneLabel::kCeiling;
    ceil.plane_world = ceiling_plane_world(opt.ceiling_height);
    ceil.plane_cam = ceil.plane_world.transformed_to(T);
    ceil.polygon_world = floor_fan(T, good_walls, opt.ceiling_height);
    ceil.polygon_image = project_polygon(cam, T, ceil.polygon_world, opt.near_clip);
    ceil.distance_to_camera = std::abs(opt.ceiling_height - T.translation().z());
    m.planes.push_back(ceil);
  }

  // Dense maps: floor (fan and mask), then walls and ceiling with a z-buffer.
  // The fan is a guess of the floor between camera and walls: with a mask,
  // the mask is the better evidence and the fan is not used.
  if (opt.ground_from_edges && (mask.empty() || !opt.ground_from_mask) && ground.polygon_world.size() >= 3)
    render_plane(cam, T, ground.plane_cam, ground.polygon_world, PlaneLabel::kGround, 0, opt.near_clip, opt.max_depth, r);
  // Mask pixels on their plane (ground below the horizon, ceiling above:
  // elsewhere the ray misses the plane in front of the camera).
  const auto render_mask = [&](const cv::Mat& mk_img, const Plane& plane, PlaneLabel label, int index) {
    const Eigen::Vector3d n = plane.normal();
    const double d = plane.offset();
    for (int v = 0; v < cam.height(); ++v) {
      const std::uint8_t* mk = mk_img.ptr<std::uint8_t>(v);
      float* dep = r.depth.ptr<float>(v);
      std::uint8_t* lab = r.labels.ptr<std::uint8_t>(v);
      std::int16_t* idx = r.plane_index.ptr<std::int16_t>(v);
      const double b = n.y() * (v - cam.cy()) / cam.fy() + n.z() - n.x() * cam.cx() / cam.fx();
      for (int u = 0; u < cam.width(); ++u) {
        if (!mk[u] || idx[u] >= 0) continue;
        const double s = n.x() / cam.fx() * u + b;
        if (s == 0) continue;
        const double z = -d / s;
        if (!(z > opt.near_clip && z <= opt.max_depth)) continue;
        dep[u] = static_cast<float>(z);
        lab[u] = static_cast<std::uint8_t>(label);
        idx[u] = static_cast<std::int16_t>(index);
      }
    }
  };
  if (opt.ground_from_mask && !mask.empty()) render_mask(mask, ground.plane_cam, PlaneLabel::kGround, 0);
  if (ceiling_pixels && ceiling_index >= 0)
    render_mask(ceiling_mask, m.planes[ceiling_index].plane_cam, PlaneLabel::kCeiling, ceiling_index);
  cv::Mat keep;  // mask pixels (ground, ceiling) protected from walls
  if (opt.mask_over_walls) {
    const bool ground_kept = opt.ground_from_mask && !mask.empty();
    if (ground_kept && ceiling_pixels && ceiling_index >= 0)
      keep = (r.plane_index == 0) | (r.plane_index == ceiling_index);
    else if (ground_kept)
      keep = r.plane_index == 0;
    else if (ceiling_pixels && ceiling_index >= 0)
      keep = r.plane_index == ceiling_index;
  }
  for (std::size_t i = 1; i < m.planes.size(); ++i) {
    const PoppedPlane& p = m.planes[i];
    if (!p.good) continue;
    if (static_cast<int>(i) == ceiling_index && ceiling_pixels) continue;  // the mask is the better evidence
    render_plane(cam, T, p.plane_cam, p.polygon_world, p.label, static_cast<int>(i), opt.near_clip, opt.max_depth, r,
                 keep);
  }
  if (ceiling && opt.grow_ceiling_walls) grow_walls_down(cam, T, ceiling->image, m.planes, opt, r);
  if (good_walls.empty() && !walls.empty())
    warn(m, "no wall is within plane_cam_dist_thre of the camera: ground-only model");
  finish();
}

std::optional<double> estimate_ceiling_height(const Camera& cam, const SE3& T, const std::vector<PoppedPlane>& walls,
                                              const LineSegments& ceiling_edges) {
  const Eigen::Vector3d c = T.translation();
  const double tan_max = std::tan(3.0 * M_PI / 180.0);
  std::vector<double> h;
  for (const auto& w : walls) {
    // A top cut above the camera is the ceiling line itself, taken as the
    // wall's top line (popup_options.h bound_walls_by_lines).
    if (w.label != PlaneLabel::kWall || !w.good || w.edge_height != 0 || (w.top_height > 0 && w.top_height < c.z()) ||
        w.polygon_image.empty())
      continue;
    const auto [lo, hi] = column_span(w);
    const Eigen::Vector3d n = w.plane_world.normal();
    const double d = w.plane_world.offset();
    for (const auto& e_in : ceiling_edges) {
      const LineSegment e = e_in.left_to_right();
      const double a = std::max(lo, e.p0.x()), b = std::min(hi, e.p1.x());
      if (!(b - a >= 20) || !(e.p1.x() - e.p0.x() > 0)) continue;  // a short overlap gives no slope
      // The edge's piece over the wall, back-projected onto the wall plane.
      std::optional<Eigen::Vector3d> P[2];
      const double us[2] = {a, b};
      for (int k = 0; k < 2; ++k) {
        const double t = (us[k] - e.p0.x()) / (e.p1.x() - e.p0.x());
        const Eigen::Vector3d r = T.rotation() * cam.ray(e.p0 + t * (e.p1 - e.p0));
        const double s = n.dot(r);
        if (!(std::abs(s) > 1e-9)) continue;
        const double lambda = -(n.dot(c) + d) / s;
        if (lambda > 0 && std::isfinite(lambda)) P[k] = c + lambda * r;
      }
      if (!P[0] || !P[1]) continue;
      const Eigen::Vector3d D = *P[1] - *P[0];
      const double z = 0.5 * (P[0]->z() + P[1]->z());
      if (std::abs(D.z()) > tan_max * D.head<2>().norm() || !(z > c.z())) continue;
      h.push_back(z);
    }
  }
  if (h.empty()) return std::nullopt;
  return upper_median(h);
}

std::vector<PoppedPlane> re_pop_up(const std::vector<PoppedPlane>& planes, const Camera& cam, const SE3& T,
                                   const PopupOptions& opt) {
  std::vector<PoppedPlane> out = planes;
  for (auto& p : out) {
    switch (p.label) {
      case PlaneLabel::kGround:
        p.plane_cam = ground_plane_cam(T);
        p.distance_to_camera = T.translation().z();
        break;
      case PlaneLabel::kCeiling:
        p.plane_cam = ceiling_plane_world(opt.ceiling_height).transformed_to(T);
        p.distance_to_camera = std::abs(opt.ceiling_height - T.translation().z());
        break;
      case PlaneLabel::kWall: {
        auto w = pop_up_wall(cam, T, p.ground_edge, opt, p.edge_height);
        if (!w) {
          p.good = false;
          break;
        }
        const double top = p.top_height, bottom = p.bottom_height;
        const int top_group = p.top_group;
        const Eigen::Vector3d dir = p.manhattan_dir_cam;
        p = std::move(*w);
        p.top_group = top > 0 ? top_group : -1;
        if (top > 0) set_wall_top(cam, T, top, opt, p);
        if (bottom > 0) set_wall_bottom(cam, T, bottom, opt, p);
        if (!dir.isZero()) snap_wall_to_manhattan(cam, T, {dir}, opt.manhattan_snap_deg, opt, p);
        break;
      }
      case PlaneLabel::kNone:
        break;
    }
  }
  return out;
}

std::vector<ColoredPoint> popup_point_cloud(const PopupModel& m, const Camera& cam, const cv::Mat& image, int step) {
  std::vector<ColoredPoint> pts;
  if (m.depth.empty()) return pts;
  step = std::max(1, step);
  const bool colour = !image.empty() && image.size() == m.depth.size() && image.type() == CV_8UC3;
  for (int v = 0; v < m.depth.rows; v += step) {
    for (int u = 0; u < m.depth.cols; u += step) {
      const float z = m.depth.at<float>(v, u);
      if (!(z > 0)) continue;
      const Eigen::Vector3d pw = m.T_world_cam * cam.back_project(Eigen::Vector2d(u, v), z);
      ColoredPoint cp;
      cp.p_world = pw.cast<float>();
      if (colour) {
        const cv::Vec3b c = image.at<cv::Vec3b>(v, u);
        cp.r = c[2], cp.g = c[1], cp.b = c[0];
      } else {
        cp.r = cp.g = cp.b = 200;
      }
      pts.push_back(cp);
    }
  }
  return pts;
}

}  // namespace popslam
