#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "popslam/core/error.h"
#include "popslam/geometry/camera.h"

namespace popslam {

// TUM RGB-D freiburg1 intrinsics and distortion (strong k3), and a pinhole.
Camera tum_fr1() { return Camera(517.3, 516.5, 318.6, 255.3, 640, 480, {0.2624, -0.9531, -0.0054, 0.0026, 1.1633}); }
Camera pinhole() { return Camera(525.0, 525.0, 319.5, 239.5, 640, 480); }
Camera barrel() { return Camera(300.0, 310.0, 160.0, 120.0, 320, 240, {-0.3, 0.1, 0.001, -0.002, 0.0}); }

// Points in front of the camera whose pixels fall in the image.
std::vector<Eigen::Vector3d> sample_points(const Camera& cam, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, cam.width() - 1), v(0, cam.height() - 1), z(0.3, 20.0);
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < n; ++i) out.push_back(cam.back_project(Eigen::Vector2d(u(rng), v(rng)), z(rng)));
  return out;
}

TEST(Camera, ProjectBackProjectRoundTrip) {
  for (const Camera& cam : {pinhole(), tum_fr1(), barrel()}) {
    std::mt19937 rng(31);
    std::uniform_real_distribution<double> u(0, cam.width() - 1), v(0, cam.height() - 1), z(0.3, 20.0);
    for (int i = 0; i < 200; ++i) {
      const Eigen::Vector2d uv(u(rng), v(rng));
      const double depth = z(rng);
      const Eigen::Vector3d p = cam.back_project(uv, depth);
      EXPECT_NEAR(p.z(), depth, 1e-12);
      const auto back = cam.project(p);
      ASSERT_TRUE(back.has_value());
      // 1e-8 px: undistort_point stops at |residual| < 1e-12 in normalised units.
      EXPECT_LT((*back - uv).norm(), 1e-8);
      const Eigen::Vector3d r = cam.ray(uv);
      EXPECT_EQ(r.z(), 1.0);
      EXPECT_LT((r * depth - p).norm(), 1e-12);
    }
  }
}

TEST(Camera, PinholeProjectionValues) {
  const Camera cam = pinhole();
  const auto uv = cam.project(Eigen::Vector3d(1.0, -0.5, 2.0));
  ASSERT_TRUE(uv.has_value());
  EXPECT_NEAR(uv->x(), 525.0 * 0.5 + 319.5, 1e-12);
  EXPECT_NEAR(uv->y(), 525.0 * -0.25 + 239.5, 1e-12);
  EXPECT_FALSE(cam.project(Eigen::Vector3d(1, 1, 0)).has_value());
  EXPECT_FALSE(cam.project(Eigen::Vector3d(1, 1, -1)).has_value());
  EXPECT_LT((cam.K() * cam.K_inv() - Eigen::Matrix3d::Identity()).norm(), 1e-15);
}

TEST(Camera, UndistortPointInvertsDistort) {
  for (const Camera& cam : {tum_fr1(), barrel()}) {
    // Normalised coordinates over the whole image and a bit beyond.
    for (double x = -0.8; x <= 0.8; x += 0.05)
      for (double y = -0.6; y <= 0.6; y += 0.05) {
        const Eigen::Vector2d xn(x, y);
        EXPECT_LT((cam.undistort_point(cam.distort(xn)) - xn).norm(), 1e-10) << x << " " << y;
      }
  }
  EXPECT_EQ(pinhole().distort(Eigen::Vector2d(0.3, 0.2)), Eigen::Vector2d(0.3, 0.2));
}

// ICL-NUIM style fy < 0: the flipped camera sees F p where this one sees p.
TEST(Camera, NegativeFyMatchesFlippedConvention) {
  const Camera base = barrel();
  const Camera neg(base.fx(), -base.fy(), base.cx(), base.cy(), base.width(), base.height(), base.distortion());
  EXPECT_NO_THROW(neg.check());
  EXPECT_FALSE(neg.is_standard());
  const Camera flipped = neg.flip_y_convention();
  EXPECT_GT(flipped.fy(), 0.0);
  const Eigen::Matrix3d F = Eigen::Vector3d(1, -1, 1).asDiagonal();
  for (const Camera& c : {neg, Camera(481.2, -480.0, 319.5, 239.5, 640, 480)}) {
    const Camera f = c.flip_y_convention();
    for (const Eigen::Vector3d& p : sample_points(c, 100, 32)) {
      const auto a = c.project(p), b = f.project(F * p);
      ASSERT_TRUE(a && b);
      EXPECT_LT((*a - *b).norm(), 1e-9);
      const Eigen::Vector2d uv = *a;
      EXPECT_LT((f.ray(uv) - F * c.ray(uv)).norm(), 1e-10);
    }
  }
  EXPECT_EQ(flipped.flip_y_convention().fy(), neg.fy());
  EXPECT_EQ(flipped.flip_y_convention().distortion().p1, neg.distortion().p1);
}

