#pragma once
// Plane SLAM factor graph (Pop-up SLAM Sec. IV-B, Fig. 4): camera poses,
// infinite plane landmarks in Kaess's minimal quaternion form, plane
// measurements, odometry, a prior on the first pose and a prior tying the
// ground landmark to z = 0 (Sec. VI-B: the ground is seen by every pose).
//
// Solved with Ceres (analytic Jacobians, backend/factors.h; manifolds,
// backend/manifolds.h), single-threaded and deterministic:
//  - optimize_incremental(): bounded work per keyframe, a sliding window of
//    the newest poses and the planes they see; older poses in a "context"
//    band are held fixed so the window stays anchored (Sec. IV-B "incremental");
//  - optimize_batch(): everything, for loop closure and the end.
// The graph never emits NaN: a solve whose result is not finite is undone
// (SolveSummary::ok = false) and the previous estimate kept.
//
// Ids are dense indices in creation order. merge_planes() keeps dropped ids
// valid: resolve(id) gives the landmark they were merged into.
#include <Eigen/Core>
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "popslam/backend/plane_noise.h"
#include "popslam/core/enum_names.h"
#include "popslam/geometry/plane.h"
#include "popslam/geometry/plane_label.h"
#include "popslam/geometry/se3.h"

namespace popslam {

using PoseId = int;
using PlaneId = int;
using FactorId = int;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

/// Ceres linear solver of the incremental solve.
enum class WindowSolver { kDenseSchur, kDenseNormalCholesky, kSparseNormalCholesky };
constexpr std::array<EnumName<WindowSolver>, 3> enum_names(WindowSolver) {
  return {{{"dense_schur", WindowSolver::kDenseSchur},
           {"dense_normal_cholesky", WindowSolver::kDenseNormalCholesky},
           {"sparse_normal_cholesky", WindowSolver::kSparseNormalCholesky}}};
}

/// Loss on the whitened plane measurement residuals.
enum class RobustLoss { kNone, kHuber, kCauchy };
constexpr std::array<EnumName<RobustLoss>, 3> enum_names(RobustLoss) {
  return {{{"none", RobustLoss::kNone}, {"huber", RobustLoss::kHuber}, {"cauchy", RobustLoss::kCauchy}}};
}

struct WindowOptions {
  int window_poses = 8;
  int context_poses = 8;
  int max_iterations = 4;
  bool fix_ground = true;
  WindowSolver linear_solver = WindowSolver::kDenseSchur;

  template <class V>
  void visit(V& v) {
    v("window_poses", window_poses, "newest poses optimised by each incremental update");
    v("context_poses", context_poses, "older poses held fixed whose measurements of window planes are kept (anchor)");
    v("max_iterations", max_iterations, "Levenberg-Marquardt iterations per incremental update");
    v("fix_ground", fix_ground, "hold planes that have a ground prior fixed in incremental updates (they touch every pose)");
    v("linear_solver", linear_solver, "Ceres linear solver of the window: dense_schur (planes eliminated), dense_normal_cholesky or sparse_normal_cholesky");
  }
  void check() const;
};

struct BatchOptions {
  int max_iterations = 50;
  double function_tolerance = 1e-8;

  template <class V>
  void visit(V& v) {
    v("max_iterations", max_iterations, "Levenberg-Marquardt iterations of a batch solve");
    v("function_tolerance", function_tolerance, "relative cost change that stops a batch solve");
  }
  void check() const;
};

struct PlaneGraphOptions {
  PlaneErrorModel plane_error = PlaneErrorModel::kNormalOffset;
  RobustLoss robust_loss = RobustLoss::kHuber;
  double robust_scale = 3.0;
  double min_normal_eigenvalue = 0.05;
  PlaneNoiseOptions noise;
  WindowOptions window;
  BatchOptions batch;

