#include "popslam/backend/plane_graph.h"

#include <ceres/loss_function.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <deque>
#include <set>
#include <tuple>
#include <unordered_set>

#include "popslam/backend/factors.h"
#include "popslam/backend/ground_edge_factor.h"
#include "popslam/backend/manifolds.h"
#include "popslam/core/error.h"
#include "popslam/core/timing.h"

namespace popslam {

void WindowOptions::check() const {
  // The window is solved at every keyframe; 1000 poses is a long sequence's whole trajectory
  // (that is the batch's job), and the dense Schur system grows with its square.
  if (window_poses < 1 || window_poses > 1000) throw Error("backend.window.window_poses must be in [1, 1000]");
  if (context_poses < 0 || context_poses > 1000) throw Error("backend.window.context_poses must be in [0, 1000]");
  // Levenberg-Marquardt converges in tens of iterations; 1000 bounds a solve's time.
  if (max_iterations < 1 || max_iterations > 1000) throw Error("backend.window.max_iterations must be in [1, 1000]");
}

void BatchOptions::check() const {
  // As the window's: convergence takes tens; 1000 bounds a solve's time.
  if (max_iterations < 1 || max_iterations > 1000) throw Error("backend.batch.max_iterations must be in [1, 1000]");
  if (!(function_tolerance > 0)) throw Error("backend.batch.function_tolerance must be > 0");
}

void PlaneGraphOptions::check() const {
  if (!(robust_scale > 0)) throw Error("backend.robust_scale must be > 0");
  if (!(min_normal_eigenvalue >= 0 && min_normal_eigenvalue < 1))
    throw Error("backend.min_normal_eigenvalue must be in [0, 1)");
  noise.check();
  window.check();
  batch.check();
}

namespace {

// kEdge: pose + plane like kPlane; kVertical: a plane constraint that, unlike
// kPlanePrior, does not mark the plane as the (fixed) ground.
enum class FactorType { kPlane, kEdge, kOdometry, kPosePrior, kPlanePrior, kVertical };

struct PoseNode {
  SE3 T;
  double stamp = 0;
  std::vector<int> factors;
};

struct PlaneNode {
  Plane p;
  PlaneLabel label = PlaneLabel::kNone;
  int merged_into = -1;  // -1: alive
  std::vector<int> factors;
  int prior_factors = 0;
  int vertical_factors = 0;
  double top = 0;        // height of the object top measured by top edges (a parameter block)
  bool has_top = false;
  int top_link = -1;     // tie_tops: this plane's top is the one of top_root (-1: its own)
};

struct Factor {
  FactorType type = FactorType::kPlane;
  int pose_a = -1, pose_b = -1, plane = -1;
  bool top_edge = false;  // kEdge on the plane's top height (third block)
  bool alive = true;
  std::unique_ptr<ceres::CostFunction> cost;
};

using Clock = std::chrono::steady_clock;
double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

}  // namespace

struct PlaneGraph::Impl {
  PlaneGraphOptions opt;
  // deques: parameter block memory must not move when nodes are added.
  std::deque<PoseNode> poses;
  std::deque<PlaneNode> planes;
  std::vector<Factor> factors;
  std::unique_ptr<ceres::LossFunction> loss;
  backend::PoseManifold pose_manifold;
  backend::PlaneManifold plane_manifold;
  std::vector<double> incremental_ms, incremental_cpu_ms;
  int batch_solves = 0, failed_solves = 0;
  double last_batch_ms = 0, total_batch_ms = 0;

