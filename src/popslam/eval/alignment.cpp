#include "popslam/eval/alignment.h"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "popslam/core/error.h"

namespace popslam {

PointAlignment align_points(const Eigen::Matrix3Xd& est, const Eigen::Matrix3Xd& gt, AlignMode mode) {
  if (est.cols() != gt.cols()) throw Error("align_points: point sets differ in size");
  PointAlignment a;
  if (mode == AlignMode::kNone) return a;
  const Eigen::Index n = est.cols();
  if (n < 3)
    throw Error(std::string(enum_name(mode)) + " alignment needs at least 3 associated poses, got " +
                std::to_string(n));
  const Eigen::Vector3d mu_e = est.rowwise().mean();
  const Eigen::Vector3d mu_g = gt.rowwise().mean();
  const Eigen::Matrix3Xd de = est.colwise() - mu_e;
  const Eigen::Matrix3Xd dg = gt.colwise() - mu_g;
  const Eigen::Matrix3d C = dg * de.transpose() / static_cast<double>(n);
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(C, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d& U = svd.matrixU();
  const Eigen::Matrix3d& V = svd.matrixV();
  Eigen::Vector3d S(1, 1, 1);
  if (U.determinant() * V.determinant() < 0) S(2) = -1;  // best proper rotation, not a reflection
  a.R = U * S.asDiagonal() * V.transpose();
  if (mode == AlignMode::kSim3) {
    const double var_e = de.squaredNorm() / static_cast<double>(n);
    // Relative to the GT spread so that the test is unit-free.
    const double var_g = dg.squaredNorm() / static_cast<double>(n);
    // s -> 0 maps any estimate onto the GT centroid with an rmse equal to the
    // GT's RMS spread, so a GT that does not spread beyond 1 um (or beyond the
    // rounding of its coordinates) makes every estimate score perfectly.
    const double noise = 1e-6 + 1e-12 * gt.cwiseAbs().maxCoeff();
    if (!(std::sqrt(var_g) > noise)) {
      std::ostringstream os;
      os << "sim3 alignment: the ground-truth positions do not spread (RMS " << std::sqrt(var_g)
         << " m about their mean), scale is undetermined";
      throw DegenerateGroundTruth(os.str());
    }
    if (!(var_e > 1e-20 * std::max(1.0, var_g)))
      throw Error("sim3 alignment: estimated positions do not spread, scale is undetermined");
    a.s = svd.singularValues().dot(S) / var_e;
  }
  a.t = mu_g - a.s * (a.R * mu_e);
  return a;
}

}  // namespace popslam
