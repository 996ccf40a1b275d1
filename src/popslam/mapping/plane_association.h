#pragma once
// Plane data association, Pop-up SLAM Sec. IV-C: "the difference between
// plane normals, plane distance to each other and projection overlapping
// between planes. Outlier matches are first removed by thresholds of the three
// metrics. Then the best match is selected based on a weighted sum of them."
//
// Metrics of a measurement m (world plane from the predicted pose) against a
// landmark L of the same label:
//  - angle   alpha = angle between the signed world normals [deg];
//  - distance delta = |pi_L . c_m|, c_m the centroid of m's 3D polygon [m];
//  - overlap: both polygons projected onto L's horizontal in-plane axis (walls)
//    give intervals A (landmark extent) and B (measurement); overlap =
//    |A n B| / min(|A|, |B|) in [0, 1], gap = distance between A and B when
//    they do not intersect [m]. Ground and ceiling are unbounded: overlap 1.
// score = w_angle alpha / max_angle + w_distance delta + w_overlap (1 - overlap),
// the lowest wins; one measurement per landmark per frame (greedy on the
// global score list, ties broken by index); unmatched measurements are new.
// Defaults: the tum_far column of the authors' release (angle 35 deg, plane
// distance 2 m, overlap test off; score weights 3/max_angle, 1/4 per metre, 1).
#include <optional>
#include <vector>

#include "popslam/mapping/landmark_map.h"

namespace popslam {

struct AssociationOptions {
  // 10 deg / 0.7 m: wider gates merged object faces and walls into one
  // landmark, narrower lost far walls (docs/experiments/walls_and_association.md).
  double max_angle_deg = 10.0;
  double max_distance = 0.7;
  double min_overlap = -1.0;
  double max_gap = 1.5;
  int max_age = 1000;
  double w_angle = 3.0;
  double w_distance = 0.25;
  double w_overlap = 1.0;

  template <class V>
  void visit(V& v) {
    v("max_angle_deg", max_angle_deg, "reject a match whose world normals differ by more than this [deg]");
    v("max_distance", max_distance, "reject a match whose measured polygon centre is farther than this from the landmark plane [m]");
    v("min_overlap", min_overlap, "reject a wall match whose projected overlap is below this [0..1] (< 0 = off)");
    v("max_gap", max_gap, "reject a wall match whose projected extents are farther apart than this along the wall [m] (< 0 = off)");
    v("max_age", max_age, "only landmarks seen within this many keyframes are candidates");
    v("w_angle", w_angle, "score weight of angle / max_angle_deg");
    v("w_distance", w_distance, "score weight of the plane distance [1/m]");
    v("w_overlap", w_overlap, "score weight of (1 - overlap)");
  }
  void check() const;
};

/// A plane measurement expressed in the world with the predicted pose.
struct PlaneObservation {
  PlaneLabel label = PlaneLabel::kNone;
  Plane plane_world;
  std::vector<Eigen::Vector3d> polygon_world;
};

struct MatchMetrics {
  double angle_deg = 0;
  double distance = 0;
  double overlap = 1;
  double gap = 0;
  double score = 0;
};

/// Metrics and score of m against L; nullopt when the labels differ or any
/// threshold rejects the pair (or a metric is not finite).
std::optional<MatchMetrics> match_plane(const PlaneObservation& m, const Landmark& L,
                                        const AssociationOptions& opt);

/// For each measurement the landmark id it observes, or -1 for a new
/// landmark. Landmarks with last_seen < keyframe - max_age are skipped.
std::vector<int> associate_planes(const std::vector<PlaneObservation>& measurements, const LandmarkMap& map,
                                  int keyframe, const AssociationOptions& opt);

}  // namespace popslam
