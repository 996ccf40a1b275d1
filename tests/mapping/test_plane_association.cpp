#include <gtest/gtest.h>

#include <cmath>

#include "popslam/core/error.h"
#include "popslam/mapping/plane_association.h"

using namespace popslam;

namespace {

// A vertical wall through the floor segment a-b (height 2.5 m), normal given.
PlaneObservation wall(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector3d& n) {
  PlaneObservation o;
  o.label = PlaneLabel::kWall;
  const Eigen::Vector3d A(a.x(), a.y(), 0), B(b.x(), b.y(), 0);
  o.plane_world = Plane::from_point_normal(A, n);
  o.polygon_world = {A, B, B + Eigen::Vector3d(0, 0, 2.5), A + Eigen::Vector3d(0, 0, 2.5)};
  return o;
}

PlaneObservation ground() {
  PlaneObservation o;
  o.label = PlaneLabel::kGround;
  o.plane_world = Plane(Eigen::Vector3d(0, 0, -1), 0.0);
  o.polygon_world = {{-1, 0, 0}, {1, 0, 0}, {1, 2, 0}, {-1, 2, 0}};
  return o;
}

Eigen::Vector3d rotz(const Eigen::Vector3d& v, double deg) {
  return Eigen::AngleAxisd(deg * M_PI / 180, Eigen::Vector3d::UnitZ()) * v;
}

}  // namespace

TEST(ConvexHull, SquareWithInteriorPoint) {
  const auto h = convex_hull({{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0.5, 0.5}, {0.5, 0}});
  ASSERT_EQ(h.size(), 4u);  // interior and collinear points are dropped
}

TEST(LandmarkMap, AccumulatesExtentAndCounts) {
  LandmarkMap map;
  const auto w1 = wall({0, 3}, {2, 3}, {0, 1, 0});
  const int id = map.add(w1.label, w1.plane_world, w1.polygon_world, 0);
  EXPECT_EQ(id, 0);
  EXPECT_EQ(map.ground_id(), -1);
  const auto w2 = wall({1.5, 3}, {4, 3}, {0, 1, 0});
  map.observe(id, w2.polygon_world, 3);
  const Landmark& L = map.at(id);
  EXPECT_EQ(L.observations, 2);
  EXPECT_EQ(L.last_seen, 3);
  // The union of [0, 2] and [1.5, 4] along x is [0, 4]: a 4 x 2.5 rectangle.
  double xmin = 1e9, xmax = -1e9;
  for (const auto& p : L.polygon_world) {
    xmin = std::min(xmin, p.x());
    xmax = std::max(xmax, p.x());
    EXPECT_NEAR(p.y(), 3.0, 1e-12);  // on the plane
  }
  EXPECT_NEAR(xmin, 0.0, 1e-12);
  EXPECT_NEAR(xmax, 4.0, 1e-12);
  EXPECT_EQ(L.polygon_world.size(), 4u);
}

TEST(LandmarkMap, SetPlaneKeepsSignAndReprojects) {
  LandmarkMap map;
  const auto w = wall({0, 3}, {2, 3}, {0, 1, 0});
  const int id = map.add(w.label, w.plane_world, w.polygon_world, 0);
  // The optimiser may return -pi: the stored normal keeps the first sign.
  map.set_plane(id, Plane(Eigen::Vector3d(0, -1, 0), 3.1));
  EXPECT_NEAR(map.at(id).plane_world.normal().y(), 1.0, 1e-12);
  for (const auto& p : map.at(id).polygon_world) EXPECT_NEAR(p.y(), 3.1, 1e-12);
  // NaN planes are ignored, never stored.
  map.set_plane(id, Plane(Eigen::Vector4d(NAN, 0, 0, 1)));
  EXPECT_TRUE(map.at(id).plane_world.coeffs().allFinite());
}

TEST(PlaneAssociation, MetricsOfARotatedShiftedWall) {
  LandmarkMap map;
  const auto w = wall({0, 3}, {2, 3}, {0, 1, 0});
  map.add(w.label, w.plane_world, w.polygon_world, 0);
  // Same wall rotated 10 deg about its centre and 0.3 m further away.
  auto m = wall({0, 3.3}, {2, 3.3}, rotz({0, 1, 0}, 10));
  m.plane_world = Plane::from_point_normal(Eigen::Vector3d(1, 3.3, 0), rotz({0, 1, 0}, 10));
  AssociationOptions opt;  // the former wide gates, so that 10 deg is inside
  opt.max_angle_deg = 35;
  opt.max_distance = 2.0;
  const auto r = match_plane(m, map.at(0), opt);
  ASSERT_TRUE(r.has_value());
  EXPECT_NEAR(r->angle_deg, 10.0, 1e-9);
  // centroid (1, 3.3, 1.25) lies 0.3 m from y = 3.
  EXPECT_NEAR(r->distance, 0.3, 1e-12);
  EXPECT_NEAR(r->overlap, 1.0, 1e-12);
  EXPECT_NEAR(r->score, 3.0 * 10 / 35 + 0.25 * 0.3, 1e-9);
}

