// PlaneGraph on synthetic corridors: recovery with an end wall, bounded drift
// and the under-constrained count without it, merges, re-measurement.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>

#include "popslam/backend/corridor_sim.h"
#include "popslam/backend/plane_graph.h"
#include "popslam/core/error.h"
#include "popslam/core/yaml_config.h"

namespace popslam {
namespace {

struct Errors {
  double max_trans = 0, max_rot_deg = 0, max_along = 0, rms_trans = 0;
};

Errors pose_errors(const PlaneGraph& g, const CorridorData& d) {
  Errors e;
  for (int k = 0; k < g.num_poses(); ++k) {
    const SE3 D = d.true_poses[k].inverse() * g.pose(k);
    const Eigen::Vector3d dt = g.pose(k).translation() - d.true_poses[k].translation();
    e.max_trans = std::max(e.max_trans, dt.norm());
    e.max_along = std::max(e.max_along, std::abs(dt.y()));
    e.max_rot_deg = std::max(e.max_rot_deg, so3_log<double>(D.quaternion()).norm() * 180 / M_PI);
    e.rms_trans += dt.squaredNorm();
  }
  e.rms_trans = std::sqrt(e.rms_trans / g.num_poses());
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

TEST(PlaneGraph, IncrementalWorkIsBounded) {
  // The window touches the same number of variables and residual blocks
  // whatever the graph size: compare the last update at 40 and 160 keyframes.
  CorridorOptions co;
  co.end_wall = false;
  const PlaneNoiseOptions noise = tight_noise();
  SolveSummary last[2];
  int n = 0;
  for (int K : {40, 160}) {
    co.keyframes = K;
    const CorridorData d = make_corridor(co, noise);
    PlaneGraph g;
    feed_corridor(d, co, noise, g, false);
    last[n++] = g.optimize_incremental();
    EXPECT_EQ(last[n - 1].variable_poses, g.options().window.window_poses);
  }
  EXPECT_TRUE(last[0].ok && last[1].ok);
  EXPECT_GT(last[0].residual_blocks, 50);
  // Same corridor geometry at both sizes: within the per-keyframe variation
  // of visible planes (+-2 per keyframe over 16 keyframes).
  EXPECT_LE(std::abs(last[1].residual_blocks - last[0].residual_blocks), 32);
  EXPECT_LE(std::abs(last[1].variable_planes - last[0].variable_planes), 4);
}

TEST(PlaneGraph, MergePlanesReattachesFactors) {
  // Split one wall landmark in two (as a front end that failed to associate),
  // then merge: the result must equal the never-split graph.
  CorridorOptions co;
  co.keyframes = 40;
  const PlaneNoiseOptions noise = tight_noise();
  const CorridorData d = make_corridor(co, noise);
  PlaneGraph ref;
  const std::vector<PlaneId> ids = feed_corridor(d, co, noise, ref, false);
  ASSERT_TRUE(ref.optimize_batch().ok);

  PlaneGraph g;
  const int wall = 5;  // a wall segment seen by several keyframes
  PlaneId first = -1, dup = -1;
  std::vector<PlaneId> gid(d.true_planes.size(), -1);
  int seen = 0;
  for (int k = 0; k < co.keyframes; ++k) {
    const SE3 init = k == 0 ? d.true_poses[0] : g.pose(k - 1) * d.odometry[k];
    g.add_pose(init, k);
    if (k == 0)
      g.add_pose_prior(0, init, pose_sqrt_information(Eigen::Vector3d::Constant(1e-3), Eigen::Vector3d::Constant(1e-3)));
    else
      g.add_odometry(k - 1, k, d.odometry[k],
                     pose_sqrt_information(Eigen::Vector3d::Constant(co.odom_sigma_xyz),
                                           Eigen::Vector3d::Constant(co.odom_sigma_rpy_deg * M_PI / 180)));
    for (const CorridorObservation& ob : d.observations[k]) {
      PlaneId id = gid[ob.plane];
      if (ob.plane == wall && seen++ == 3) {
        dup = g.add_plane(ob.z_cam.transformed_from(init), PlaneLabel::kWall);
        gid[wall] = dup;
        id = dup;
      }
      if (id < 0) {
        id = gid[ob.plane] = g.add_plane(ob.z_cam.transformed_from(init), d.labels[ob.plane]);
        if (ob.plane == 0) g.add_ground_prior(id, 1e-3, 1e-3);
        if (ob.plane == wall) first = id;
      }
      g.add_plane_measurement(k, id, ob.z_cam,
                              plane_sqrt_information(ob.z_cam, ob.distance, noise, g.options().plane_error));
    }
  }
  ASSERT_GE(first, 0);
  ASSERT_GE(dup, 0);
  ASSERT_GT(seen, 5);
  EXPECT_EQ(g.stats().planes, ref.stats().planes + 1);
  g.merge_planes(first, dup);
  EXPECT_EQ(g.resolve(dup), first);
  EXPECT_FALSE(g.is_alive(dup));
  const GraphStats st = g.stats();
  EXPECT_EQ(st.planes, ref.stats().planes);
  EXPECT_EQ(st.merged_planes, 1);
  EXPECT_EQ(st.plane_factors, ref.stats().plane_factors);
  for (FactorId f : g.measurements_of_pose(co.keyframes / 2)) EXPECT_NE(g.measurement(f).plane, dup);
  ASSERT_TRUE(g.optimize_batch().ok);
  // Same factors, same start up to the split plane: same optimum (solver
  // tolerance 1e-8 relative in cost => ~1e-6 m in poses).
  for (int k = 0; k < co.keyframes; ++k)
    EXPECT_LT((g.pose(k).translation() - ref.pose(k).translation()).norm(), 1e-5) << k;
  EXPECT_LT(g.plane(dup).error(ref.plane(ids[wall])).norm(), 1e-5);
}

TEST(PlaneGraph, SetPlaneMeasurementReplaces) {
  CorridorOptions co;
  co.keyframes = 30;
  const PlaneNoiseOptions noise = tight_noise();
  const CorridorData d = make_corridor(co, noise);
  PlaneGraph g;
  feed_corridor(d, co, noise, g, false);
  ASSERT_TRUE(g.optimize_batch().ok);
  const double good_cost = g.optimize_batch().final_cost;
  // Corrupt a wall measurement of pose 10 by 20 cm (40 sigma): cost rises.
  const std::vector<FactorId> fs = g.measurements_of_pose(10);
  ASSERT_GE(fs.size(), 3u);
  const PlaneGraph::Measurement m = g.measurement(fs[1]);
  const Plane bad(m.z_cam.normal(), m.z_cam.offset() + 0.2);
  g.set_plane_measurement(fs[1], bad);
  EXPECT_LT(g.measurement(fs[1]).z_cam.error(bad).norm(), 1e-12);
  EXPECT_EQ(g.measurement(fs[1]).sqrt_info, m.sqrt_info);  // information kept
  const SolveSummary s_bad = g.optimize_batch();
  EXPECT_GT(s_bad.final_cost, good_cost + 10.0);
  g.set_plane_measurement(fs[1], m.z_cam, m.sqrt_info);
  EXPECT_NEAR(g.optimize_batch().final_cost, good_cost, 1e-6 * good_cost + 1e-9);
  EXPECT_THROW(g.set_plane_measurement(0, m.z_cam), Error);  // factor 0 is the pose prior
}

TEST(PlaneGraph, RemovedPosePriorNoLongerPulls) {
  // Pose b tied to a by an odometry of 1 m along x (sigma 0.1 m) and held by
  // a prior at 2 m (sigma 0.1 m): the solve settles halfway, at 1.5 m (equal
  // weights, linear in the translation). Without the prior it follows the
  // odometry exactly.
  PlaneGraph g;
  const PoseId a = g.add_pose(SE3(), 0);
  g.add_pose_prior(a, SE3(), Matrix6d::Identity() * 1e4);
  const PoseId b = g.add_pose(SE3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(1, 0, 0)), 1);
  g.add_odometry(a, b, SE3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(1, 0, 0)), Matrix6d::Identity() * 10.0);
  const FactorId prior = g.add_pose_prior(b, SE3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(2, 0, 0)),
                                          Matrix6d::Identity() * 10.0);
  ASSERT_TRUE(g.optimize_batch().ok);
  EXPECT_NEAR(g.pose(b).translation().x(), 1.5, 1e-3);
  g.remove_pose_prior(prior);
  ASSERT_TRUE(g.optimize_batch().ok);
  EXPECT_NEAR(g.pose(b).translation().x(), 1.0, 1e-6);
  EXPECT_THROW(g.remove_pose_prior(1), Error);  // factor 1 is the odometry
  EXPECT_THROW(g.remove_pose_prior(99), Error);
}

