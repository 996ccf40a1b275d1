#pragma once
// Ground-edge reprojection factor (popslam's addition to Pop-up SLAM).
//
// The paper measures a wall through its pop-up plane pi_c, computed from the
// 2D ground-wall edge with the current estimate of the camera's roll, pitch
// and height (Sec. III-C, IV-B). Re-popping at the estimate makes that
// measurement agree with whatever attitude the estimate has: roll, pitch and
// height are then only held by the motion model, and drift. Measuring the
// edge itself removes the circularity: the wall landmark meets the floor
// (world z = 0) in a 3D line, whose image at pose T must pass through the
// detected edge's endpoints. The residual is the signed pixel distance of
// each endpoint to that projected line, so the wall's yaw and offset and the
// camera's full pose all enter (the wall's tilt does not: a vertical prior,
// backend/factors.h VerticalPriorCost, holds it).
//
// Image of the line: in the camera frame the wall is u_w = T^T pi_w =
// (n_w, d_w) and the floor u_g = (n_g, d_g); the plane through the camera
// centre that contains their intersection has normal m = d_g n_w - d_w n_g,
// and the image line is l = K^-T m (pixels). r_i = l . (p_i, 1) / |l_xy|.
#include <ceres/sized_cost_function.h>

#include <Eigen/Core>

#include "popslam/geometry/plane.h"
#include "popslam/geometry/se3.h"

namespace popslam::backend {

/// Pinhole intrinsics (fx, fy, cx, cy) of the image the edge was detected in.
using Intrinsics = Eigen::Vector4d;

/// Signed distances [px] of p0 and p1 to the image of wall ∩ {z = height}
/// (height 0: the floor contact; > 0: a horizontal edge on the wall, an
/// object face's top), with Jacobians w.r.t. the right pose perturbation
/// (2x6), the wall's left tangent (2x3) and the height (2x1). The plane
/// z = height enters like the floor, with camera-frame offset t_z - height.
/// Returns NaN when the line's image is undefined (the line passes through
/// the camera centre or lies in the camera's principal plane).
Eigen::Vector2d ground_edge_error(const SE3& T_world_cam, const Plane& wall_world, const Eigen::Vector2d& p0,
                                  const Eigen::Vector2d& p1, const Intrinsics& K,
                                  Eigen::Matrix<double, 2, 6>* J_pose = nullptr,
                                  Eigen::Matrix<double, 2, 3>* J_plane = nullptr, double height = 0.0,
                                  Eigen::Vector2d* J_height = nullptr);

/// Residual = ground_edge_error / sigma_px.
class GroundEdgeCost final : public ceres::SizedCostFunction<2, 7, 4> {
 public:
  GroundEdgeCost(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, const Intrinsics& K, double sigma_px)
      : p0_(p0), p1_(p1), K_(K), w_(1.0 / sigma_px) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;
  void set_edge(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1) {
    p0_ = p0;
    p1_ = p1;
  }

 private:
  Eigen::Vector2d p0_, p1_;
  Intrinsics K_;
  double w_;
};

/// Top edge of an object face: ground_edge_error at the height held by a
/// third parameter block (the landmark's top height, estimated with it).
class TopEdgeCost final : public ceres::SizedCostFunction<2, 7, 4, 1> {
 public:
  TopEdgeCost(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, const Intrinsics& K, double sigma_px)
      : p0_(p0), p1_(p1), K_(K), w_(1.0 / sigma_px) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  Eigen::Vector2d p0_, p1_;
  Intrinsics K_;
  double w_;
};

}  // namespace popslam::backend
