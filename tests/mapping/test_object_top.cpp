#include <gtest/gtest.h>

#include <cmath>

#include "popslam/mapping/object_top.h"

using namespace popslam;

namespace {

// A face of a box: the vertical plane through the floor segment a-b, height
// h, normal n (horizontal, into the box: away from the camera that saw it,
// as the pop-up orients walls), its polygon grown by `grow` along the face
// on both sides (hulls of drifting observations over-grow).
Landmark face(int id, const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector3d& n, double h, int group,
              double grow = 0) {
  Landmark L;
  L.id = id;
  L.label = PlaneLabel::kWall;
  const Eigen::Vector2d d = (b - a).normalized();
  const Eigen::Vector3d A((a - grow * d).x(), (a - grow * d).y(), 0), B((b + grow * d).x(), (b + grow * d).y(), 0);
  // Stored with the opposite sign: the orientation comes from normal_hint.
  L.plane_world = Plane::from_point_normal(A, -n);
  L.normal_hint = n;
  L.polygon_world = {A, B, B + Eigen::Vector3d(0, 0, h), A + Eigen::Vector3d(0, 0, h)};
  L.top_height = h;
  L.top_group = group;
  return L;
}

// The box x in [1, 1.8], y in [2, 2.4], 0.56 m high: its four faces, hulls
// grown by `grow` along each face.
std::vector<Landmark> box(double grow) {
  return {face(0, {1, 2}, {1.8, 2}, {0, 1, 0}, 0.56, 7, grow), face(1, {1.8, 2}, {1.8, 2.4}, {-1, 0, 0}, 0.56, 7, grow),
          face(2, {1.8, 2.4}, {1, 2.4}, {0, -1, 0}, 0.56, 7, grow), face(3, {1, 2.4}, {1, 2}, {1, 0, 0}, 0.56, 7, grow)};
}

// A top's corners span exactly x0..x1, y0..y1 at its height.
void expect_extent(const ObjectTop& t, double x0, double x1, double y0, double y1) {
  double a0 = 1e9, a1 = -1e9, b0 = 1e9, b1 = -1e9;
  for (const Eigen::Vector3d& c : t.corners()) {
    a0 = std::min(a0, c.x()), a1 = std::max(a1, c.x()), b0 = std::min(b0, c.y()), b1 = std::max(b1, c.y());
    EXPECT_DOUBLE_EQ(c.z(), t.height);
  }
  EXPECT_NEAR(a0, x0, 1e-12);
  EXPECT_NEAR(a1, x1, 1e-12);
  EXPECT_NEAR(b0, y0, 1e-12);
  EXPECT_NEAR(b1, y1, 1e-12);
}

}  // namespace

// Four faces: the rectangle lies between the opposite faces' planes, not
// the over-grown hulls (exact up to rounding: the faces are axis-aligned).
TEST(ObjectTop, BoxTopLiesBetweenOppositeFaces) {
  const std::vector<ObjectTop> tops = object_tops(box(0.08));
  ASSERT_EQ(tops.size(), 1u);
  expect_extent(tops[0], 1.0, 1.8, 2.0, 2.4);
  EXPECT_DOUBLE_EQ(tops[0].height, 0.56);
}

// A corner alone (the front y = 2 and the side x = 1.8) gives no top: a
// folded panel seen from its ridge looks the same and has nothing behind.
// With the other side (x = 1) too, along x the object runs between the two
// sides and along y from the front to the sides' extent; the hulls grown
// past the corners (0.1 m) are cut along x.
TEST(ObjectTop, ThreeFacesBoundTheDepthByTheSidesExtent) {
  const std::vector<Landmark> b = box(0.1);
  EXPECT_TRUE(object_tops({b[0], b[1]}).empty());
  const std::vector<ObjectTop> tops = object_tops({b[0], b[1], b[3]});
  ASSERT_EQ(tops.size(), 1u);
  expect_extent(tops[0], 1.0, 1.8, 2.0, 2.5);
}

// Faces that enclose nothing. A zigzag panel (the synthetic room preset's,
// normals away from the camera at y < 3): its ridge alone is a corner, and
// with the next fold its two parallel faces stand 0.96 m apart on one side.
// Two low walls seen from between them face away from each other.
TEST(ObjectTop, FoldedPanelAndPassageAreNoObjects) {
  const Eigen::Vector3d na = Eigen::Vector3d(-0.6, 0.8, 0), nb(0.6, 0.8, 0);
  const std::vector<Landmark> zig = {face(0, {1.8, 3.3}, {2.6, 3.9}, na, 1.0, 4),
                                     face(1, {2.6, 3.9}, {3.4, 3.3}, nb, 1.0, 4),
                                     face(2, {3.4, 3.3}, {4.2, 3.9}, na, 1.0, 4)};
  EXPECT_TRUE(object_tops({zig[1], zig[2]}).empty());
  EXPECT_TRUE(object_tops(zig).empty());
  const std::vector<Landmark> passage = {face(0, {0, 0}, {0, 2}, {-1, 0, 0}, 0.7, 4),
                                         face(1, {1, 0}, {1, 2}, {1, 0, 0}, 0.7, 4),
                                         face(2, {0, 2.5}, {1, 2.5}, {0, 1, 0}, 0.7, 4)};
  EXPECT_TRUE(object_tops(passage).empty());
}