TEST(PlaneGraph, UnconstrainedPoseStaysFinite) {
  // A keyframe with no plane and a zero-information odometry link: nothing
  // observes it at all. The solve must stay finite and keep the estimate.
  PlaneGraph g;
  const PoseId a = g.add_pose(SE3(), 0);
  g.add_pose_prior(a, SE3(), Matrix6d::Identity() * 100.0);
  const PoseId b = g.add_pose(SE3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.3, 0, 0)), 1);
  g.add_odometry(a, b, SE3(), Matrix6d::Zero());
  for (int i = 0; i < 2; ++i) {
    const SolveSummary s = i ? g.optimize_batch() : g.optimize_incremental();
    EXPECT_TRUE(all_finite(g)) << s.message;
  }
  EXPECT_EQ(g.stats().underconstrained_keyframes, 2);
  EXPECT_NEAR(g.pose(b).translation().x(), 0.3, 1e-9);
}

TEST(PlaneGraph, ErrorModelsCompareOnNoisyCorridor) {
  // Realistic noise (distance-growing sigmas, noisy measurements) and a poor
  // start. Both error models carry the same first-order information
  // (plane_sqrt_information); they differ in how far from the optimum the
  // linearisation holds. Prints the figures quoted in docs/backend.md.
  CorridorOptions co;
  co.keyframes = 80;
  co.measurement_noise = 1.0;
  co.odom_sigma_xyz = 0.05;  // a poor start
  co.odom_sigma_rpy_deg = 1.0;
  PlaneNoiseOptions noise;
  const CorridorData d = make_corridor(co, noise);
  Errors e[2];
  int iters[2] = {0, 0};
  int n = 0;
  for (const char* model : {"quaternion", "normal_offset"}) {
    PlaneGraphOptions go;
    go.plane_error = parse_enum<PlaneErrorModel>(model, "model");
    PlaneGraph g(go);
    feed_corridor(d, co, noise, g, false);
    const SolveSummary s = g.optimize_batch();
    ASSERT_TRUE(s.ok) << s.message;
    std::printf("[ model %s ] batch iterations %d, cost %.2f -> %.2f\n", model, s.iterations, s.initial_cost,
                s.final_cost);
    iters[n] = s.iterations;
    e[n++] = pose_errors(g, d);
  }
  const Errors dr = dead_reckoning_errors(d);
  std::printf("[ corridor ] max translation error: quaternion %.3f m, normal_offset %.3f m, dead reckoning %.3f m\n",
              e[0].max_trans, e[1].max_trans, dr.max_trans);
  for (const Errors& x : e) EXPECT_LT(x.max_trans, 0.5 * dr.max_trans);  // planes help a lot
  // The measured comparison behind the default (docs/backend.md, 10 seeds:
  // normal_offset 6.5 vs 14 iterations, rms 0.108 vs 0.133 m): the noise is
  // generated on (normal, offset), which the normal_offset error models
  // exactly and the S^3 error only to first order.
  EXPECT_LE(iters[1], iters[0]);
  EXPECT_LT(e[1].rms_trans, e[0].rms_trans);
}

