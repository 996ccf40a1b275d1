#pragma once
// Least-squares alignment of an estimated point set to ground truth, as used
// for the absolute trajectory error.
//
// Finds (s, R, t) minimising sum_i || gt_i - (s R est_i + t) ||^2:
//  - kNone: s = 1, R = I, t = 0 (the estimate is already in the GT frame);
//  - kSe3 : s = 1; Horn/Kabsch rotation by SVD (as TUM evaluate_ate.py);
//  - kSim3: Umeyama (IEEE PAMI 1991, eqs. 38-42), with scale.
// With C = (1/n) sum (gt_i - mu_gt)(est_i - mu_est)^T = U D V^T,
// S = diag(1, 1, -1) if det(U) det(V) < 0 (reflection fix) else I,
// R = U S V^T, s = tr(D S) / sigma_est^2 (sim3 only), t = mu_gt - s R mu_est.
#include <Eigen/Core>
#include <array>

#include "popslam/core/enum_names.h"
#include "popslam/core/error.h"

namespace popslam {

enum class AlignMode { kNone, kSe3, kSim3 };
constexpr std::array<EnumName<AlignMode>, 3> enum_names(AlignMode) {
  return {{{"none", AlignMode::kNone}, {"se3", AlignMode::kSe3}, {"sim3", AlignMode::kSim3}}};
}

/// p_gt ~ s R p_est + t.
struct PointAlignment {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  double s = 1.0;
  Eigen::Vector3d apply(const Eigen::Vector3d& p) const { return s * (R * p) + t; }
};

/// The GT points do not spread (kSim3): the fault is the ground truth's.
class DegenerateGroundTruth : public Error {
 public:
  using Error::Error;
};

/// est and gt are 3xN with the same N. kSe3/kSim3 need N >= 3, and kSim3 needs
/// the estimate points to spread (non-zero variance) and the GT points to
/// spread beyond 1e-6 m RMS (DegenerateGroundTruth); otherwise throws
/// popslam::Error (the rotation or scale would be undetermined).
PointAlignment align_points(const Eigen::Matrix3Xd& est, const Eigen::Matrix3Xd& gt, AlignMode mode);

}  // namespace popslam