  template <class V>
  void visit(V& v) {
    v("plane_error", plane_error,
      "plane measurement error: normal_offset (GTSAM-like, converges faster, docs/backend.md) or quaternion (Kaess S^3 Log)");
    v("robust_loss", robust_loss, "loss on plane measurements: none, huber or cauchy");
    v("robust_scale", robust_scale, "robust loss scale on the whitened residual norm [sigma]");
    v("min_normal_eigenvalue", min_normal_eigenvalue,
      "a keyframe is fully constrained when the smallest eigenvalue of sum n n^T of its planes' unit normals exceeds this");
    v("noise", noise, "plane measurement sigmas growing with the camera-plane distance");
    v("window", window, "incremental (sliding window) solve");
    v("batch", batch, "batch solve");
  }
  void check() const;
};

struct SolveSummary {
  bool ok = true;      ///< false: the solver failed or produced non-finite values; estimate unchanged
  bool batch = false;
  int iterations = 0;
  double initial_cost = 0, final_cost = 0;  ///< 0.5 * sum of squared whitened residuals
  double time_ms = 0;                       ///< wall time of the whole update (build + solve)
  double cpu_ms = 0;                        ///< CPU time of this thread for the same (robust to machine load)
  int variable_poses = 0, variable_planes = 0, residual_blocks = 0;
  std::string message;
};

/// Kaess's "fully constrained" test for one keyframe: the unit world normals
/// of the planes it measures, A = sum n n^T; translation along the
/// eigenvector of the smallest eigenvalue is unobserved by planes when that
/// eigenvalue is ~0 (e.g. a corridor without an end wall, Sec. V).
struct PoseConstraint {
  int num_planes = 0;
  double min_eigenvalue = 0;
  Eigen::Vector3d weak_direction = Eigen::Vector3d::Zero();  ///< world frame
  bool fully_constrained = false;
};

struct GraphStats {
  int poses = 0;
  int planes = 0;         ///< alive landmarks
  int merged_planes = 0;  ///< landmarks merged into others
  int plane_factors = 0, edge_factors = 0, odometry_factors = 0, prior_factors = 0, factors = 0;
  int underconstrained_keyframes = 0;  ///< poses failing PoseConstraint at the current estimate
  int incremental_solves = 0, batch_solves = 0, failed_solves = 0;
  double last_incremental_ms = 0, mean_incremental_ms = 0, max_incremental_ms = 0;  ///< wall time
  double mean_incremental_cpu_ms = 0, max_incremental_cpu_ms = 0;                    ///< thread CPU time
  double last_batch_ms = 0, total_batch_ms = 0;
};

class PlaneGraph {
 public:
  explicit PlaneGraph(const PlaneGraphOptions& options = {});
  ~PlaneGraph();
  PlaneGraph(PlaneGraph&&) noexcept;
  PlaneGraph& operator=(PlaneGraph&&) noexcept;
  PlaneGraph(const PlaneGraph&) = delete;
  PlaneGraph& operator=(const PlaneGraph&) = delete;

  /// New camera pose node with initial estimate T_world_cam.
  PoseId add_pose(const SE3& T_world_cam, double stamp);
  /// New plane landmark with initial estimate pi_world (any sign).
  PlaneId add_plane(const Plane& plane_world, PlaneLabel label);

  /// Plane measurement z_cam = pi_c seen from pose (Sec. IV-B); sqrt_info is
  /// L with L^T L = information of the configured error (plane_sqrt_information).
  FactorId add_plane_measurement(PoseId pose, PlaneId plane, const Plane& z_cam, const Eigen::Matrix3d& sqrt_info);
  /// Same with the information of options().noise at the camera-plane
  /// distance [m] (e.g. PoppedPlane::distance_to_camera), for the configured
  /// error model. The recommended call.
  FactorId add_plane_measurement(PoseId pose, PlaneId plane, const Plane& z_cam, double distance);
  /// sqrt information of options().noise and options().plane_error.
  Eigen::Matrix3d plane_sqrt_info(const Plane& z_cam, double distance) const;
  /// Replace a measurement (re-pop-up with optimised poses, reference 1.7 step 7).
  void set_plane_measurement(FactorId f, const Plane& z_cam, const Eigen::Matrix3d& sqrt_info);
  void set_plane_measurement(FactorId f, const Plane& z_cam);  ///< keeps the information

