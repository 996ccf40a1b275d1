#include "popslam/popup/synthetic_manhattan.h"

#include <cmath>
#include <random>

#include "popslam/popup/popup.h"

namespace popslam {

SyntheticManhattanFrame make_synthetic_manhattan_frame(const Camera& cam, const SyntheticManhattanOptions& opt) {
  std::mt19937 rng(opt.seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::normal_distribution<double> N(0.0, opt.noise_px);
  const double deg = M_PI / 180.0, s = opt.room_half_size, H = opt.room_height;
  SyntheticManhattanFrame f;
  f.T_world_cam = pose_from_roll_pitch_height((U(rng) * 20 - 10) * deg, (U(rng) * 40 - 20) * deg, 1.0 + 0.5 * U(rng),
                                              U(rng) * 2 * M_PI);
  f.T_world_cam.translation().x() = U(rng) * 2 - 1;
  f.T_world_cam.translation().y() = U(rng) * 2 - 1;
  const SE3 Tcw = f.T_world_cam.inverse();
  int kept = 0;
  for (int tries = 0; kept < opt.n_segments && tries < 200 * opt.n_segments; ++tries) {
    // A face of the box (4 walls, floor, ceiling) and a segment on it along
    // one of the face's two axes.
    const int face = static_cast<int>(U(rng) * 6) % 6;
    Eigen::Vector3d p(U(rng) * 2 * s - s, U(rng) * 2 * s - s, U(rng) * H);
    int fixed_axis;
    if (face < 4) {
      fixed_axis = face % 2;  // x = +-s or y = +-s
      p(fixed_axis) = face < 2 ? -s : s;
    } else {
      fixed_axis = 2;
      p.z() = face == 4 ? 0.0 : H;
    }
    int axis = static_cast<int>(U(rng) * 3) % 3;
    if (axis == fixed_axis) axis = (axis + 1) % 3;
    Eigen::Vector3d q = p;
    q(axis) += (U(rng) < 0.5 ? -1 : 1) * (0.3 + 1.7 * U(rng));
    const auto a = cam.project(Tcw * p), b = cam.project(Tcw * q);
    if (!a || !b || !cam.in_image(*a) || !cam.in_image(*b)) continue;
    LineSegment seg{*a + Eigen::Vector2d(N(rng), N(rng)), *b + Eigen::Vector2d(N(rng), N(rng))};
    if (seg.length() < 30) continue;
    f.segments.push_back(seg);
    ++kept;
  }
  const int n_out = static_cast<int>(std::lround(opt.outlier_fraction * kept));
  for (int i = 0; i < n_out; ++i) {
    const Eigen::Vector2d a(U(rng) * (cam.width() - 1), U(rng) * (cam.height() - 1));
    const double ang = U(rng) * M_PI, len = 30 + 70 * U(rng);
    f.segments.push_back(LineSegment{a, a + len * Eigen::Vector2d(std::cos(ang), std::sin(ang))});
  }
  return f;
}

}  // namespace popslam
