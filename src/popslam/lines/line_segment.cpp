#include "popslam/lines/line_segment.h"

#include <cmath>

namespace popslam {

double LineSegment::angle_deg() const {
  const Eigen::Vector2d d = p1 - p0;
  double a = std::atan2(d.y(), d.x()) * 180.0 / M_PI;  // (-180, 180]
  // A segment has no direction: fold to [-90, 90].
  if (a > 90.0) a -= 180.0;
  if (a < -90.0) a += 180.0;
  return a;
}

}  // namespace popslam
