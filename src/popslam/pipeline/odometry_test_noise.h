#pragma once
// Seeded noise on the odometry measurements, FOR TESTS AND EVALUATION ONLY
// (odometry.test_noise, off by default): synthetic odometry drifts too little
// to exercise loop closure beyond the proximity radius, and noise of a chosen
// size makes that drift reproducibly.
#include "popslam/geometry/se3.h"
#include "popslam/pipeline/slam_options.h"

namespace popslam {

/// T_from_to times a random motion in the to-frame: a Gaussian of
/// opt.translation_m per axis and a rotation vector of opt.rotation_deg per
/// axis. Depends only on opt.seed, the keyframe index and which measurement
/// of that keyframe it is (0 = from the previous keyframe, 1.. = the skip
/// factors), so runs are reproducible whatever else changes. Identity noise
/// when opt is off.
SE3 with_test_noise(const SE3& T_from_to, const OdometryTestNoise& opt, int keyframe, int measurement);

}  // namespace popslam
