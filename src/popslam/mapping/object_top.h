#pragma once
// The top surface of an object whose faces the map holds (TUM cabinet: four
// faces sharing one estimated top height). The pop-up has no label for a
// horizontal surface above the floor: a cabinet's top seen from above passes
// a colour floor test and is popped on the floor, 0.57 m too low (1.3-2 m too
// far at TUM cabinet keyframes 13, 14, 53). A floor pixel whose ray meets the
// object's top rectangle before the floor cannot see the floor: the top hides
// it. The rectangle lies in the frame of the faces' normals, between each
// axis's two opposite sides (or one side and the faces' extent), so it needs
// faces of two directions: one face bounds no depth.
#include <Eigen/Core>
#include <array>
#include <optional>
#include <vector>

#include "popslam/geometry/se3.h"
#include "popslam/mapping/landmark_map.h"

namespace popslam {

struct ObjectTop {
  Eigen::Vector2d axis_u, axis_v;  // horizontal unit axes (world xy): along a face and its normal
  double u0 = 0, u1 = 0, v0 = 0, v1 = 0;  // the rectangle's extent along them [m]
  double height = 0;               // the top's world z [m]
  /// The rectangle's corners in the world, counter-clockwise from above.
  std::array<Eigen::Vector3d, 4> corners() const;
};

/// One rectangle per top group (Landmark::top_group) of wall landmarks with a
/// top height, whose faces' horizontal normals span two directions at least
/// min_angle_deg apart and that has two faces facing each other (a corner
/// alone could be a folded panel); faces without a polygon do not count. A
/// group gives none where its map drifted: faces of one side 0.1 m apart
/// (one face mapped twice), opposite sides within 5 cm (or facing away from
/// each other: nothing between them), or a face 1.5 x longer than the
/// object's side along it.
std::vector<ObjectTop> object_tops(const std::vector<Landmark>& landmarks, double min_angle_deg = 45.0);

/// The ray parameter s > 0 at which C + s r (world, r need not be unit)
/// meets the nearest top, from above, inside its rectangle; nullopt if none.
std::optional<double> hit_object_top(const std::vector<ObjectTop>& tops, const Eigen::Vector3d& C,
                                     const Eigen::Vector3d& r);

/// The camera-z depth z of a floor point on the camera ray ray_cam (z = 1)
/// from T_world_cam, or that of the nearest top the ray meets before it.
double floor_depth_before_tops(const std::vector<ObjectTop>& tops, const SE3& T_world_cam, const Eigen::Vector3d& ray_cam,
                               double z);

}  // namespace popslam