  void check_pose(PoseId id) const {
    if (id < 0 || id >= static_cast<int>(poses.size())) throw Error("PlaneGraph: bad pose id " + std::to_string(id));
  }
  void check_plane(PlaneId id) const {
    if (id < 0 || id >= static_cast<int>(planes.size())) throw Error("PlaneGraph: bad plane id " + std::to_string(id));
  }
  PlaneId resolve(PlaneId id) const {
    check_plane(id);
    while (planes[id].merged_into >= 0) id = planes[id].merged_into;
    return id;
  }
  // The plane whose top variable `id` uses (tie_tops, merges).
  int top_root(int id) const {
    while (planes[id].top_link >= 0) id = planes[id].top_link;
    return id;
  }
  // One top variable for a and b from now on: b's root follows a's, which
  // takes b's value if it had none.
  void tie(int a, int b) {
    const int ra = top_root(a), rb = top_root(b);
    if (ra == rb) return;
    if (planes[rb].has_top && !planes[ra].has_top) {
      planes[ra].top = planes[rb].top;
      planes[ra].has_top = true;
    }
    planes[rb].top_link = ra;
  }
  Factor& plane_factor(FactorId f) {
    if (f < 0 || f >= static_cast<int>(factors.size()) || factors[f].type != FactorType::kPlane)
      throw Error("PlaneGraph: " + std::to_string(f) + " is not a plane measurement factor");
    return factors[f];
  }
  int add_factor(Factor f) {
    factors.push_back(std::move(f));
    return static_cast<int>(factors.size()) - 1;
  }

  struct Selection {
    std::vector<int> var_poses, const_poses, var_planes, const_planes, factor_ids;
  };

