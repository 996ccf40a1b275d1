// Downstream use of the installed popslam: header-only geometry (SE3, Plane),
// compiled library code (Camera in popslam_geometry, InputError in
// popslam_core) and OpenCV through undistort_image. Prints
// "popslam downstream OK" and returns 0 only if every value checks out.
#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>

#include "popslam/core/error.h"
#include "popslam/geometry/camera.h"
#include "popslam/geometry/plane.h"
#include "popslam/geometry/se3.h"
#include "popslam/geometry/undistort.h"

int main() {
  using namespace popslam;
  int failures = 0;
  auto expect = [&](bool ok, const char* what) {
    if (!ok) {
      std::printf("FAILED: %s\n", what);
      ++failures;
    }
  };

  // Camera 1.5 m above the floor (z = 0), looking along world +y.
  const Eigen::Matrix3d R_world_cam = (Eigen::Matrix3d() << 1, 0, 0, 0, 0, 1, 0, -1, 0).finished();
  const SE3 T_world_cam(R_world_cam, Eigen::Vector3d(0.5, -2.0, 1.5));
  const Plane floor_world(Eigen::Vector3d(0, 0, 1), 0.0);
  const Plane floor_cam = floor_world.transformed_to(T_world_cam);
  const double height = floor_cam.signed_distance(Eigen::Vector3d::Zero());
  expect(std::abs(height - 1.5) < 1e-12, "camera height above the floor");
  // Floor normal (world up) is -y in the camera frame (y down).
  expect((floor_cam.normal() - Eigen::Vector3d(0, -1, 0)).norm() < 1e-12, "floor normal in the camera");
  expect((SE3::exp(T_world_cam.log()).matrix() - T_world_cam.matrix()).norm() < 1e-12, "SE3 exp(log)");

  // A floor point seen by the camera projects and back-projects consistently.
  const Camera cam(525.0, 525.0, 319.5, 239.5, 640, 480);
  cam.check("downstream");
  const Eigen::Vector3d p_cam = T_world_cam.inverse() * Eigen::Vector3d(0.5, 2.0, 0.0);
  const auto uv = cam.project(p_cam);
  expect(uv.has_value() && (cam.back_project(*uv, p_cam.z()) - p_cam).norm() < 1e-9, "camera round trip");

  bool threw = false;
  try {
    Camera(0.0, 525.0, 319.5, 239.5, 640, 480).check("bad.yaml");
  } catch (const InputError& e) {
    threw = e.file() == "bad.yaml";
  }
  expect(threw, "InputError from Camera::check");

  const cv::Mat img(480, 640, CV_8UC1, cv::Scalar(7));
  expect(cv::norm(undistort_image(img, cam), img, cv::NORM_INF) == 0.0, "undistort_image without distortion");

  if (failures) return 1;
  std::printf("popslam downstream OK: camera height above floor %.6f m, floor pixel (%.2f, %.2f)\n", height,
              uv->x(), uv->y());
  return 0;
}
