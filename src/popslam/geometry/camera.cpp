#include "popslam/geometry/camera.h"

#include <Eigen/LU>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "popslam/core/error.h"

namespace popslam {

Camera::Camera(double fx, double fy, double cx, double cy, int width, int height, Distortion dist)
    : fx_(fx), fy_(fy), cx_(cx), cy_(cy), width_(width), height_(height), dist_(dist) {}

Eigen::Matrix3d Camera::K() const {
  Eigen::Matrix3d K;
  K << fx_, 0, cx_, 0, fy_, cy_, 0, 0, 1;
  return K;
}

Eigen::Matrix3d Camera::K_inv() const {
  Eigen::Matrix3d Ki;
  Ki << 1 / fx_, 0, -cx_ / fx_, 0, 1 / fy_, -cy_ / fy_, 0, 0, 1;
  return Ki;
}

std::pair<double, double> Camera::focal_range(int side) {
  const double deg = 3.14159265358979323846 / 180;
  return {side / (2 * std::tan(89.5 * deg)), side / (2 * std::tan(0.5 * deg))};
}

namespace {
std::string num(double v) {
  std::ostringstream os;
  os << std::setprecision(6) << v;
  return os.str();
}
// One stream, not "[" + a + ", " + b: GCC 12 warns (-Wrestrict) on that concatenation.
std::string range(const std::pair<double, double>& r) {
  std::ostringstream os;
  os << std::setprecision(6) << '[' << r.first << ", " << r.second << ']';
  return os.str();
}
}  // namespace

std::optional<Camera::Problem> Camera::problem() const {
  const std::string w = std::to_string(width_), h = std::to_string(height_);
  if (width_ <= 0) return Problem{"width", "camera width must be positive"};
  if (height_ <= 0) return Problem{"height", "camera height must be positive"};
  const std::string big = " px is too large (at most " + std::to_string(kMaxImageSide) + ")";
  if (width_ > kMaxImageSide) return Problem{"width", "camera width " + w + big};
  if (height_ > kMaxImageSide) return Problem{"height", "camera height " + h + big};
  if (!std::isfinite(fx_) || fx_ == 0) return Problem{"fx", "camera focal length fx must be finite and non-zero"};
  if (!std::isfinite(fy_) || fy_ == 0) return Problem{"fy", "camera focal length fy must be finite and non-zero"};
  if (fx_ < 0) return Problem{"fx", "camera fx must be positive"};
  const std::string fov = " px (a field of view of 1 to 179 deg)";
  if (const auto r = focal_range(width_); !(fx_ >= r.first && fx_ <= r.second))
    return Problem{"fx", "camera fx " + num(fx_) + " must be in " + range(r) + " for a width of " + w + fov};
  // fy < 0 is the ICL-NUIM y-up convention: its magnitude is the focal length.
  if (const auto r = focal_range(height_); !(std::abs(fy_) >= r.first && std::abs(fy_) <= r.second))
    return Problem{"fy", "camera |fy| " + num(std::abs(fy_)) + " must be in " + range(r) + " for a height of " + h + fov};
  if (const auto r = principal_range(width_); !(cx_ >= r.first && cx_ <= r.second))
    return Problem{"cx", "camera cx " + num(cx_) + " must be in " + range(r) + " for a width of " + w +
                             " px (the image extended by its size)"};
  if (const auto r = principal_range(height_); !(cy_ >= r.first && cy_ <= r.second))
    return Problem{"cy", "camera cy " + num(cy_) + " must be in " + range(r) + " for a height of " + h +
                             " px (the image extended by its size)"};
  const std::pair<const char*, double> ks[] = {
      {"k1", dist_.k1}, {"k2", dist_.k2}, {"p1", dist_.p1}, {"p2", dist_.p2}, {"k3", dist_.k3}};
  for (const auto& [key, k] : ks)
    if (!std::isfinite(k)) return Problem{key, std::string("camera distortion ") + key + " must be finite"};
  return std::nullopt;
}

void Camera::check(const std::string& source) const {
  if (const auto p = problem()) throw InputError(source, 0, p->message);
}

Camera Camera::flip_y_convention() const {
  // y -> -y mirrors the tangential term p1 (it multiplies odd powers of y in x'
  // and even ones in y'), so p1 changes sign; k1 k2 k3 p2 are unchanged.
  Distortion d = dist_;
  d.p1 = -d.p1;
  return Camera(fx_, -fy_, cx_, cy_, width_, height_, d);
}

Camera Camera::undistorted() const { return Camera(fx_, fy_, cx_, cy_, width_, height_); }

Camera Camera::scaled(double s) const {
  // Pixel centres at integers: c' = (c + 0.5) s - 0.5.
  return Camera(fx_ * s, fy_ * s, (cx_ + 0.5) * s - 0.5, (cy_ + 0.5) * s - 0.5,
                static_cast<int>(std::lround(width_ * s)), static_cast<int>(std::lround(height_ * s)), dist_);
}

std::optional<Eigen::Vector2d> Camera::project(const Eigen::Vector3d& p) const {
  if (!(p.z() > 0)) return std::nullopt;
  const Eigen::Vector2d xd = distort(Eigen::Vector2d(p.x() / p.z(), p.y() / p.z()));
  return Eigen::Vector2d(fx_ * xd.x() + cx_, fy_ * xd.y() + cy_);
}

Eigen::Vector3d Camera::ray(const Eigen::Vector2d& uv) const {
  const Eigen::Vector2d xn = undistort_point(Eigen::Vector2d((uv.x() - cx_) / fx_, (uv.y() - cy_) / fy_));
  return Eigen::Vector3d(xn.x(), xn.y(), 1.0);
}

Eigen::Vector3d Camera::back_project(const Eigen::Vector2d& uv, double z) const { return ray(uv) * z; }

bool Camera::in_image(const Eigen::Vector2d& uv, double border) const {
  return uv.x() >= border - 0.5 && uv.y() >= border - 0.5 && uv.x() <= width_ - 0.5 - border &&
         uv.y() <= height_ - 0.5 - border;
}

Eigen::Vector2d Camera::distort(const Eigen::Vector2d& xn) const {
  if (dist_.is_zero()) return xn;
  const double x = xn.x(), y = xn.y(), r2 = x * x + y * y;
  const double radial = 1 + r2 * (dist_.k1 + r2 * (dist_.k2 + r2 * dist_.k3));
  return {x * radial + 2 * dist_.p1 * x * y + dist_.p2 * (r2 + 2 * x * x),
          y * radial + dist_.p1 * (r2 + 2 * y * y) + 2 * dist_.p2 * x * y};
}

Eigen::Vector2d Camera::undistort_point(const Eigen::Vector2d& xd) const {
  if (dist_.is_zero()) return xd;
  // Gauss-Newton on distort(x) = xd with a numeric 2x2 Jacobian; converges in
  // a few steps for the mild distortion of real lenses.
  Eigen::Vector2d x = xd;
  for (int it = 0; it < 20; ++it) {
    const Eigen::Vector2d r = distort(x) - xd;
    if (r.squaredNorm() < 1e-24) break;
    const double h = 1e-7;
    Eigen::Matrix2d J;
    J.col(0) = (distort(x + Eigen::Vector2d(h, 0)) - distort(x - Eigen::Vector2d(h, 0))) / (2 * h);
    J.col(1) = (distort(x + Eigen::Vector2d(0, h)) - distort(x - Eigen::Vector2d(0, h))) / (2 * h);
    x -= J.lu().solve(r);
  }
  return x;
}

}  // namespace popslam