// One face mapped twice, 0.3 m apart (drift): the object's extent is not
// known, so no top; 5 cm apart (noise) it is one side.
TEST(ObjectTop, OneSideMappedTwiceApartGivesNoTop) {
  std::vector<Landmark> b = box(0.0);
  Landmark dup = face(4, {1, 2.3}, {1.8, 2.3}, {0, 1, 0}, 0.56, 7);
  b.push_back(dup);
  EXPECT_TRUE(object_tops(b).empty());
  b.back() = face(4, {1, 2.05}, {1.8, 2.05}, {0, 1, 0}, 0.56, 7);
  const std::vector<ObjectTop> tops = object_tops(b);
  ASSERT_EQ(tops.size(), 1u);
  expect_extent(tops[0], 1.0, 1.8, 2.025, 2.4);
}

// Faces mapped over drifting poses: hulls grown 0.3 m at each end make the
// 0.4 m sides 1.0 m long, 2.5 x the object they bound: no top. At 0.08 m
// (1.4 x) the top stands.
TEST(ObjectTop, FacesFarLongerThanTheObjectGiveNoTop) {
  EXPECT_TRUE(object_tops(box(0.3)).empty());
  EXPECT_EQ(object_tops(box(0.08)).size(), 1u);
}

// What bounds no depth makes no top: one face, two parallel faces, faces of
// different groups, walls without a top or a group.
TEST(ObjectTop, NeedsFacesOfTwoDirectionsInOneGroup) {
  std::vector<Landmark> b = box(0.0);
  EXPECT_TRUE(object_tops({b[0]}).empty());
  EXPECT_TRUE(object_tops({b[0], b[2]}).empty());
  Landmark other = b[1];
  other.top_group = 8;
  EXPECT_TRUE(object_tops({b[0], other}).empty());
  for (Landmark& L : b) L.top_group = -1;
  EXPECT_TRUE(object_tops(b).empty());
  b = box(0.0);
  for (Landmark& L : b) L.top_height = 0;
  EXPECT_TRUE(object_tops(b).empty());
  // Two groups: two tops, in group order (same input, same output).
  std::vector<Landmark> two = box(0.0);
  for (Landmark L : box(0.0)) {
    L.top_group = 3;
    L.top_height = 0.9;
    for (Eigen::Vector3d& X : L.polygon_world) X.x() += 3;
    L.plane_world = Plane::from_point_normal(L.polygon_world[0], L.plane_world.normal());
    two.push_back(L);
  }
  const std::vector<ObjectTop> tops = object_tops(two);
  ASSERT_EQ(tops.size(), 2u);
  EXPECT_DOUBLE_EQ(tops[0].height, 0.9);
  EXPECT_DOUBLE_EQ(tops[1].height, 0.56);
}

// A ray from a camera 1.1 m high: through the top it stops there; beside
// the box, from below the top, or going up it does not.
TEST(ObjectTop, RayMeetsTheTopFromAboveInsideOnly) {
  const std::vector<ObjectTop> tops = object_tops(box(0.08));
  ASSERT_EQ(tops.size(), 1u);
  const Eigen::Vector3d C(1.4, 0.5, 1.1);
  const Eigen::Vector3d to_top = Eigen::Vector3d(1.4, 2.2, 0.56) - C;
  const auto s = hit_object_top(tops, C, to_top);
  ASSERT_TRUE(s.has_value());
  EXPECT_NEAR(*s, 1.0, 1e-12);
  // The same direction scaled: the parameter scales back.
  EXPECT_NEAR(*hit_object_top(tops, C, 2.0 * to_top), 0.5, 1e-12);
  // Beside the box (x = 1.85 at the top's height), within the grown hulls.
  EXPECT_FALSE(hit_object_top(tops, C, Eigen::Vector3d(1.85, 2.2, 0.56) - C).has_value());
  // Over the top to the floor behind it: the ray meets z = 0.56 beyond y = 2.4.
  EXPECT_FALSE(hit_object_top(tops, C, Eigen::Vector3d(1.4, 2.6, 0.56) - C).has_value());
  EXPECT_FALSE(hit_object_top(tops, Eigen::Vector3d(1.4, 0.5, 0.3), Eigen::Vector3d(0, 1, 0.1)).has_value());
  EXPECT_FALSE(hit_object_top(tops, C, Eigen::Vector3d(0, 1, 0)).has_value());
  EXPECT_FALSE(hit_object_top({}, C, to_top).has_value());
}
