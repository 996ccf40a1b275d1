#pragma once
// The floor of a sequence from its ground-truth depth and poses, and the
// transform of its world to a z-up world with the floor at z = 0 (the world
// convention of docs/architecture.md and Pop-up SLAM Sec. III-C), for
// datasets whose world is not floor-aligned (ICL-NUIM). Expects the standard
// camera (fy > 0): call to_standard_convention() (io/sequence.h) first.
#include <optional>
#include <vector>

#include "popslam/core/error.h"
#include "popslam/geometry/camera.h"
#include "popslam/geometry/plane.h"
#include "popslam/geometry/plane_ransac.h"
#include "popslam/geometry/se3.h"
#include "popslam/io/sequence.h"

namespace popslam {

struct FloorOptions {
  // More, smaller planes than the per-frame default: ICL kt3 looks mostly at
  // walls and ceiling and the floor is only the 8th-10th largest plane.
  RansacPlaneOptions ransac{.min_inliers = 500, .max_planes = 12};
  int num_frames = 6;             // frames (evenly spaced, with depth and GT pose) fused
  double max_tilt_deg = 35;       // floor normal vs. the cameras' mean image-up direction
  double min_camera_height = 0.2;  // every camera must be this far above the floor [m]
  double merge_distance = 0.15;   // horizontal planes this close to the lowest one are the same floor [m]
  double min_ceiling_fraction = 0.05;  // of the fused points, for a level plane above the cameras to be the ceiling

  template <class V>
  void visit(V& v) {
    v("ransac", ransac, "plane fitting on the fused world points");
    v("num_frames", num_frames, "frames whose GT depth is fused");
    v("max_tilt_deg", max_tilt_deg, "max angle between floor normal and mean camera up [deg]");
    v("min_camera_height", min_camera_height, "min height of every GT camera above the floor [m]");
    v("merge_distance", merge_distance, "horizontal planes within this of the lowest form the floor [m]");
    v("min_ceiling_fraction", min_ceiling_fraction, "a level plane above every camera is the ceiling when it holds this fraction of the fused points");
  }
  void check() const {
    ransac.check();
    if (num_frames < 1) throw Error("FloorOptions: num_frames must be >= 1");
    if (!(max_tilt_deg > 0 && max_tilt_deg < 90)) throw Error("FloorOptions: max_tilt_deg must be in (0, 90)");
    if (!(min_camera_height >= 0)) throw Error("FloorOptions: min_camera_height must be >= 0");
    if (!(merge_distance >= 0)) throw Error("FloorOptions: merge_distance must be >= 0");
    if (!(min_ceiling_fraction > 0 && min_ceiling_fraction <= 1))
      throw Error("FloorOptions: min_ceiling_fraction must be in (0, 1]");
  }
};

struct FloorAlignment {
  Plane floor_world;      // in the dataset world; normal points up (towards the cameras)
  SE3 T_floor_world;      // dataset world -> z-up world, floor at z = 0 (no yaw change)
  int up_axis = 2;        // dataset world axis closest to up (0 x, 1 y, 2 z) ...
  int up_sign = 1;        // ... and its sign
  double axis_angle_deg = 0;  // angle between the floor normal and that axis
  int support = 0;        // fused points on the floor
  double rms = 0;         // RMS distance of those points [m]
  std::vector<double> camera_heights;  // per GT frame of the sequence, metres above the floor
  /// Height above the floor of the ceiling (a level RANSAC plane above every
  /// camera holding min_ceiling_fraction of the fused points); nullopt when
  /// the views show none.
  std::optional<double> ceiling_height;
};

/// Floor of a sequence: GT depth of num_frames frames is back-projected with
/// the GT poses into the world and fused; among the RANSAC planes, the
/// candidates have a normal within max_tilt_deg of the cameras' mean image-up
/// direction (-y of the standard camera: handheld and robot cameras are
/// roughly upright, which tells floor from ceiling without a world "up") and
/// every camera above them. The floor is the best-supported candidate within
/// merge_distance of the lowest one: noise and small pose errors across
/// frames thicken the fused floor, and sequential RANSAC can leave a thin
/// parallel slab of it just below the main plane; tables are higher.
/// Throws popslam::Error when the sequence has no usable frames or no floor.
FloorAlignment estimate_floor(const Sequence& seq, const Camera& cam, const FloorOptions& opt = {});

}  // namespace popslam