TEST(Camera, CheckRejectsBadIntrinsics) {
  EXPECT_NO_THROW(pinhole().check());
  EXPECT_NO_THROW(tum_fr1().check());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Camera bad[] = {
      Camera(0, 525, 319.5, 239.5, 640, 480),   Camera(525, 0, 319.5, 239.5, 640, 480),
      Camera(525, 525, 319.5, 239.5, 0, 480),   Camera(525, 525, 319.5, 239.5, 640, 0),
      Camera(525, 525, 319.5, 239.5, -640, 480), Camera(nan, 525, 319.5, 239.5, 640, 480),
      Camera(-525, 525, 319.5, 239.5, 640, 480), Camera(525, 525, nan, 239.5, 640, 480),
      Camera(525, 525, 319.5, 239.5, 640, 480, {nan, 0, 0, 0, 0}),
  };
  for (const Camera& c : bad) {
    try {
      c.check("calib.yaml");
      ADD_FAILURE() << "accepted fx=" << c.fx() << " fy=" << c.fy() << " size " << c.width() << "x" << c.height();
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "calib.yaml");
    }
  }
}

TEST(Camera, ScaledKeepsPixelCentres) {
  const Camera cam = pinhole(), half = cam.scaled(0.5);
  EXPECT_EQ(half.width(), 320);
  EXPECT_EQ(half.height(), 240);
  for (const Eigen::Vector3d& p : sample_points(cam, 20, 33)) {
    const Eigen::Vector2d a = *cam.project(p), b = *half.project(p);
    // Pixel centres at integers: u' = (u + 0.5) s - 0.5.
    EXPECT_LT(((a.array() + 0.5) * 0.5 - 0.5 - b.array()).matrix().norm(), 1e-12);
  }
}

TEST(Camera, InImageBorders) {
  const Camera cam = pinhole();
  EXPECT_TRUE(cam.in_image(Eigen::Vector2d(0, 0)));
  EXPECT_TRUE(cam.in_image(Eigen::Vector2d(639.4, 479.4)));
  EXPECT_FALSE(cam.in_image(Eigen::Vector2d(639.6, 10)));
  EXPECT_FALSE(cam.in_image(Eigen::Vector2d(-0.6, 10)));
  EXPECT_FALSE(cam.in_image(Eigen::Vector2d(5, 5), 10));
  EXPECT_EQ(tum_fr1().undistorted().distortion().is_zero(), true);
}


// check() bounds (see Camera::focal_range): the field of view over a side is 2 atan(side / (2 f)).
TEST(Camera, FocalRangeIsOneTo179Degrees) {
  const double pi = 3.14159265358979323846;
  for (int side : {5, 17, 480, 640, Camera::kMaxImageSide}) {
    const auto [lo, hi] = Camera::focal_range(side);
    EXPECT_NEAR(2 * std::atan(side / (2 * lo)) * 180 / pi, 179.0, 1e-9) << side;
    EXPECT_NEAR(2 * std::atan(side / (2 * hi)) * 180 / pi, 1.0, 1e-9) << side;
  }
  // 1 % inside either bound is kept, 1 % outside refused, for fx and (by magnitude) fy.
  const auto [lo, hi] = Camera::focal_range(640);
  EXPECT_NO_THROW(Camera(lo * 1.01, 500, 319.5, 239.5, 640, 480).check());
  EXPECT_NO_THROW(Camera(hi * 0.99, -500, 319.5, 239.5, 640, 480).check());
  EXPECT_THROW(Camera(lo * 0.99, 500, 319.5, 239.5, 640, 480).check(), InputError);
  EXPECT_THROW(Camera(hi * 1.01, 500, 319.5, 239.5, 640, 480).check(), InputError);
  const auto [ylo, yhi] = Camera::focal_range(480);
  EXPECT_THROW(Camera(500, -ylo * 0.99, 319.5, 239.5, 640, 480).check(), InputError);
  EXPECT_THROW(Camera(500, yhi * 1.01, 319.5, 239.5, 640, 480).check(), InputError);
}

TEST(Camera, PrincipalPointWithinTheImageExtendedByItsSize) {
  EXPECT_NO_THROW(Camera(500, 500, -640, 960, 640, 480).check());
  EXPECT_NO_THROW(Camera(500, 500, 1280, -480, 640, 480).check());
  for (const Camera& c : {Camera(500, 500, -640.5, 240, 640, 480), Camera(500, 500, 1280.5, 240, 640, 480),
                          Camera(500, 500, 320, -480.5, 640, 480), Camera(500, 500, 320, 960.5, 640, 480),
                          Camera(500, 500, -5000, 240, 640, 480)}) {
    const auto p = c.problem();
    ASSERT_TRUE(p) << c.cx() << " " << c.cy();
    EXPECT_EQ(p->key, c.cx() != 320 ? "cx" : "cy");
  }
  const auto big = Camera(500, 500, 320, 240, Camera::kMaxImageSide + 1, 480).problem();
  ASSERT_TRUE(big);
  EXPECT_EQ(big->message, "camera width 32769 px is too large (at most 32768)");
}

}  // namespace popslam
