#pragma once
// Plane landmarks merged after a loop (Pop-up SLAM Sec. IV-D): once the
// loop's batch solve has taken the drift out, a wall seen at both ends of the
// loop is often two landmarks (the drifted prediction put the second view
// off the old one). Landmarks of one label near the two ends that are now the
// same plane (normals, offsets, overlapping extents at the corrected poses)
// become one: the measurements move to the older one, a keyframe that
// measured both keeping one of each kind (PlaneGraph::merge_planes).
#include <vector>

#include "popslam/mapping/landmark_map.h"
#include "popslam/pipeline/graph_builder.h"
#include "popslam/pipeline/keyframe_store.h"
#include "popslam/pipeline/slam_options.h"
#include "popslam/pipeline/slam_stats.h"

namespace popslam {

/// a and b (alive, one label, not the ground) are the same plane: oriented
/// normals within opt.max_angle_deg, each extent's centre within
/// opt.max_offset of the other plane, and the extents, in a's plane,
/// overlapping by opt.min_overlap along both in-plane axes. The extents are
/// the polygons as given (the caller's, at the corrected poses).
bool same_plane(const Landmark& a, const Landmark& b, const PlaneMergeOptions& opt);

/// After a loop's batch solve: the landmarks measured within opt.keyframes of
/// keyframe `newest` and of each keyframe in `loop_ends` are paired, and the
/// pairs that are the same plane (same_plane on extents rebuilt from the
/// keyframes' re-popped polygons; object faces' top heights agreeing within
/// top_agree) are merged into the older landmark. Returns the merges; counts
/// them and the measurements dropped as double in stats.
int merge_loop_planes(GraphBuilder& g, KeyframeStore& kfs, int newest, const std::vector<int>& loop_ends,
                      const PlaneMergeOptions& opt, double top_agree, SlamStats& stats);

}  // namespace popslam