  SolveSummary solve(const Selection& sel, bool batch);
};

namespace {

bool finite_se3(const SE3& T) { return T.all_finite() && T.quaternion().coeffs().norm() > 0.5; }
// A plane needs a normal: (0, 0, 0, 1) is the plane at infinity, which no
// camera measures and whose normal-offset error is undefined.
bool finite_plane(const Plane& p) {
  return p.coeffs().allFinite() && p.coeffs().norm() > 0.5 && p.coeffs().head<3>().norm() > 1e-9;
}

}  // namespace

SolveSummary PlaneGraph::Impl::solve(const Selection& sel, bool batch) {
  const auto t0 = Clock::now();
  const double c0 = thread_cpu_ms();
  SolveSummary out;
  out.batch = batch;
  out.variable_poses = static_cast<int>(sel.var_poses.size());
  out.variable_planes = static_cast<int>(sel.var_planes.size());
  out.residual_blocks = static_cast<int>(sel.factor_ids.size());
  if (sel.factor_ids.empty() || (sel.var_poses.empty() && sel.var_planes.empty())) {
    out.message = "nothing to optimise";
    out.time_ms = ms_since(t0);
    out.cpu_ms = thread_cpu_ms() - c0;
    return out;
  }

  ceres::Problem::Options popt;
  popt.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  popt.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  popt.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  popt.enable_fast_removal = false;
  ceres::Problem problem(popt);

  // Snapshot of the variables, restored if the solve goes wrong.
  std::vector<SE3> pose_backup;
  std::vector<Plane> plane_backup;
  std::vector<double> top_backup;
  for (int i : sel.var_poses) {
    pose_backup.push_back(poses[i].T);
    problem.AddParameterBlock(poses[i].T.data(), 7, &pose_manifold);
  }
  for (int i : sel.var_planes) {
    plane_backup.push_back(planes[i].p);
    top_backup.push_back(planes[top_root(i)].top);
    problem.AddParameterBlock(planes[i].p.data(), 4, &plane_manifold);
  }
  for (int i : sel.const_poses) {
    problem.AddParameterBlock(poses[i].T.data(), 7);
    problem.SetParameterBlockConstant(poses[i].T.data());
  }
  for (int i : sel.const_planes) {
    problem.AddParameterBlock(planes[i].p.data(), 4);
    problem.SetParameterBlockConstant(planes[i].p.data());
  }
  for (int fid : sel.factor_ids) {
    Factor& f = factors[fid];
    switch (f.type) {
      case FactorType::kPlane:
      case FactorType::kEdge:
        if (f.top_edge) {
          // The top is held wherever its wall is.
          double* top = &planes[top_root(f.plane)].top;
          const bool first = !problem.HasParameterBlock(top);
          problem.AddResidualBlock(f.cost.get(), loss.get(), poses[f.pose_a].T.data(), planes[f.plane].p.data(), top);
          if (first && problem.IsParameterBlockConstant(planes[f.plane].p.data())) problem.SetParameterBlockConstant(top);
        } else {
          problem.AddResidualBlock(f.cost.get(), loss.get(), poses[f.pose_a].T.data(), planes[f.plane].p.data());
        }
        break;
      case FactorType::kOdometry:
        problem.AddResidualBlock(f.cost.get(), nullptr, poses[f.pose_a].T.data(), poses[f.pose_b].T.data());
        break;
      case FactorType::kPosePrior:
        problem.AddResidualBlock(f.cost.get(), nullptr, poses[f.pose_a].T.data());
        break;
      case FactorType::kPlanePrior:
      case FactorType::kVertical:
        problem.AddResidualBlock(f.cost.get(), nullptr, planes[f.plane].p.data());
        break;
    }
  }

  ceres::Solver::Options so;
  so.num_threads = 1;  // determinism, and the machine is shared
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  if (batch) {
    so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    so.max_num_iterations = opt.batch.max_iterations;
    so.function_tolerance = opt.batch.function_tolerance;
  } else {
    const WindowSolver ls = opt.window.linear_solver;
    so.linear_solver_type = ls == WindowSolver::kDenseSchur            ? ceres::DENSE_SCHUR
                            : ls == WindowSolver::kDenseNormalCholesky ? ceres::DENSE_NORMAL_CHOLESKY
                                                                       : ceres::SPARSE_NORMAL_CHOLESKY;
    so.max_num_iterations = opt.window.max_iterations;
  }
  ceres::Solver::Summary sum;
  ceres::Solve(so, &problem, &sum);

  bool finite = true;
  for (int i : sel.var_poses) finite = finite && finite_se3(poses[i].T);
  for (int i : sel.var_planes) finite = finite && finite_plane(planes[i].p) && std::isfinite(planes[top_root(i)].top);
  out.iterations = static_cast<int>(sum.iterations.size());
  out.initial_cost = sum.initial_cost;
  out.final_cost = sum.final_cost;
  out.message = sum.message;
  if (!finite || sum.termination_type == ceres::FAILURE || !std::isfinite(sum.final_cost)) {
    for (size_t k = 0; k < sel.var_poses.size(); ++k) poses[sel.var_poses[k]].T = pose_backup[k];
    for (size_t k = 0; k < sel.var_planes.size(); ++k) {
      planes[sel.var_planes[k]].p = plane_backup[k];
      planes[top_root(sel.var_planes[k])].top = top_backup[k];
    }
    out.ok = false;
    out.message = std::string(finite ? "solver failure: " : "non-finite result reverted: ") + sum.message;
    ++failed_solves;
  } else {
    // Re-normalise (Ceres's Plus keeps unit norm up to rounding only).
    for (int i : sel.var_poses) poses[i].T.set_quaternion(poses[i].T.quaternion());
    for (int i : sel.var_planes) planes[i].p = Plane(planes[i].p.coeffs());
  }
  out.time_ms = ms_since(t0);
  out.cpu_ms = thread_cpu_ms() - c0;
  return out;
}

PlaneGraph::PlaneGraph(const PlaneGraphOptions& options) : impl_(std::make_unique<Impl>()) {
  options.check();
  impl_->opt = options;
  if (options.robust_loss == RobustLoss::kHuber)
    impl_->loss = std::make_unique<ceres::HuberLoss>(options.robust_scale);
  else if (options.robust_loss == RobustLoss::kCauchy)
    impl_->loss = std::make_unique<ceres::CauchyLoss>(options.robust_scale);
}
PlaneGraph::~PlaneGraph() = default;
PlaneGraph::PlaneGraph(PlaneGraph&&) noexcept = default;
PlaneGraph& PlaneGraph::operator=(PlaneGraph&&) noexcept = default;

PoseId PlaneGraph::add_pose(const SE3& T, double stamp) {
  if (!finite_se3(T)) throw Error("PlaneGraph::add_pose: non-finite pose");
  PoseNode n;
  n.T = T;
  n.stamp = stamp;
  impl_->poses.push_back(std::move(n));
  return static_cast<int>(impl_->poses.size()) - 1;
}

PlaneId PlaneGraph::add_plane(const Plane& p, PlaneLabel label) {
  if (!finite_plane(p)) throw Error("PlaneGraph::add_plane: non-finite plane");
  PlaneNode n;
  n.p = p;
  n.label = label;
  impl_->planes.push_back(std::move(n));
  return static_cast<int>(impl_->planes.size()) - 1;
}

static void check_sqrt_info3(const Eigen::Matrix3d& L) {
  if (!L.allFinite()) throw Error("PlaneGraph: non-finite sqrt information");
}

FactorId PlaneGraph::add_plane_measurement(PoseId pose, PlaneId plane, const Plane& z, const Eigen::Matrix3d& L) {
  impl_->check_pose(pose);
  plane = impl_->resolve(plane);
  if (!finite_plane(z)) throw Error("PlaneGraph::add_plane_measurement: non-finite measurement");
  check_sqrt_info3(L);
  Factor f;
  f.type = FactorType::kPlane;
  f.pose_a = pose;
  f.plane = plane;
  f.cost = std::make_unique<backend::PlaneMeasurementCost>(z, L, impl_->opt.plane_error);
  const int id = impl_->add_factor(std::move(f));
  impl_->poses[pose].factors.push_back(id);
  impl_->planes[plane].factors.push_back(id);
  return id;
}

FactorId PlaneGraph::add_plane_measurement(PoseId pose, PlaneId plane, const Plane& z, double distance) {
  if (!finite_plane(z) || !std::isfinite(distance))
    throw Error("PlaneGraph::add_plane_measurement: non-finite measurement or distance");
  return add_plane_measurement(pose, plane, z, plane_sqrt_info(z, distance));
}

Eigen::Matrix3d PlaneGraph::plane_sqrt_info(const Plane& z, double distance) const {
  return plane_sqrt_information(z, distance, impl_->opt.noise, impl_->opt.plane_error);
}

void PlaneGraph::set_plane_measurement(FactorId fid, const Plane& z, const Eigen::Matrix3d& L) {
  Factor& f = impl_->plane_factor(fid);
  if (!finite_plane(z)) throw Error("PlaneGraph::set_plane_measurement: non-finite measurement");
  check_sqrt_info3(L);
  static_cast<backend::PlaneMeasurementCost*>(f.cost.get())->set_measurement(z, L);
}

void PlaneGraph::set_plane_measurement(FactorId fid, const Plane& z) {
  Factor& f = impl_->plane_factor(fid);
  auto* c = static_cast<backend::PlaneMeasurementCost*>(f.cost.get());
  set_plane_measurement(fid, z, c->sqrt_info());
}

FactorId PlaneGraph::add_ground_edge(PoseId pose, PlaneId wall, const Eigen::Vector2d& p0, const Eigen::Vector2d& p1,
                                     const Eigen::Vector4d& K, double sigma_px) {
  impl_->check_pose(pose);
  wall = impl_->resolve(wall);
  if (!p0.allFinite() || !p1.allFinite() || !K.allFinite() || !(K(0) > 0) || !(K(1) > 0))
    throw Error("PlaneGraph::add_ground_edge: non-finite edge or bad intrinsics");
  if (!(sigma_px > 0)) throw Error("PlaneGraph::add_ground_edge: sigma_px must be > 0");
  Factor f;
  f.type = FactorType::kEdge;
  f.pose_a = pose;
  f.plane = wall;
  f.cost = std::make_unique<backend::GroundEdgeCost>(p0, p1, K, sigma_px);
  const int id = impl_->add_factor(std::move(f));
  impl_->poses[pose].factors.push_back(id);
  impl_->planes[wall].factors.push_back(id);
  return id;
}

FactorId PlaneGraph::add_top_edge(PoseId pose, PlaneId wall, const Eigen::Vector2d& p0, const Eigen::Vector2d& p1,
                                  const Eigen::Vector4d& K, double sigma_px, double initial_top) {
  impl_->check_pose(pose);
  wall = impl_->resolve(wall);
  if (!p0.allFinite() || !p1.allFinite() || !K.allFinite() || !(K(0) > 0) || !(K(1) > 0))
    throw Error("PlaneGraph::add_top_edge: non-finite edge or bad intrinsics");
  if (!(sigma_px > 0)) throw Error("PlaneGraph::add_top_edge: sigma_px must be > 0");
  PlaneNode& n = impl_->planes[impl_->top_root(wall)];
  if (!n.has_top) {
    if (!(std::isfinite(initial_top) && initial_top >= PlaneGraph::kMinTopHeight))
      throw Error("PlaneGraph::add_top_edge: the initial top height must be >= " + std::to_string(PlaneGraph::kMinTopHeight) + " m");
    n.top = initial_top;
    n.has_top = true;
  }
  Factor f;
  f.type = FactorType::kEdge;
  f.top_edge = true;
  f.pose_a = pose;
  f.plane = wall;
  f.cost = std::make_unique<backend::TopEdgeCost>(p0, p1, K, sigma_px);
  const int id = impl_->add_factor(std::move(f));
  impl_->poses[pose].factors.push_back(id);
  n.factors.push_back(id);
  return id;
}

FactorId PlaneGraph::add_vertical_prior(PlaneId plane, double sigma) {
  plane = impl_->resolve(plane);
  if (!(sigma > 0)) throw Error("PlaneGraph::add_vertical_prior: sigma must be > 0");
  Factor f;
  f.type = FactorType::kVertical;
  f.plane = plane;
  f.cost = std::make_unique<backend::VerticalPriorCost>(sigma);
  const int id = impl_->add_factor(std::move(f));
  impl_->planes[plane].factors.push_back(id);
  ++impl_->planes[plane].vertical_factors;
  return id;
}

bool PlaneGraph::has_vertical_prior(PlaneId plane) const { return impl_->planes[impl_->resolve(plane)].vertical_factors > 0; }

FactorId PlaneGraph::add_odometry(PoseId a, PoseId b, const SE3& T_a_b, const Matrix6d& L) {
  impl_->check_pose(a);
  impl_->check_pose(b);
  if (a == b) throw Error("PlaneGraph::add_odometry: a == b");
  if (!finite_se3(T_a_b) || !L.allFinite()) throw Error("PlaneGraph::add_odometry: non-finite input");
  Factor f;
  f.type = FactorType::kOdometry;
  f.pose_a = a;
  f.pose_b = b;
  f.cost = std::make_unique<backend::OdometryCost>(T_a_b, L);
  const int id = impl_->add_factor(std::move(f));
  impl_->poses[a].factors.push_back(id);
  impl_->poses[b].factors.push_back(id);
  return id;
}

FactorId PlaneGraph::add_pose_prior(PoseId pose, const SE3& prior, const Matrix6d& L) {
  impl_->check_pose(pose);
  if (!finite_se3(prior) || !L.allFinite()) throw Error("PlaneGraph::add_pose_prior: non-finite input");
  Factor f;
  f.type = FactorType::kPosePrior;
  f.pose_a = pose;
  f.cost = std::make_unique<backend::PosePriorCost>(prior, L);
  const int id = impl_->add_factor(std::move(f));
  impl_->poses[pose].factors.push_back(id);
  return id;
}

void PlaneGraph::remove_pose_prior(FactorId fid) {
  if (fid < 0 || fid >= static_cast<int>(impl_->factors.size()) || impl_->factors[fid].type != FactorType::kPosePrior)
    throw Error("PlaneGraph: " + std::to_string(fid) + " is not a pose prior");
  impl_->factors[fid].alive = false;
}

FactorId PlaneGraph::add_plane_prior(PlaneId plane, const Plane& prior, const Eigen::Matrix3d& L) {
  plane = impl_->resolve(plane);
  if (!finite_plane(prior)) throw Error("PlaneGraph::add_plane_prior: non-finite prior");
  check_sqrt_info3(L);
  Factor f;
  f.type = FactorType::kPlanePrior;
  f.plane = plane;
  f.cost = std::make_unique<backend::PlanePriorCost>(prior, L);
  const int id = impl_->add_factor(std::move(f));
  impl_->planes[plane].factors.push_back(id);
  ++impl_->planes[plane].prior_factors;
  return id;
}

FactorId PlaneGraph::add_ground_prior(PlaneId plane, double sigma_angle, double sigma_offset) {
  if (!(sigma_angle > 0 && sigma_offset > 0)) throw Error("PlaneGraph::add_ground_prior: sigmas must be > 0");
  const Plane ground(Eigen::Vector3d(0, 0, 1), 0.0);
  return add_plane_prior(plane, ground,
                         plane_sqrt_information(ground, sigma_angle, sigma_offset, PlaneErrorModel::kQuaternion));
}

int PlaneGraph::merge_planes(PlaneId keep, PlaneId drop) {
  keep = impl_->resolve(keep);
  drop = impl_->resolve(drop);
  if (keep == drop) return 0;
  PlaneNode& k = impl_->planes[keep];
  PlaneNode& d = impl_->planes[drop];
  // A pose's measurements of keep, by kind (plane, ground edge, top edge):
  // a pose that measured both landmarks keeps keep's, one of each kind, or
  // one image would count twice.
  std::set<std::tuple<int, int, bool>> measured;
  for (int fid : k.factors) {
    const Factor& f = impl_->factors[fid];
    if (f.alive && (f.type == FactorType::kPlane || f.type == FactorType::kEdge))
      measured.emplace(f.pose_a, static_cast<int>(f.type), f.top_edge);
  }
  int dropped = 0;
  for (int fid : d.factors) {
    Factor& f = impl_->factors[fid];
    if (!f.alive) continue;
    if ((f.type == FactorType::kPlanePrior && k.prior_factors > 0) ||
        (f.type == FactorType::kVertical && k.vertical_factors > 0)) {
      f.alive = false;  // one prior per landmark: a second would double-count
      continue;
    }
    if ((f.type == FactorType::kPlane || f.type == FactorType::kEdge) &&
        measured.count({f.pose_a, static_cast<int>(f.type), f.top_edge})) {
      f.alive = false;
      ++dropped;
      continue;
    }
    f.plane = keep;
    if (f.type == FactorType::kPlanePrior) ++k.prior_factors;
    if (f.type == FactorType::kVertical) ++k.vertical_factors;
    k.factors.push_back(fid);
  }
  impl_->tie(keep, drop);
  d.factors.clear();
  d.prior_factors = 0;
  d.vertical_factors = 0;
  d.merged_into = keep;
  return dropped;
}

PlaneId PlaneGraph::resolve(PlaneId id) const { return impl_->resolve(id); }

SolveSummary PlaneGraph::optimize_incremental() {
  const auto t0 = Clock::now();
  const double cpu0 = thread_cpu_ms();
  Impl& m = *impl_;
  const int N = static_cast<int>(m.poses.size());
  Impl::Selection sel;
  const int w0 = std::max(0, N - m.opt.window.window_poses);
  const int c0 = std::max(0, w0 - m.opt.window.context_poses);
  for (int i = w0; i < N; ++i) sel.var_poses.push_back(i);
  for (int i = c0; i < w0; ++i) sel.const_poses.push_back(i);

  // Variable planes: alive planes measured by window poses (ground fixed if asked).
  std::vector<char> plane_state(m.planes.size(), 0);  // 0 none, 1 variable, 2 constant
  for (int i = w0; i < N; ++i)
    for (int fid : m.poses[i].factors) {
      const Factor& f = m.factors[fid];
      if (!f.alive || (f.type != FactorType::kPlane && f.type != FactorType::kEdge) || plane_state[f.plane]) continue;
      const bool fixed = m.opt.window.fix_ground && m.planes[f.plane].prior_factors > 0;
      plane_state[f.plane] = fixed ? 2 : 1;
      (fixed ? sel.const_planes : sel.var_planes).push_back(f.plane);
    }
  bool anchored = !sel.const_poses.empty();
  std::unordered_set<int> used;
  for (int i = c0; i < N; ++i) {
    const bool in_window = i >= w0;
    for (int fid : m.poses[i].factors) {
      const Factor& f = m.factors[fid];
      if (!f.alive || used.count(fid)) continue;
      bool take = false;
      switch (f.type) {
        case FactorType::kPlane:
        case FactorType::kEdge:
          take = plane_state[f.plane] == 1 || (in_window && plane_state[f.plane] == 2);
          break;
        case FactorType::kOdometry: {
          const int o = f.pose_a == i ? f.pose_b : f.pose_a;
          take = o >= c0 && (in_window || o >= w0);
          break;
        }
        case FactorType::kPosePrior:
          take = in_window;
          anchored = anchored || take;
          break;
        case FactorType::kPlanePrior:
        case FactorType::kVertical:
          break;
      }
      if (take) {
        used.insert(fid);
        sel.factor_ids.push_back(fid);
      }
    }
  }
  for (int pl : sel.var_planes)
    for (int fid : m.planes[pl].factors)
      if (m.factors[fid].alive && m.factors[fid].type == FactorType::kPlanePrior) {
        sel.factor_ids.push_back(fid);
        anchored = true;
      } else if (m.factors[fid].alive && m.factors[fid].type == FactorType::kVertical) {
        sel.factor_ids.push_back(fid);
      }
  if (!anchored && !sel.var_poses.empty()) {
    // No prior and no fixed pose: hold the oldest window pose (gauge freedom).
    sel.const_poses.push_back(sel.var_poses.front());
    sel.var_poses.erase(sel.var_poses.begin());
  }
  SolveSummary s = m.solve(sel, false);
  // Include the selection above in the reported time.
  s.time_ms = ms_since(t0);
  s.cpu_ms = thread_cpu_ms() - cpu0;
  m.incremental_ms.push_back(s.time_ms);
  m.incremental_cpu_ms.push_back(s.cpu_ms);
  return s;
}

SolveSummary PlaneGraph::optimize_batch() {
  Impl& m = *impl_;
  Impl::Selection sel;
  bool anchored = false;
  for (int fid = 0; fid < static_cast<int>(m.factors.size()); ++fid) {
    const Factor& f = m.factors[fid];
    if (!f.alive) continue;
    sel.factor_ids.push_back(fid);
    // Any absolute factor pins the estimate (a ground prior alone leaves x, y
    // and yaw free, which LM's damping tolerates); else fix pose 0 (gauge).
    anchored = anchored || f.type == FactorType::kPosePrior || f.type == FactorType::kPlanePrior;
  }
  std::vector<char> seen(m.planes.size(), 0);
  for (int fid : sel.factor_ids) {
    const int pl = m.factors[fid].plane;
    if (pl >= 0 && !seen[pl]) {
      seen[pl] = 1;
      sel.var_planes.push_back(pl);
    }
  }
  std::sort(sel.var_planes.begin(), sel.var_planes.end());
  for (int i = 0; i < static_cast<int>(m.poses.size()); ++i) {
    if (m.poses[i].factors.empty()) continue;
    (!anchored && i == 0 ? sel.const_poses : sel.var_poses).push_back(i);
  }
  if (!anchored && sel.const_poses.empty() && !sel.var_poses.empty()) {
    sel.const_poses.push_back(sel.var_poses.front());
    sel.var_poses.erase(sel.var_poses.begin());
  }
  SolveSummary s = m.solve(sel, true);
  ++m.batch_solves;
  m.last_batch_ms = s.time_ms;
  m.total_batch_ms += s.time_ms;
  return s;
}

const SE3& PlaneGraph::pose(PoseId id) const {
  impl_->check_pose(id);
  return impl_->poses[id].T;
}
double PlaneGraph::stamp(PoseId id) const {
  impl_->check_pose(id);
  return impl_->poses[id].stamp;
}
void PlaneGraph::set_pose(PoseId id, const SE3& T) {
  impl_->check_pose(id);
  if (!finite_se3(T)) throw Error("PlaneGraph::set_pose: non-finite pose");
  impl_->poses[id].T = T;
}
const Plane& PlaneGraph::plane(PlaneId id) const { return impl_->planes[impl_->resolve(id)].p; }
void PlaneGraph::tie_tops(PlaneId a, PlaneId b) { impl_->tie(impl_->resolve(a), impl_->resolve(b)); }
std::optional<double> PlaneGraph::top_height(PlaneId id) const {
  const PlaneNode& n = impl_->planes[impl_->top_root(impl_->resolve(id))];
  return n.has_top ? std::optional<double>(n.top) : std::nullopt;
}
PlaneId PlaneGraph::top_group(PlaneId id) const { return impl_->top_root(impl_->resolve(id)); }
void PlaneGraph::set_plane(PlaneId id, const Plane& p) {
  if (!finite_plane(p)) throw Error("PlaneGraph::set_plane: non-finite plane");
  impl_->planes[impl_->resolve(id)].p = p;
}
PlaneLabel PlaneGraph::label(PlaneId id) const { return impl_->planes[impl_->resolve(id)].label; }
bool PlaneGraph::is_alive(PlaneId id) const {
  impl_->check_plane(id);
  return impl_->planes[id].merged_into < 0;
}
int PlaneGraph::num_poses() const { return static_cast<int>(impl_->poses.size()); }
int PlaneGraph::num_planes() const { return static_cast<int>(impl_->planes.size()); }

PlaneGraph::Measurement PlaneGraph::measurement(FactorId fid) const {
  Factor& f = impl_->plane_factor(fid);
  const auto* c = static_cast<const backend::PlaneMeasurementCost*>(f.cost.get());
  return Measurement{f.pose_a, f.plane, c->measurement(), c->sqrt_info()};
}

std::vector<FactorId> PlaneGraph::measurements_of_pose(PoseId pose) const {
  impl_->check_pose(pose);
  std::vector<FactorId> out;
  for (int fid : impl_->poses[pose].factors)
    if (impl_->factors[fid].alive && impl_->factors[fid].type == FactorType::kPlane) out.push_back(fid);
  return out;
}

PoseConstraint PlaneGraph::pose_constraint(PoseId pose) const {
  impl_->check_pose(pose);
  PoseConstraint c;
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  std::unordered_set<int> counted;  // a wall with a plane and an edge factor is one plane
  for (int fid : impl_->poses[pose].factors) {
    const Factor& f = impl_->factors[fid];
    if (!f.alive || (f.type != FactorType::kPlane && f.type != FactorType::kEdge)) continue;
    if (!counted.insert(f.plane).second) continue;
    const Eigen::Vector3d n = impl_->planes[f.plane].p.normal();
    A += n * n.transpose();
    ++c.num_planes;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(A);
  c.min_eigenvalue = std::max(0.0, es.eigenvalues()(0));
  c.weak_direction = es.eigenvectors().col(0);
  c.fully_constrained = c.min_eigenvalue > impl_->opt.min_normal_eigenvalue;
  return c;
}

GraphStats PlaneGraph::counts() const {
  const Impl& m = *impl_;
  GraphStats s;
  s.poses = static_cast<int>(m.poses.size());
  for (const PlaneNode& p : m.planes) (p.merged_into < 0 ? s.planes : s.merged_planes)++;
  for (const Factor& f : m.factors) {
    if (!f.alive) continue;
    ++s.factors;
    if (f.type == FactorType::kPlane) ++s.plane_factors;
    else if (f.type == FactorType::kEdge) ++s.edge_factors;
    else if (f.type == FactorType::kOdometry) ++s.odometry_factors;
    else ++s.prior_factors;
  }
  return s;
}

GraphStats PlaneGraph::stats() const {
  const Impl& m = *impl_;
  GraphStats s = counts();
  for (int i = 0; i < s.poses; ++i)
    if (!pose_constraint(i).fully_constrained) ++s.underconstrained_keyframes;
  s.incremental_solves = static_cast<int>(m.incremental_ms.size());
  s.batch_solves = m.batch_solves;
  s.failed_solves = m.failed_solves;
  if (!m.incremental_ms.empty()) {
    s.last_incremental_ms = m.incremental_ms.back();
    double sum = 0;
    for (double t : m.incremental_ms) {
      sum += t;
      s.max_incremental_ms = std::max(s.max_incremental_ms, t);
    }
    s.mean_incremental_ms = sum / m.incremental_ms.size();
    sum = 0;
    for (double t : m.incremental_cpu_ms) {
      sum += t;
      s.max_incremental_cpu_ms = std::max(s.max_incremental_cpu_ms, t);
    }
    s.mean_incremental_cpu_ms = sum / m.incremental_cpu_ms.size();
  }
  s.last_batch_ms = m.last_batch_ms;
  s.total_batch_ms = m.total_batch_ms;
  return s;
}

const PlaneGraphOptions& PlaneGraph::options() const { return impl_->opt; }

}  // namespace popslam
