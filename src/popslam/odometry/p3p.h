#pragma once
// Absolute pose from three points (the minimal sample of pnp_ransac.h),
// solved in closed form after Persson and Nordberg's "Lambda Twist" (ECCV
// 2018): the three distance equations in the point depths lambda span a
// pencil of conics; its degenerate member, found from a cubic, splits into
// two planes, and each plane meets the conics in at most two points. The
// depths are polished by Gauss-Newton and the pose follows from the three
// point pairs. Replaces cv::solveP3P (AP3P), whose wrapper cost 13 us per
// call (Mat conversions, Rodrigues) where the algebra needs well under one.
#include <Eigen/Core>
#include <array>

namespace popslam {

struct P3pSolution {
  Eigen::Matrix3d R;  // p_cam = R X + t
  Eigen::Vector3d t;
};

/// X: three world points; y: the rays they are seen along in the camera
/// (any length, pointing forward). Fills out[0..n) and returns n in [0, 4];
/// 0 for degenerate samples (coincident or collinear points, parallel rays).
int solve_p3p(const std::array<Eigen::Vector3d, 3>& X, const std::array<Eigen::Vector3d, 3>& y,
              std::array<P3pSolution, 4>& out);

}  // namespace popslam
