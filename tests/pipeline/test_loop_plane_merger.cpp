// The same-plane test of the loop's landmark merging (pipeline/loop_plane_merger.h)
// and LandmarkMap::merge, on constructed walls.
#include <gtest/gtest.h>

#include <cmath>

#include "popslam/core/error.h"
#include "popslam/mapping/landmark_map.h"
#include "popslam/pipeline/loop_plane_merger.h"

namespace popslam {
namespace {

// A wall x = x0 facing -x (a camera at x < x0), from y0 to y1, 2.5 m high.
Landmark wall(int id, double x0, double y0, double y1, double yaw_deg = 0) {
  Landmark L;
  L.id = id;
  L.label = PlaneLabel::kWall;
  const double c = std::cos(yaw_deg * M_PI / 180), s = std::sin(yaw_deg * M_PI / 180);
  const Eigen::Vector3d n(-c, -s, 0);
  L.plane_world = Plane(n, x0 * c);  // n . (x0, 0, 0) + d = 0
  L.normal_hint = n;
  for (const auto& [y, z] : {std::pair{y0, 0.0}, {y1, 0.0}, {y1, 2.5}, {y0, 2.5}})
    L.polygon_world.push_back(project_onto(L.plane_world, Eigen::Vector3d(x0, y, z)));
  return L;
}

TEST(LoopPlaneMerger, SamePlaneNeedsNormalOffsetAndOverlap) {
  const PlaneMergeOptions opt;  // 3 deg, 0.05 m, extents touching
  const Landmark a = wall(0, 2.0, 0.0, 4.0);
  EXPECT_TRUE(same_plane(a, wall(1, 2.03, 3.0, 6.0), opt));        // 3 cm off, 1 m overlap
  // 1 deg about the point (2, 0): the centres 1 m / 2 m along are 1.7 / 3.5 cm off the other plane.
  EXPECT_TRUE(same_plane(a, wall(1, 2.0, 0.5, 1.5, 1.0), opt));
  EXPECT_FALSE(same_plane(a, wall(1, 2.0, 0.5, 1.5, 5.0), opt));   // 5 deg
  EXPECT_FALSE(same_plane(a, wall(1, 2.08, 3.0, 6.0), opt));       // 8 cm off
  EXPECT_FALSE(same_plane(a, wall(1, 2.0, 4.5, 6.0), opt));        // a 0.5 m gap along the wall
  Landmark flipped = wall(1, 2.0, 1.0, 3.0);
  flipped.normal_hint = -flipped.normal_hint;  // the other face of a thin wall: seen from the other side
  EXPECT_FALSE(same_plane(a, flipped, opt));
  Landmark other = wall(1, 2.0, 1.0, 3.0);
  other.label = PlaneLabel::kCeiling;
  EXPECT_FALSE(same_plane(a, other, opt));
  Landmark ga = a, gb = wall(1, 2.0, 1.0, 3.0);
  ga.label = gb.label = PlaneLabel::kGround;  // the map's one ground landmark: never merged
  EXPECT_FALSE(same_plane(ga, gb, opt));
  EXPECT_FALSE(same_plane(a, a, opt));  // one landmark
  Landmark merged = wall(1, 2.0, 1.0, 3.0);
  merged.merged_into = 5;
  EXPECT_FALSE(same_plane(a, merged, opt));
}

TEST(LoopPlaneMerger, MinOverlapAsksForMore) {
  PlaneMergeOptions opt;
  opt.min_overlap = 2.0;
  const Landmark a = wall(0, 2.0, 0.0, 4.0);
  EXPECT_FALSE(same_plane(a, wall(1, 2.0, 3.0, 6.0), opt));  // 1 m along the wall
  EXPECT_TRUE(same_plane(a, wall(1, 2.0, 1.0, 6.0), opt));   // 3 m along, 2.5 m up
}

TEST(LoopPlaneMerger, LandmarkMapMergeJoinsExtentsAndObservations) {
  LandmarkMap map;
  const Landmark a = wall(0, 2.0, 0.0, 4.0), b = wall(1, 2.0, 3.0, 6.0), c = wall(2, 2.0, 5.0, 8.0);
  map.add(a.label, a.plane_world, a.polygon_world, 0);
  map.add(b.label, b.plane_world, b.polygon_world, 40);
  map.add(c.label, c.plane_world, c.polygon_world, 45);
  map.observe(1, b.polygon_world, 41);
  map.merge(1, 2);  // c into b, then b into a: c must point at a, not at b
  map.merge(0, 1);
  const Landmark& m = map.at(0);
  EXPECT_EQ(m.observations, 4);
  EXPECT_EQ(m.first_seen, 0);
  EXPECT_EQ(m.last_seen, 45);
  EXPECT_EQ(map.at(1).merged_into, 0);
  EXPECT_EQ(map.at(2).merged_into, 0);
  EXPECT_TRUE(map.at(1).polygon_world.empty());
  double ymax = -1;
  for (const Eigen::Vector3d& X : m.polygon_world) ymax = std::max(ymax, X.y());
  EXPECT_NEAR(ymax, 8.0, 1e-9);  // the union reaches c's end
  EXPECT_THROW(map.merge(1, 0), Error);
}

}  // namespace
}  // namespace popslam
