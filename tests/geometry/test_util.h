#pragma once
// Seeded random samples shared by the geometry tests.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <random>

namespace popslam::test {

inline Eigen::Vector3d random_unit(std::mt19937& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Vector3d v;
  do v = Eigen::Vector3d(g(rng), g(rng), g(rng));
  while (v.norm() < 1e-3);
  return v.normalized();
}

/// Rotation vector with a uniformly random axis and the given angle.
inline Eigen::Vector3d rotvec(std::mt19937& rng, double angle) { return angle * random_unit(rng); }

inline Eigen::Vector3d random_vec3(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return Eigen::Vector3d(u(rng), u(rng), u(rng));
}

/// Angles that exercise every branch of exp/log: zero, tiny (series),
/// moderate, near pi, exactly pi.
inline const double kTestAngles[] = {0.0, 1e-12, 1e-7, 1e-4, 0.1, 1.0, 2.5, M_PI - 1e-3, M_PI - 1e-7, M_PI};

}  // namespace popslam::test
