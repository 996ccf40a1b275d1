#pragma once
// The plane landmarks of the map (Pop-up SLAM Sec. IV-A): world plane, label,
// the accumulated 3D extent of every observation and bookkeeping for data
// association (Sec. IV-C). Value type; the factor graph holds the estimates
// and the pipeline copies them back here after each optimisation.
#include <Eigen/Core>
#include <vector>

#include "popslam/geometry/plane.h"
#include "popslam/geometry/plane_label.h"

namespace popslam {

struct Landmark {
  int id = -1;
  PlaneLabel label = PlaneLabel::kNone;
  /// Current estimate, normal oriented as the first observation's normal
  /// (pi and -pi are the same plane; association compares signed normals).
  Plane plane_world;
  Eigen::Vector3d normal_hint = Eigen::Vector3d::UnitZ();
  /// Convex hull (in the plane) of every observed polygon, as world points
  /// lying on plane_world. Only used for association overlap and output.
  std::vector<Eigen::Vector3d> polygon_world;
  int observations = 0;
  int first_seen = -1;  // keyframe index
  int last_seen = -1;   // keyframe index
  /// An object face's top height [m] as the back end estimated it (its top
  /// edges); 0 = none (a wall). Set on the final map only.
  double top_height = 0;
  /// Faces of one object share one top variable: its group id (-1 = none).
  /// Set on the final map only.
  int top_group = -1;
  /// The landmark this one was merged into (LandmarkMap::merge), -1 = alive.
  /// A merged landmark keeps its id and plane, has no extent, and takes no
  /// part in association or the outputs.
  int merged_into = -1;
};

/// An orthonormal in-plane basis (e1, e2) for a plane normal: for near-vertical
/// walls e1 is horizontal along the wall and e2 is world up; otherwise e1, e2
/// follow world x, y projected onto the plane.
void plane_basis(const Eigen::Vector3d& normal, Eigen::Vector3d& e1, Eigen::Vector3d& e2);

/// Projects X orthogonally onto the plane.
Eigen::Vector3d project_onto(const Plane& plane, const Eigen::Vector3d& X);

/// Convex hull (counter-clockwise, no collinear points) of 2D points by
/// Andrew's monotone chain; deterministic for equal input.
std::vector<Eigen::Vector2d> convex_hull(std::vector<Eigen::Vector2d> pts);

class LandmarkMap {
 public:
  /// Adds a landmark from its first observation; returns its id (ids are
  /// consecutive from 0 and never reused).
  int add(PlaneLabel label, const Plane& plane_world, const std::vector<Eigen::Vector3d>& polygon,
          int keyframe);
  /// Records an observation: grows the accumulated extent, counts it.
  void observe(int id, const std::vector<Eigen::Vector3d>& polygon, int keyframe);
  /// drop is the same plane as keep (a loop's two ends): its extent and
  /// observations join keep's and drop is marked merged_into = keep.
  void merge(int keep, int drop);
  /// Replaces the plane estimate (keeps the sign of normal_hint) and
  /// re-projects the accumulated extent onto it. Non-finite planes are ignored.
  void set_plane(int id, const Plane& plane_world);

  const Landmark& at(int id) const { return landmarks_.at(static_cast<std::size_t>(id)); }
  const std::vector<Landmark>& landmarks() const { return landmarks_; }
  std::size_t size() const { return landmarks_.size(); }
  /// Id of the (single) ground landmark, -1 before the ground was seen.
  int ground_id() const { return ground_id_; }

 private:
  void merge_extent(Landmark& lm, const std::vector<Eigen::Vector3d>& polygon) const;
  std::vector<Landmark> landmarks_;
  int ground_id_ = -1;
};

}  // namespace popslam