TEST(PlaneGraph, ErrorModelsOnFarPlanes) {
  // Reference section 2: on S^3 an offset change dd moves the quaternion by
  // only ~dd/(1+d^2), so far planes make the quaternion error flat in
  // translation. With the information mapped exactly (plane_sqrt_information)
  // both models see the same quadratic cost near the optimum; this checks
  // that both also converge from 2 m / 10 deg away with planes 15-25 m off.
  const SE3 truth(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized())),
                  Eigen::Vector3d(1, 2, 1.2));
  const std::vector<Plane> planes = {
      Plane(Eigen::Vector3d(1, 0, 0), -20.0), Plane(Eigen::Vector3d(0, 1, 0), -15.0),
      Plane(Eigen::Vector3d(0, 0, 1), -25.0), Plane(Eigen::Vector3d(1, 1, 0).normalized(), 18.0)};
  Eigen::Matrix<double, 6, 1> xi;
  xi << 1.2, -1.0, 1.2, 0.1, -0.08, 0.12;
  for (const char* model : {"quaternion", "normal_offset"}) {
    PlaneGraphOptions go;
    go.plane_error = parse_enum<PlaneErrorModel>(model, "model");
    go.robust_loss = RobustLoss::kNone;
    PlaneGraph g(go);
    const PoseId p = g.add_pose(truth * SE3::exp(xi), 0);
    for (const Plane& pl : planes) {
      const PlaneId id = g.add_plane(pl, PlaneLabel::kWall);
      g.add_plane_prior(id, pl, Eigen::Matrix3d::Identity() * 1e6);  // known map
      const Plane z = pl.transformed_to(truth);
      g.add_plane_measurement(p, id, z, plane_sqrt_information(z, 0.2 * M_PI / 180, 0.05, go.plane_error));
    }
    const SolveSummary s = g.optimize_batch();
    ASSERT_TRUE(s.ok) << s.message;
    const double err = (g.pose(p).translation() - truth.translation()).norm();
    std::printf("[ far planes, %s ] iterations %d, final translation error %.2e m\n", model, s.iterations, err);
    // Exact measurements: the optimum is the truth (to solver tolerance).
    EXPECT_LT(err, 1e-4);
  }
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
  // The plane at infinity has no normal: not a measurement nor a landmark.
  const Plane at_infinity(Eigen::Vector4d(0, 0, 0, 1));
  EXPECT_THROW(g.add_plane(at_infinity, PlaneLabel::kWall), Error);
  EXPECT_THROW(g.add_plane_measurement(p, pl, at_infinity, Eigen::Matrix3d::Identity()), Error);
  EXPECT_THROW(g.add_plane_measurement(p, pl, Plane(), std::nan("")), Error);  // distance NaN
}

}  // namespace
}  // namespace popslam

