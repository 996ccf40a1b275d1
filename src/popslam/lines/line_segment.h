#pragma once
// A 2D image line segment in pixel coordinates (u = column, v = row).
#include <Eigen/Core>
#include <vector>

namespace popslam {

struct LineSegment {
  Eigen::Vector2d p0, p1;

  double length() const { return (p1 - p0).norm(); }
  /// Angle of p0->p1 from the image x axis, wrapped to [-90, 90] degrees.
  double angle_deg() const;
  /// Horizontal extent [min u, max u].
  double u_min() const { return std::min(p0.x(), p1.x()); }
  double u_max() const { return std::max(p0.x(), p1.x()); }
  /// The same segment with p0.x() <= p1.x().
  LineSegment left_to_right() const { return p0.x() <= p1.x() ? *this : LineSegment{p1, p0}; }
  /// Row of the segment's line at column u (not for vertical segments:
  /// p0.x() == p1.x() divides by zero; callers check).
  double row_at(double u) const { return p0.y() + (u - p0.x()) * (p1.y() - p0.y()) / (p1.x() - p0.x()); }
  /// The segment in the image turned upside down (row v -> last_row - v),
  /// p0 and p1 kept: how the ceiling is treated as a floor.
  LineSegment flipped_rows(double last_row) const {
    return {Eigen::Vector2d(p0.x(), last_row - p0.y()), Eigen::Vector2d(p1.x(), last_row - p1.y())};
  }
};

/// Angle between two segments' directions, in [0, 90] degrees.
double angle_between_deg(const LineSegment& a, const LineSegment& b);

using LineSegments = std::vector<LineSegment>;

}  // namespace popslam
