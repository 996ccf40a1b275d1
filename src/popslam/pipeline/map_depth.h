#pragma once
// Feature depth from the map where a keyframe's own pop-up has none. The
// feature odometry takes depth from the previous keyframe's own planes; once
// the floor leaves the view (ICL office from frame ~60: the desk front fills
// the image bottom) nothing is popped, its features have no depth, and the
// motion model takes over with nothing in view to correct it (0.5 m of drift
// on ICL kt3 with the GT floor masks). The landmarks mapped earlier still
// cover the view.
#include <vector>

#include "popslam/geometry/camera.h"
#include "popslam/geometry/se3.h"
#include "popslam/mapping/object_top.h"
#include "popslam/odometry/feature_odometry.h"
#include "popslam/popup/popup_model.h"

namespace popslam {

/// For each keypoint of frame whose depth is <= 0: the camera-z depth of the
/// nearest of planes (world planes with their polygons, as renderable_planes
/// gives the map) at the keypoint's pixel seen from T_world_cam, within
/// (near_clip, max_depth]. Keypoints with a depth keep it. Returns how many
/// keypoints got a depth.
int fill_depth_from_map(const Camera& cam, const SE3& T_world_cam, const std::vector<PoppedPlane>& planes,
                        const FeatureFrame& frame, double max_depth, double near_clip, std::vector<double>& depth);

/// A floor keypoint (on_floor[i], depth[i] > 0: on the floor plane) whose ray
/// from T_world_cam meets one of tops (mapping/object_top.h) nearer than its
/// depth lies on that top, and takes the top's camera-z depth: the pop-up has
/// no label for a horizontal surface above the floor, so a cabinet's top seen
/// from above is popped on the floor (TUM cabinet keyframes 13-14: 150-190 of
/// ~500 floor features, twice too far). Returns how many keypoints moved.
int floor_depth_onto_tops(const Camera& cam, const SE3& T_world_cam, const std::vector<ObjectTop>& tops,
                          const FeatureFrame& frame, const std::vector<char>& on_floor, std::vector<double>& depth);

}  // namespace popslam
