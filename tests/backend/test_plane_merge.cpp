// PlaneGraph::merge_planes on a constructed graph: every measurement of the
// dropped landmark moves to the kept one, and a pose that measured both keeps
// one measurement of the merged plane, not two (no double counting).
#include <gtest/gtest.h>

#include "popslam/backend/plane_graph.h"

namespace popslam {
namespace {

// Measurements of plane `id` (after merges) among a pose's plane measurements.
int measurements_of(const PlaneGraph& g, PoseId pose, PlaneId id) {
  int n = 0;
  for (FactorId f : g.measurements_of_pose(pose)) n += g.measurement(f).plane == g.resolve(id);
  return n;
}

TEST(PlaneMerge, EachPoseMeasuresTheMergedPlaneOnce) {
  PlaneGraph g;
  // Three cameras along a corridor looking down +x; one wall y = 1 seen by
  // all, as two landmarks (a loop's two ends): pose 0 measured a, pose 2 b,
  // pose 1 both (association missed the old one, then made a new one).
  const Plane wall(Eigen::Vector3d(0, -1, 0), 1.0);
  std::vector<PoseId> poses;
  for (int k = 0; k < 3; ++k) {
    const SE3 T(Eigen::Matrix3d(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ())),
                Eigen::Vector3d(1.0 * k, 0, 1));
    poses.push_back(g.add_pose(T, k));
    g.add_pose_prior(poses.back(), T, Matrix6d::Identity() * 1e3);
  }
  const PlaneId a = g.add_plane(wall, PlaneLabel::kWall);
  const PlaneId b = g.add_plane(Plane(Eigen::Vector3d(0, -1, 0), 1.05), PlaneLabel::kWall);  // 5 cm off
  auto measure = [&](PoseId p, PlaneId id) {
    g.add_plane_measurement(p, id, wall.transformed_to(g.pose(p)), 2.0);
  };
  measure(poses[0], a);
  measure(poses[1], a);
  measure(poses[1], b);
  measure(poses[2], b);
  ASSERT_EQ(g.stats().plane_factors, 4);

  EXPECT_EQ(g.merge_planes(a, b), 1);  // pose 1's measurement of b: a double
  EXPECT_EQ(g.resolve(b), a);
  EXPECT_FALSE(g.is_alive(b));
  const GraphStats st = g.stats();
  EXPECT_EQ(st.plane_factors, 3);
  EXPECT_EQ(st.planes, 1);
  EXPECT_EQ(st.merged_planes, 1);
  for (PoseId p : poses) EXPECT_EQ(measurements_of(g, p, a), 1) << "pose " << p;
  // Merging again changes nothing.
  EXPECT_EQ(g.merge_planes(a, b), 0);
  EXPECT_EQ(g.stats().plane_factors, 3);

  // Exact measurements from fixed poses: the merged landmark solves to the
  // wall (the batch's relative cost tolerance 1e-8 leaves ~1e-6 in the plane).
  ASSERT_TRUE(g.optimize_batch().ok);
  EXPECT_LT(g.plane(b).error(wall).norm(), 1e-5);
}

TEST(PlaneMerge, KeepsMeasurementsOfPosesThatSawOnlyTheDroppedPlane) {
  PlaneGraph g;
  const Plane wall(Eigen::Vector3d(1, 0, 0), -2.0);
  const PoseId p0 = g.add_pose(SE3(), 0), p1 = g.add_pose(SE3(), 1);
  const PlaneId a = g.add_plane(wall, PlaneLabel::kWall), b = g.add_plane(wall, PlaneLabel::kWall);
  g.add_plane_measurement(p0, a, wall, 2.0);
  g.add_plane_measurement(p1, b, wall, 2.0);
  EXPECT_EQ(g.merge_planes(a, b), 0);
  EXPECT_EQ(g.stats().plane_factors, 2);
  EXPECT_EQ(measurements_of(g, p0, a), 1);
  EXPECT_EQ(measurements_of(g, p1, a), 1);
}

}  // namespace
}  // namespace popslam