  /// Ground-edge reprojection (backend/ground_edge_factor.h): the wall's line
  /// on the floor z = 0 must project through the edge p0-p1 [px] detected in
  /// the image of `pose` (intrinsics K = fx fy cx cy), sigma_px per endpoint.
  /// Uses the configured robust loss.
  FactorId add_ground_edge(PoseId pose, PlaneId wall, const Eigen::Vector2d& p0, const Eigen::Vector2d& p1,
                           const Eigen::Vector4d& K, double sigma_px);
  /// Top edge of an object face (backend/ground_edge_factor.h TopEdgeCost):
  /// the wall's line at the landmark's top height h must project through
  /// p0-p1; h is a variable of the landmark, set to initial_top (>= kMinTopHeight)
  /// by its first top edge and estimated with the poses from then on (held
  /// where the wall is held; not bounded: a bound made the cabinet solves
  /// 1.5x slower). Uses the configured robust loss.
  FactorId add_top_edge(PoseId pose, PlaneId wall, const Eigen::Vector2d& p0, const Eigen::Vector2d& p1,
                        const Eigen::Vector4d& K, double sigma_px, double initial_top);
  /// Lowest initial_top [m]: lower is a skirting or mask noise, not a height reference.
  static constexpr double kMinTopHeight = 0.05;
  /// The landmark's top height, if a top edge measured it.
  std::optional<double> top_height(PlaneId id) const;
  /// The plane whose top variable id shares (tie_tops), itself if untied.
  PlaneId top_group(PlaneId id) const;
  /// Faces of one object: a and b share one top height variable from now on
  /// (a's; b's value if a had none). Merging landmarks ties their tops too.
  void tie_tops(PlaneId a, PlaneId b);
  /// Prior that a plane is vertical (normal z = 0), sigma on n_z (~ the tilt
  /// angle [rad]). One per landmark (merges keep one).
  FactorId add_vertical_prior(PlaneId plane, double sigma);
  /// True when resolve(plane) has a vertical prior.
  bool has_vertical_prior(PlaneId plane) const;

  /// Relative pose T_a_b = T_world_a^-1 T_world_b; error Log(T_a_b^-1 T_a^-1 T_b).
  FactorId add_odometry(PoseId a, PoseId b, const SE3& T_a_b, const Matrix6d& sqrt_info);
  /// Absolute prior on a pose; error Log(prior^-1 T).
  FactorId add_pose_prior(PoseId pose, const SE3& prior_T_world_cam, const Matrix6d& sqrt_info);
  /// Takes a pose prior out of the graph (a prior found wrong later).
  void remove_pose_prior(FactorId f);
  /// Absolute prior on a plane; error Log(q(pi) q(prior)^-1).
  FactorId add_plane_prior(PlaneId plane, const Plane& prior_world, const Eigen::Matrix3d& sqrt_info);
  /// Prior tying a ground landmark to z = 0, sigma_angle [rad], sigma_offset [m].
  FactorId add_ground_prior(PlaneId plane, double sigma_angle, double sigma_offset);

  /// Loop closure: every factor of `drop` is re-attached to `keep`, `drop`
  /// dies and resolve(drop) == keep. A second plane prior is discarded, and
  /// so is drop's measurement from a pose that measured keep too (plane,
  /// ground edge and top edge each counted once per pose): returns how many
  /// measurements were discarded so.
  int merge_planes(PlaneId keep, PlaneId drop);
  PlaneId resolve(PlaneId id) const;

  SolveSummary optimize_incremental();
  SolveSummary optimize_batch();

  const SE3& pose(PoseId id) const;
  double stamp(PoseId id) const;
  void set_pose(PoseId id, const SE3& T_world_cam);
  const Plane& plane(PlaneId id) const;  ///< of resolve(id)
  void set_plane(PlaneId id, const Plane& plane_world);
  PlaneLabel label(PlaneId id) const;
  bool is_alive(PlaneId id) const;
  int num_poses() const;
  int num_planes() const;  ///< ids handed out, including merged ones

  struct Measurement {
    PoseId pose = -1;
    PlaneId plane = -1;
    Plane z_cam;
    Eigen::Matrix3d sqrt_info = Eigen::Matrix3d::Identity();
  };
  /// Plane measurement f (its current landmark after merges).
  Measurement measurement(FactorId f) const;
  /// Plane-measurement factor ids of a pose, in insertion order.
  std::vector<FactorId> measurements_of_pose(PoseId pose) const;

  PoseConstraint pose_constraint(PoseId pose) const;
  GraphStats stats() const;
  /// stats()'s poses, planes, merged_planes and factor counts only: no
  /// pose_constraint per pose, cheap enough for every keyframe.
  GraphStats counts() const;
  const PlaneGraphOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace popslam