namespace popslam {
namespace {

TEST(PlaneGraphOptions, YamlRoundTripAndCheck) {
  PlaneGraphOptions o;
  std::ostringstream os;
  YamlWriter w(os);
  o.visit(w);
  // Documented defaults are written and read back unchanged.
  const YAML::Node root = YAML::Load(os.str());
  PlaneGraphOptions back;
  back.window.window_poses = 99;
  back.plane_error = PlaneErrorModel::kQuaternion;
  YamlReader r(root, "defaults.yaml");
  back.visit(r);
  r.finish();
  EXPECT_EQ(back.window.window_poses, o.window.window_poses);
  EXPECT_EQ(back.plane_error, PlaneErrorModel::kNormalOffset);
  EXPECT_DOUBLE_EQ(back.noise.offset_per_m2, o.noise.offset_per_m2);
  // A typo is an InputError naming the file.
  YamlReader bad(YAML::Load("window: {window_pose: 3}"), "cfg.yaml");
  PlaneGraphOptions x;
  EXPECT_THROW({
    x.visit(bad);
    bad.finish();
  }, InputError);
  // A mode that is not one of the names: the error lists them.
  YamlReader bad_solver(YAML::Load("window: {linear_solver: qr}"), "cfg.yaml");
  try {
    x.visit(bad_solver);
    ADD_FAILURE() << "linear_solver qr accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("one of dense_schur, dense_normal_cholesky, sparse_normal_cholesky"),
              std::string::npos)
        << e.what();
  }
  x = PlaneGraphOptions{};
  x.noise.offset0 = 0;
  EXPECT_THROW(x.check(), Error);
}

}  // namespace
}  // namespace popslam