TEST(PlaneAssociation, ThresholdsPrune) {
  LandmarkMap map;
  const auto w = wall({0, 3}, {2, 3}, {0, 1, 0});
  map.add(w.label, w.plane_world, w.polygon_world, 0);
  AssociationOptions opt;
  // Default gates 10 deg / 0.7 m: 8 deg passes, 12 deg does not (a box face
  // 34 deg off a wall was merged on TUM cabinet with the former 35 deg).
  EXPECT_TRUE(match_plane(wall({0, 3}, {2, 3}, rotz({0, 1, 0}, 8)), map.at(0), opt).has_value());
  EXPECT_FALSE(match_plane(wall({0, 3}, {2, 3}, rotz({0, 1, 0}, 12)), map.at(0), opt).has_value());
  // Parallel walls 0.5 m apart match, 0.9 m apart do not.
  EXPECT_TRUE(match_plane(wall({0, 3.5}, {2, 3.5}, {0, 1, 0}), map.at(0), opt).has_value());
  EXPECT_FALSE(match_plane(wall({0, 3.9}, {2, 3.9}, {0, 1, 0}), map.at(0), opt).has_value());
  // Opposite normal (the other side of a corridor faces the other way).
  EXPECT_FALSE(match_plane(wall({0, 3}, {2, 3}, {0, -1, 0}), map.at(0), opt).has_value());
  // 2.5 m away.
  EXPECT_FALSE(match_plane(wall({0, 5.5}, {2, 5.5}, {0, 1, 0}), map.at(0), opt).has_value());
  // Collinear but 3 m further along the wall: gap 1 m < 1.5 m passes, 2 m does not.
  EXPECT_TRUE(match_plane(wall({3, 3}, {4, 3}, {0, 1, 0}), map.at(0), opt).has_value());
  EXPECT_FALSE(match_plane(wall({4, 3}, {5, 3}, {0, 1, 0}), map.at(0), opt).has_value());
  // Label mismatch never matches.
  EXPECT_FALSE(match_plane(ground(), map.at(0), opt).has_value());
}

TEST(PlaneAssociation, OneMeasurementPerLandmarkAndNewOnes) {
  LandmarkMap map;
  const auto g = ground();
  map.add(g.label, g.plane_world, g.polygon_world, 0);                            // 0
  const auto a = wall({0, 3}, {2, 3}, {0, 1, 0});
  map.add(a.label, a.plane_world, a.polygon_world, 0);                            // 1
  const auto b = wall({3, 0}, {3, 2}, {1, 0, 0});
  map.add(b.label, b.plane_world, b.polygon_world, 0);                            // 2
  // Two measurements of landmark 1 (the closer one wins), one of 2, one new,
  // one ground.
  std::vector<PlaneObservation> ms = {wall({0, 3.4}, {2, 3.4}, {0, 1, 0}), wall({0, 3.05}, {2, 3.05}, {0, 1, 0}),
                                      wall({3.1, 0}, {3.1, 2}, {1, 0, 0}), wall({0, -3}, {2, -3}, {0, -1, 0}),
                                      ground()};
  const auto out = associate_planes(ms, map, 1, AssociationOptions{});
  ASSERT_EQ(out.size(), 5u);
  EXPECT_EQ(out[0], -1);
  EXPECT_EQ(out[1], 1);
  EXPECT_EQ(out[2], 2);
  EXPECT_EQ(out[3], -1);
  EXPECT_EQ(out[4], 0);
  // Landmarks older than max_age are not candidates.
  AssociationOptions young;
  young.max_age = 2;
  const auto out2 = associate_planes(ms, map, 5, young);
  for (int id : out2) EXPECT_EQ(id, -1);
}

TEST(AssociationOptions, CheckRejectsBadValues) {
  AssociationOptions o;
  EXPECT_NO_THROW(o.check());
  o.max_angle_deg = 0;
  EXPECT_THROW(o.check(), Error);
}
