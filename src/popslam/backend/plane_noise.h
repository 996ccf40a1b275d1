#pragma once
// Plane measurement noise with physical units (Pop-up SLAM Sec. IV-B: "the
// covariance grows with the distance to the camera").
//
// A popped-up plane is uncertain in its normal (angle, [rad]) and its offset
// (distance along the normal, [m]). Walls come from ground edges: a pitch
// error dtheta moves a ground point at depth z by ~ z^2 dtheta / h, so the
// offset sigma grows quadratically with the distance; the normal sigma grows
// linearly (edge direction error). The authors' unitless model (reference
// section 1.7: sigma = (clamp(d,3,8) - 1) * mul + 5, isotropic on the S^3
// error) is replaced by:
//
//   dist        = clamp(distance, min_distance, max_distance)
//   sigma_angle = angle0 + angle_per_m * dist                       [rad]
//   sigma_off   = offset0 + offset_per_m2 * dist^2                  [m]
//
// and mapped exactly (to first order) onto whichever error the factor uses
// (plane_sqrt_information), so both error models see the same information.
#include <Eigen/Core>
#include <array>

#include "popslam/core/enum_names.h"
#include "popslam/geometry/plane.h"

namespace popslam {

/// Which 3-vector error the plane measurement factor uses (docs/backend.md).
enum class PlaneErrorModel {
  kQuaternion,    ///< Log(q(h) q(z)^-1) on S^3 (Kaess 2015, the paper's choice)
  kNormalOffset,  ///< [normal tangent error; offset error] (GTSAM OrientedPlane3)
};

constexpr std::array<EnumName<PlaneErrorModel>, 2> enum_names(PlaneErrorModel) {
  return {{{"quaternion", PlaneErrorModel::kQuaternion}, {"normal_offset", PlaneErrorModel::kNormalOffset}}};
}

struct PlaneNoiseOptions {
  double angle0_deg = 1.0;
  double angle_per_m_deg = 0.5;
  double offset0 = 0.02;
  double offset_per_m2 = 0.01;
  double min_distance = 0.5;
  double max_distance = 10.0;

  template <class V>
  void visit(V& v) {
    v("angle0_deg", angle0_deg, "normal sigma at zero distance [deg]");
    v("angle_per_m_deg", angle_per_m_deg, "normal sigma growth per metre of camera-plane distance [deg/m]");
    v("offset0", offset0, "offset sigma at zero distance [m]");
    v("offset_per_m2", offset_per_m2, "offset sigma growth per squared metre of distance (~ pitch sigma / camera height) [1/m]");
    v("min_distance", min_distance, "distances are clamped to at least this [m]");
    v("max_distance", max_distance, "distances are clamped to at most this [m]");
  }
  void check() const;

  double sigma_angle(double distance) const;   ///< [rad]
  double sigma_offset(double distance) const;  ///< [m]
};

/// Upper-triangular-free square root L of the information (L^T L = Sigma_e^-1)
/// of the chosen error at measurement z, for independent noise of
/// sigma_angle [rad] on both normal directions and sigma_offset [m] on the
/// offset of z's unit-normal form.
Eigen::Matrix3d plane_sqrt_information(const Plane& z, double sigma_angle, double sigma_offset,
                                       PlaneErrorModel model);

/// Same, with the sigmas from the distance model.
Eigen::Matrix3d plane_sqrt_information(const Plane& z, double distance, const PlaneNoiseOptions& noise,
                                       PlaneErrorModel model);

/// Diagonal 6x6 sqrt information for a pose error (rho, omega):
/// sigma_xyz [m] for rho and sigma_rpy [rad] for omega.
Eigen::Matrix<double, 6, 6> pose_sqrt_information(const Eigen::Vector3d& sigma_xyz, const Eigen::Vector3d& sigma_rpy);

}  // namespace popslam
