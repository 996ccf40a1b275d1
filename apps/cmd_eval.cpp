// popslam eval ate | rpe: thin wrappers over eval/ate.h and eval/rpe.h.
#include <iostream>
#include <memory>
#include <string>

#include "commands.h"
#include "popslam/eval/ate.h"
#include "popslam/eval/rpe.h"

namespace popslam::cli {
namespace {

struct EvalArgs {
  std::string gt, est, format = "tum", align = enum_name(AteOptions{}.align), delta_unit;
  bool json = false;
  AteOptions ate;
  RpeOptions rpe;
};

void add_common(CLI::App* cmd, EvalArgs& a, double& max_diff) {
  cmd->add_option("--gt", a.gt, "ground-truth trajectory file")->required();
  cmd->add_option("--est", a.est, "estimated trajectory file")->required();
  cmd->add_option("--max-diff", max_diff, "max |t_gt - t_est| to associate two poses [s] (TUM associate.py)")
      ->check(above(0))
      ->capture_default_str();
  cmd->add_option("--format", a.format, "file format of both files: tum (t tx ty tz qx qy qz qw), kitti "
                                        "(3x4 row-major, pose i at t = i), euroc (ns, p xyz, q wxyz)")
      ->check(CLI::IsMember({"tum", "kitti", "euroc"}))
      ->capture_default_str();
  cmd->add_flag("--json", a.json, "print one JSON object instead of text lines");
}

}  // namespace

void add_eval_commands(CLI::App& app) {
  auto* eval = app.add_subcommand("eval", "trajectory evaluation against ground truth (TUM ATE / RPE)");
  eval->require_subcommand(1);
  auto a = std::make_shared<EvalArgs>();

  auto* ate = eval->add_subcommand(
      "ate",
      "absolute trajectory error (TUM evaluate_ate.py): associate stamps (associate.py), align estimated to GT "
      "positions, e_i = |p_gt - (s R p_est + t)|; prints rmse mean median std min max [m], pairs, scale, "
      "gt_length (GT path length over associated poses) [m]");
  add_common(ate, *a, a->ate.max_diff);
  ate->add_option("--align", a->align, "none | se3 (Horn/Kabsch) | sim3 (Umeyama, with scale)")
      ->check(CLI::IsMember({"none", "se3", "sim3"}))
      ->capture_default_str();
  ate->callback([a] {
    a->ate.align = parse_enum<AlignMode>(a->align, "--align");
    const AteResult r = evaluate_ate_files(a->gt, a->est, parse_trajectory_format(a->format), a->ate);
    std::cout << ate_report(r, a->json);
  });

  auto* rpe = eval->add_subcommand(
      "rpe",
      "relative pose error (TUM evaluate_rpe.py --fixed_delta) after associating stamps (associate.py). On the "
      "associated poses k = 0..n-1 (estimate-time order), for each i, j = the k whose index (f: k, s: estimate "
      "stamp, m: distance travelled by the estimate) is closest to index_i + delta (ties: lower k); pairs with "
      "j = n-1 (as evaluate_rpe.py) or j <= i are dropped. E = (P_j^-1 P_i)^-1 (Q_j^-1 Q_i) with P estimate, Q GT; prints "
      "rmse mean median std min max of |t(E)| [m] and angle(E) [deg], and pairs");
  add_common(rpe, *a, a->rpe.max_diff);
  rpe->add_option("--delta", a->rpe.delta, "pair spacing in --delta-unit (integer for f)")
      ->required()
      ->check(above(0));
  rpe->add_option("--delta-unit", a->delta_unit, "f (frames) | s (seconds) | m (metres of the estimate)")
      ->required()
      ->check(CLI::IsMember({"f", "s", "m"}));
  rpe->callback([a] {
    a->rpe.delta_unit = parse_enum<DeltaUnit>(a->delta_unit, "--delta-unit");
    const RpeResult r = evaluate_rpe_files(a->gt, a->est, parse_trajectory_format(a->format), a->rpe);
    std::cout << rpe_report(r, a->json);
  });
}

}  // namespace popslam::cli
