#include "popslam/pipeline/odometry_test_noise.h"

#include <cmath>
#include <cstdint>
#include <random>

namespace popslam {

namespace {
// Box-Muller on mt19937_64's output (specified by the standard, unlike
// std::normal_distribution), so the noise is the same with every library.
double gaussian(std::mt19937_64& rng) {
  const double u1 = (static_cast<double>(rng() >> 11) + 1.0) * 0x1.0p-53;  // (0, 1]: log is finite
  const double u2 = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}
}  // namespace

SE3 with_test_noise(const SE3& T_from_to, const OdometryTestNoise& opt, int keyframe, int measurement) {
  if (!opt.enabled()) return T_from_to;
  std::seed_seq seq{static_cast<std::uint32_t>(opt.seed), static_cast<std::uint32_t>(keyframe),
                    static_cast<std::uint32_t>(measurement)};
  std::mt19937_64 rng(seq);
  Eigen::Matrix<double, 6, 1> xi;
  for (int i = 0; i < 3; ++i) xi(i) = opt.translation_m * gaussian(rng);
  for (int i = 3; i < 6; ++i) xi(i) = opt.rotation_deg * M_PI / 180.0 * gaussian(rng);
  // Translation as drawn (not through exp's left Jacobian): the std is in metres.
  const SE3 R = SE3::exp(xi);
  return T_from_to * SE3(R.rotation(), Eigen::Vector3d(xi.head<3>()));
}

}  // namespace popslam
