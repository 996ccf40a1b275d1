#include "popslam/lines/line_segment.h"

#include <algorithm>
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

double angle_between_deg(const LineSegment& a, const LineSegment& b) {
  const double d = std::abs(a.angle_deg() - b.angle_deg());
  return std::min(d, 180.0 - d);
}

}  // namespace popslam
