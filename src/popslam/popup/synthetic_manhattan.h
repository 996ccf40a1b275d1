#pragma once
// Synthetic Manhattan scenes for testing and measuring the vanishing-point
// rotation estimator: line segments on the faces of a box room along the
// world axes, projected with pixel noise, plus random outlier segments.
#include <cstdint>

#include "popslam/geometry/camera.h"
#include "popslam/geometry/se3.h"
#include "popslam/lines/line_segment.h"

namespace popslam {

struct SyntheticManhattanOptions {
  double room_half_size = 4.0;  // room is [-s, s]^2 x [0, room_height] [m]
  double room_height = 3.0;     // [m]
  int n_segments = 120;         // inlier segments kept (visible in the image)
  double outlier_fraction = 0.1;  // extra random segments, as a fraction of n_segments
  double noise_px = 0.5;        // Gaussian endpoint noise [px]
  std::uint32_t seed = 1;
};

/// A random camera pose inside the room (height 1-1.5 m, yaw uniform,
/// pitch in [-20, 20] deg, roll in [-10, 10] deg) and the segments it sees.
struct SyntheticManhattanFrame {
  SE3 T_world_cam;
  LineSegments segments;
};
SyntheticManhattanFrame make_synthetic_manhattan_frame(const Camera& cam, const SyntheticManhattanOptions& opt);

}  // namespace popslam
