#pragma once
// Pinhole camera with optional radial-tangential (OpenCV "plumb bob")
// distortion k1 k2 p1 p2 k3.
//
// Pixel convention: (u, v) = (column, row), pixel centres at integers,
// u = fx x/z + cx, v = fy y/z + cy on undistorted normalised coordinates.
//
// Negative fy (ICL-NUIM states fy = -480): the dataset's camera y axis points
// up. A camera with fy < 0 is valid here and projects exactly as written, but
// the rest of popslam expects the usual x right / y down / z forward camera,
// so readers call Camera::flip_y_convention() and conjugate the poses with
// F = diag(1, -1, 1) (see to_standard_convention in io/sequence.h). Camera::check() accepts fy < 0;
// pop-up and SLAM stages require fy > 0 (Camera::is_standard()).
#include <Eigen/Core>
#include <optional>
#include <string>
#include <utility>

namespace popslam {

struct Distortion {
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;
  bool is_zero() const { return k1 == 0 && k2 == 0 && p1 == 0 && p2 == 0 && k3 == 0; }
};

class Camera {
 public:
  Camera() = default;
  Camera(double fx, double fy, double cx, double cy, int width, int height, Distortion dist = {});

  double fx() const { return fx_; }
  double fy() const { return fy_; }
  double cx() const { return cx_; }
  double cy() const { return cy_; }
  int width() const { return width_; }
  int height() const { return height_; }
  const Distortion& distortion() const { return dist_; }
  Eigen::Matrix3d K() const;
  Eigen::Matrix3d K_inv() const;

  /// Throws popslam::InputError (naming source) unless the size is in [1, kMaxImageSide], fx and |fy|
  /// in focal_range(width / height), the principal point within principal_range() and distortion finite.
  void check(const std::string& source = "camera") const;
  /// What check() refuses first: the calibration file key at fault (fx, fy, cx, cy, width,
  /// height, k1, ...) and the message; nullopt for a valid camera.
  struct Problem {
    std::string key, message;
  };
  std::optional<Problem> problem() const;
  /// 2^15 px a side: above the widest area sensors (about 15000 px), and width * height (at
  /// most 2^30) still fits the int pixel indices used throughout.
  static constexpr int kMaxImageSide = 1 << 15;
  /// Focal lengths [px] whose field of view over `side` px is between 1 and 179 degrees:
  /// fov = 2 atan(side / (2 f)). A pinhole cannot see 180 degrees, and below 1 degree is a
  /// telescope, not a camera to walk rooms with.
  static std::pair<double, double> focal_range(int side);
  /// Principal point coordinate range over `side` px: the image extended by one image size on
  /// each side (lens shift and crops move it off-centre, never that far).
  static std::pair<double, double> principal_range(int side) { return {-1.0 * side, 2.0 * side}; }
  /// fy > 0 and no distortion: the model every later stage assumes.
  bool is_standard() const { return fy_ > 0 && dist_.is_zero(); }
  /// Same camera with the y axis flipped (fy -> -fy, p1 -> -p1, cy unchanged):
  /// project(F p) of the result equals project(p) of this camera, F = diag(1, -1, 1);
  /// pair it with poses conjugated by F.
  Camera flip_y_convention() const;
  /// Same camera with the distortion removed (what undistort() produces).
  Camera undistorted() const;
  /// Intrinsics scaled for an image resized by factor s (pyramids).
  Camera scaled(double s) const;

  /// Projects a camera-frame point; nullopt when z <= 0.
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p_cam) const;
  /// Point on the ray through pixel (u, v) at depth z (camera z coordinate).
  Eigen::Vector3d back_project(const Eigen::Vector2d& uv, double z) const;
  /// Ray through pixel with ray.z() == 1 (not unit length).
  Eigen::Vector3d ray(const Eigen::Vector2d& uv) const;
  bool in_image(const Eigen::Vector2d& uv, double border = 0) const;

  /// Normalised (x/z, y/z) <-> distorted normalised coordinates.
  Eigen::Vector2d distort(const Eigen::Vector2d& xn) const;
  Eigen::Vector2d undistort_point(const Eigen::Vector2d& xd) const;

 private:
  double fx_ = 0, fy_ = 0, cx_ = 0, cy_ = 0;
  int width_ = 0, height_ = 0;
  Distortion dist_;
};

}  // namespace popslam
