#pragma once
// The plane map and its factor graph (Pop-up SLAM Sec. IV): association of a
// keyframe's pop-up planes with the landmarks (Sec. IV-C), its factors with
// their noise models (odometry, priors, plane measurements whose noise grows
// with the range, ground-edge and top-edge terms), the solve, and the
// re-pop-up of every stored measurement at the optimised poses (Sec. IV-B).
#include <map>
#include <optional>
#include <utility>
#include <vector>

#include "popslam/backend/plane_graph.h"
#include "popslam/geometry/camera.h"
#include "popslam/mapping/landmark_map.h"
#include "popslam/mapping/object_top.h"
#include "popslam/pipeline/keyframe_store.h"
#include "popslam/pipeline/slam_options.h"
#include "popslam/pipeline/slam_stats.h"
#include "popslam/popup/popup_model.h"

namespace popslam {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

/// Range [m] from the camera centre to the centre of a wall of full_height
/// standing on its ground edge (polygon_world[0..1]; at least the
/// perpendicular distance), whatever the height its polygon was cut at;
/// other planes: their distance_to_camera. The plane measurement noise grows
/// with it (Sec. IV-B).
double measurement_range(const PoppedPlane& p, const SE3& T_world_cam, double full_height);
/// True for a wall whose sine of the viewing angle, distance_to_camera over
/// the range to the nearest point of its ground edge, is below
/// sin(min_view_angle_deg): seen nearly edge-on all along, its pop-up normal
/// is ill-conditioned. (The nearest point, not the polygon centre: a corridor
/// side wall starts beside the camera and is well conditioned although its
/// centre is far down the corridor.)
bool wall_too_oblique(const Camera& cam, const PoppedPlane& p, const SE3& T_world_cam, double min_view_angle_deg);

/// A relative-pose factor T_from^-1 T_to = T_from_to with its square-root information.
struct MotionFactor {
  PoseId from = -1;
  SE3 T_from_to;
  Matrix6d sqrt_info = Matrix6d::Zero();
};

/// A keyframe's good pop-up planes and the landmark each was associated with.
struct PlaneAssociation {
  std::vector<PoppedPlane> planes;    // the measurements kept
  std::vector<int> plane_of_model;    // model plane index -> planes index (-1: not kept)
  std::vector<int> landmark;          // per kept plane, -1 = new
  int oblique = 0;                    // walls dropped as seen nearly edge-on
};

/// What one keyframe's plane measurements did to the map.
struct PlaneUpdate {
  int planes_new = 0, planes_associated = 0;
  bool has_ground = false;
};

class GraphBuilder {
 public:
  GraphBuilder(const Camera& cam, const SlamOptions& opt);

  /// Good, finite planes of the model, without the edge-on walls, associated
  /// with the map's landmarks at T_pred (one ground landmark at most).
  PlaneAssociation associate(const PopupModel& model, const SE3& T_pred, int k) const;

  PoseId add_pose(const SE3& T_pred, double stamp) { return graph_.add_pose(T_pred, stamp); }
  void add_motion(PoseId to, const MotionFactor& f) { graph_.add_odometry(f.from, to, f.T_from_to, f.sqrt_info); }
  FactorId add_pose_prior(PoseId pose, const SE3& P, const Matrix6d& L) { return graph_.add_pose_prior(pose, P, L); }
  /// A prior holding the camera height of T_pred at h0 (motion.height_prior_sigma).
  void add_height_prior(PoseId pose, const SE3& T_pred, double h0);
  /// Landmarks for kf's planes (new ones created) and their factors: plane
  /// measurements, ground-edge and top-edge terms. Fills kf.landmark, kf.factor.
  PlaneUpdate add_planes(int k, Keyframe& kf, const std::vector<int>& landmark, const SE3& T_pred, SlamStats& stats);

  /// Incremental or batch solve; a failed one keeps the estimate (counted).
  void solve(bool batch, SlamStats& stats);
  /// Re-pop-up every stored measurement at the current poses and update the
  /// factors (Sec. IV-B).
  void re_pop_all(KeyframeStore& kfs);
  /// The map's planes from the graph's landmarks.
  void pull_planes(SlamStats& stats);
  /// Landmark drop is keep (a loop's ends, loop_plane_merger.h): merged in the
  /// graph and the map, the keyframes' planes re-pointed to keep. Returns the
  /// measurements dropped as double (PlaneGraph::merge_planes).
  int merge_landmarks(int keep, int drop, KeyframeStore& kfs);
  /// A landmark's top height, if its top edges measured one.
  std::optional<double> top_height(int landmark) const {
    return graph_.top_height(graph_plane_[static_cast<std::size_t>(landmark)]);
  }
  /// The map's extents rebuilt from the keyframes' re-popped polygons.
  void rebuild_extents(const KeyframeStore& kfs) { map_ = rebuilt_extents(map_, kfs, nullptr); }

  /// The map's landmarks with each face's estimated top height and, with
  /// groups, the top variable it shares: what object_tops() needs.
  std::vector<Landmark> landmarks_with_tops(bool groups) const;
  /// The objects' tops at the current estimate, the faces with a top bounded
  /// by their re-popped polygons (the map's hulls over-grow as poses drift).
  std::vector<ObjectTop> current_object_tops(const KeyframeStore& kfs) const;

  /// The noise of a plane measurement popped at T (grows with its range).
  Eigen::Matrix3d sqrt_info(const PoppedPlane& p, const SE3& T) const;

  const PlaneGraph& graph() const { return graph_; }
  PlaneGraph& graph() { return graph_; }
  const LandmarkMap& map() const { return map_; }
  SE3 pose(PoseId id) const { return graph_.pose(id); }

 private:
  // Top edges of landmarks without a top yet, waiting for a second keyframe
  // that agrees (top_edges.confirm).
  struct PendingTop {
    PoseId pose;
    Eigen::Vector2d a, b;
    double top;
  };
  void add_top_edge(int k, Keyframe& kf, std::size_t i, int id, PlaneId gid, const SE3& T_pred, SlamStats& stats);

  Camera cam_;
  const SlamOptions& opt_;
  PlaneGraph graph_;
  LandmarkMap map_;
  std::vector<PlaneId> graph_plane_;  // per landmark id
  std::map<PlaneId, std::vector<PendingTop>> pending_tops_;
};

}  // namespace popslam
