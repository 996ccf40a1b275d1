#include "popslam/popup/plane_render.h"

#include <algorithm>
#include <cmath>

namespace popslam {

PlaneRender empty_render(const Camera& cam) {
  PlaneRender r;
  r.depth = cv::Mat::zeros(cam.height(), cam.width(), CV_32F);
  r.labels = cv::Mat::zeros(cam.height(), cam.width(), CV_8U);
  r.plane_index = cv::Mat(cam.height(), cam.width(), CV_16S, cv::Scalar(-1));
  return r;
}

std::vector<Eigen::Vector2d> project_polygon(const Camera& cam, const SE3& T_world_cam,
                                             const std::vector<Eigen::Vector3d>& polygon_world, double near_clip) {
  const SE3 T_cam_world = T_world_cam.inverse();
  std::vector<Eigen::Vector3d> pc;
  pc.reserve(polygon_world.size());
  for (const auto& p : polygon_world) pc.push_back(T_cam_world * p);
  // Sutherland-Hodgman against z >= near_clip (one half-space keeps a convex
  // polygon convex).
  std::vector<Eigen::Vector3d> clipped;
  const std::size_t n = pc.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d& a = pc[i];
    const Eigen::Vector3d& b = pc[(i + 1) % n];
    const bool ina = a.z() >= near_clip, inb = b.z() >= near_clip;
    if (ina) clipped.push_back(a);
    if (ina != inb) {
      const double t = (near_clip - a.z()) / (b.z() - a.z());
      clipped.push_back(a + t * (b - a));
    }
  }
  std::vector<Eigen::Vector2d> out;
  out.reserve(clipped.size());
  for (const auto& p : clipped)
    out.emplace_back(cam.fx() * p.x() / p.z() + cam.cx(), cam.fy() * p.y() / p.z() + cam.cy());
  return out;
}

namespace {

// Fills the rows of triangle (a, b, c), calling span(v, u0, u1) per row.
template <class Span>
void scan_triangle(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c, int width,
                   int height, Span&& span) {
  const double vmin = std::min({a.y(), b.y(), c.y()}), vmax = std::max({a.y(), b.y(), c.y()});
  const int r0 = std::max(0, static_cast<int>(std::ceil(vmin)));
  const int r1 = std::min(height - 1, static_cast<int>(std::floor(vmax)));
  const Eigen::Vector2d* e[3][2] = {{&a, &b}, {&b, &c}, {&c, &a}};
  for (int v = r0; v <= r1; ++v) {
    double xmin = 1e300, xmax = -1e300;
    for (auto& ed : e) {
      const Eigen::Vector2d &p = *ed[0], &q = *ed[1];
      if ((p.y() - v) * (q.y() - v) > 0) continue;
      if (p.y() == q.y()) {
        xmin = std::min({xmin, p.x(), q.x()});
        xmax = std::max({xmax, p.x(), q.x()});
        continue;
      }
      const double x = p.x() + (v - p.y()) / (q.y() - p.y()) * (q.x() - p.x());
      xmin = std::min(xmin, x);
      xmax = std::max(xmax, x);
    }
    if (xmin > xmax) continue;
    const int u0 = std::max(0, static_cast<int>(std::ceil(std::max(xmin, -1.0))));
    const int u1 = std::min(width - 1, static_cast<int>(std::floor(std::min(xmax, double(width)))));
    if (u0 <= u1) span(v, u0, u1);
  }
}

}  // namespace

int render_plane(const Camera& cam, const SE3& T_world_cam, const Plane& plane_cam,
                 const std::vector<Eigen::Vector3d>& polygon_world, PlaneLabel label, int index, double near_clip,
                 double max_depth, PlaneRender& out, const cv::Mat& locked) {
  const int W = cam.width(), H = cam.height();
  const Eigen::Vector3d n = plane_cam.normal();
  const double d = plane_cam.offset();
  if (!std::isfinite(d) || !n.allFinite()) return 0;
  if (d == 0) return 0;  // plane through the camera centre: seen edge-on
  const double neg_inv_d = -1.0 / d, inv_max = 1.0 / max_depth, inv_near = 1.0 / near_clip;
  const double a = n.x() / cam.fx();
  const double fy = cam.fy(), cy = cam.cy(), cxa = -cam.cx() * a;
  int written = 0;
  const auto span = [&](int v, int u0, int u1) {
    float* dep = out.depth.ptr<float>(v);
    std::uint8_t* lab = out.labels.ptr<std::uint8_t>(v);
    std::int16_t* idx = out.plane_index.ptr<std::int16_t>(v);
    const std::uint8_t* lock = locked.empty() ? nullptr : locked.ptr<std::uint8_t>(v);
    const double b = cxa + n.y() * (v - cy) / fy + n.z();
    double s = a * u0 + b;  // n . K^-1 (u, v, 1), linear in u
    for (int u = u0; u <= u1; ++u, s += a) {
      // eq. (3): z = -d / s; tested as inverse depth to keep the division
      // out of rejected pixels.
      const double invz = s * neg_inv_d;
      if (!(invz >= inv_max && invz < inv_near)) continue;
      const double z = 1.0 / invz;
      if ((dep[u] > 0 && dep[u] <= z) || (lock && lock[u])) continue;
      dep[u] = static_cast<float>(z);
      lab[u] = static_cast<std::uint8_t>(label);
      idx[u] = static_cast<std::int16_t>(index);
      ++written;
    }
  };
  if (polygon_world.empty()) {
    for (int v = 0; v < H; ++v) span(v, 0, W - 1);
    return written;
  }
  for (std::size_t i = 1; i + 1 < polygon_world.size(); ++i) {
    // Clip each fan triangle on its own: a clipped triangle is convex, so its
    // own fan is valid even when the whole polygon is only star-shaped.
    const auto tri = project_polygon(cam, T_world_cam, {polygon_world[0], polygon_world[i], polygon_world[i + 1]},
                                     near_clip);
    for (std::size_t k = 1; k + 1 < tri.size(); ++k) scan_triangle(tri[0], tri[k], tri[k + 1], W, H, span);
  }
  return written;
}

PlaneRender depth_from_planes(const Camera& cam, const SE3& T_world_cam, const std::vector<PoppedPlane>& planes,
                              double max_depth, double near_clip) {
  PlaneRender out = empty_render(cam);
  for (std::size_t i = 0; i < planes.size(); ++i) {
    const PoppedPlane& p = planes[i];
    if (!p.good) continue;
    const Plane plane_cam = p.plane_world.transformed_to(T_world_cam);
    render_plane(cam, T_world_cam, plane_cam, p.polygon_world, p.label, static_cast<int>(i), near_clip, max_depth,
                 out);
  }
  return out;
}

}  // namespace popslam
