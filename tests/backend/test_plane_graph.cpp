// PlaneGraph on synthetic corridors: recovery with an end wall, bounded drift
// and the under-constrained count without it, merges, re-measurement.
#include <gtest/gtest.h>

#include <cmath>

#include "popslam/backend/corridor_sim.h"
#include "popslam/backend/plane_graph.h"
#include "popslam/core/error.h"

namespace popslam {
namespace {

struct Errors {
  double max_trans = 0, max_rot_deg = 0, max_along = 0;
};

Errors pose_errors(const PlaneGraph& g, const CorridorData& d) {
  Errors e;
  for (int k = 0; k < g.num_poses(); ++k) {
    const SE3 D = d.true_poses[k].inverse() * g.pose(k);
    const Eigen::Vector3d dt = g.pose(k).translation() - d.true_poses[k].translation();
    e.max_trans = std::max(e.max_trans, dt.norm());
    e.max_along = std::max(e.max_along, std::abs(dt.y()));
    e.max_rot_deg = std::max(e.max_rot_deg, so3_log<double>(D.quaternion()).norm() * 180 / M_PI);
  }
  return e;
}

Errors dead_reckoning_errors(const CorridorData& d) {
  Errors e;
  SE3 T = d.true_poses[0];
  for (size_t k = 0; k < d.true_poses.size(); ++k) {
    if (k > 0) T = T * d.odometry[k];
    const Eigen::Vector3d dt = T.translation() - d.true_poses[k].translation();
    e.max_trans = std::max(e.max_trans, dt.norm());
    e.max_along = std::max(e.max_along, std::abs(dt.y()));
  }
  return e;
}

bool all_finite(const PlaneGraph& g) {
  for (int k = 0; k < g.num_poses(); ++k)
    for (int i = 0; i < 7; ++i)
      if (!std::isfinite(g.pose(k).data()[i])) return false;
  for (int j = 0; j < g.num_planes(); ++j)
    if (!g.plane(j).coeffs().allFinite()) return false;
  return true;
}

// Exact plane measurements, and the graph told so: 5 mm / 0.1 deg plane
// sigmas, no growth with distance.
PlaneNoiseOptions tight_noise() {
  PlaneNoiseOptions n;
  n.angle0_deg = 0.1;
  n.angle_per_m_deg = 0;
  n.offset0 = 0.005;
  n.offset_per_m2 = 0;
  return n;
}

TEST(PlaneGraph, CorridorWithEndWallRecoversPoses) {
  CorridorOptions co;
  co.keyframes = 60;
  const PlaneNoiseOptions noise = tight_noise();
  const CorridorData d = make_corridor(co, noise);
  PlaneGraph g;
  feed_corridor(d, co, noise, g, /*incremental=*/true);
  const Errors inc = pose_errors(g, d);
  const SolveSummary s = g.optimize_batch();
  ASSERT_TRUE(s.ok) << s.message;
  const Errors e = pose_errors(g, d);
  const Errors dr = dead_reckoning_errors(d);
  // Exact plane measurements constrain all 6 DoF at every keyframe (ground,
  // walls, door faces, end wall); the optimum trades the odometry noise
  // (2 cm / 0.5 deg per step) against 5 mm / 0.1 deg plane sigmas with ~8
  // planes per keyframe, so poses land within ~ one plane sigma: 1 cm and
  // 0.1 deg, against decimetres of dead reckoning.
  EXPECT_GT(dr.max_trans, 0.2);
  EXPECT_LT(e.max_trans, 0.01);
  EXPECT_LT(e.max_rot_deg, 0.1);
  EXPECT_LT(inc.max_trans, 0.01);  // the sliding window alone gets there too
  const GraphStats st = g.stats();
  EXPECT_EQ(st.poses, 60);
  EXPECT_EQ(st.underconstrained_keyframes, 0);
  EXPECT_EQ(st.odometry_factors, 59);
  EXPECT_EQ(st.prior_factors, 2);  // pose prior + ground prior
  EXPECT_EQ(st.incremental_solves, 60);
  EXPECT_EQ(st.batch_solves, 1);
  EXPECT_GT(st.mean_incremental_ms, 0.0);
}

TEST(PlaneGraph, CorridorWithoutEndWallStaysOnOdometry) {
  CorridorOptions co;
  co.keyframes = 60;
  co.face_every = 0;
  co.end_wall = false;
  const PlaneNoiseOptions noise = tight_noise();
  const CorridorData d = make_corridor(co, noise);
  PlaneGraph g;
  feed_corridor(d, co, noise, g, true);
  const SolveSummary s = g.optimize_batch();
  ASSERT_TRUE(s.ok) << s.message;
  ASSERT_TRUE(all_finite(g));
  const Errors e = pose_errors(g, d);
  const Errors dr = dead_reckoning_errors(d);
  // Along y only odometry informs the estimate: the error there is of the
  // order of the dead-reckoning random walk (2 cm * sqrt(59) ~ 15 cm at the
  // end) and bounded by it (the planes fix the rotation, which removes the
  // rotation-induced part of the drift), while x and z are fixed by walls and
  // ground to the same 1 cm as with an end wall.
  EXPECT_GT(e.max_along, 0.03);  // really unobserved: not pulled to the truth
  EXPECT_LT(e.max_along, 1.5 * dr.max_along);
  const GraphStats st = g.stats();
  EXPECT_EQ(st.underconstrained_keyframes, 60);  // every keyframe: ground + parallel walls only
  const PoseConstraint c = g.pose_constraint(30);
  EXPECT_FALSE(c.fully_constrained);
  EXPECT_GT(std::abs(c.weak_direction.y()), 0.99);  // the corridor axis
  // Lateral/vertical: constrained by planes to the same level as with an end wall.
  double max_xz = 0;
  for (int k = 0; k < g.num_poses(); ++k) {
    const Eigen::Vector3d dt = g.pose(k).translation() - d.true_poses[k].translation();
    max_xz = std::max(max_xz, std::hypot(dt.x(), dt.z()));
  }
  EXPECT_LT(max_xz, 0.01);
}

TEST(PlaneGraph, RejectsBadInput) {
  PlaneGraph g;
  const PoseId p = g.add_pose(SE3(), 0);
  const PlaneId pl = g.add_plane(Plane(), PlaneLabel::kGround);
  EXPECT_THROW(g.add_plane_measurement(p, 5, Plane(), Eigen::Matrix3d::Identity()), Error);
  EXPECT_THROW(g.add_plane_measurement(3, pl, Plane(), Eigen::Matrix3d::Identity()), Error);
  Eigen::Matrix3d nan = Eigen::Matrix3d::Identity();
  nan(0, 0) = std::nan("");
  EXPECT_THROW(g.add_plane_measurement(p, pl, Plane(), nan), Error);
  EXPECT_THROW(g.add_odometry(p, p, SE3(), Matrix6d::Identity()), Error);
  PlaneGraphOptions bad;
  bad.plane_error = "euler";
  EXPECT_THROW(PlaneGraph{bad}, Error);
}

}  // namespace
}  // namespace popslam
