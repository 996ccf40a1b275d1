#pragma once
// The start's gravity checked over several keyframes (start.from = vp). One
// image's vertical vanishing point can be degrees off (few or short vertical
// lines, a wrong axis picked); each of the first keyframes gives its own,
// and the SLAM's rotations carry them into the world, where they should all
// be the world's z (the rotations must not come from those vanishing
// points: the SLAM gives the chain of its odometry motions). Their robust mean is the consensus; its angle to z is
// the start's gravity error as the keyframes see it. The rotations between
// the keyframes hardly depend on that error (they come from bearings; the
// pop-up depth's error moves the translations), so the consensus carried
// back to the first camera is a better start: the run is then re-run from
// the same frame with it (pipeline/run_sequence.cpp).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "popslam/pipeline/slam_options.h"

namespace popslam {

/// One keyframe's own gravity and where the SLAM puts that keyframe.
struct GravitySample {
  int keyframe = 0;
  Eigen::Matrix3d R_world_cam = Eigen::Matrix3d::Identity();  // the SLAM's estimate of its rotation
  Eigen::Vector3d up_cam = Eigen::Vector3d::UnitZ();          // world up from the keyframe's vanishing points
  int segments = 0;                                           // its inlier segments
};

struct StartConfirmation {
  bool decided = false;     // enough samples to judge
  bool confirmed = false;   // the start's gravity is within start.restart_deg (or 3 sigma) of the consensus
  Eigen::Vector3d up_world = Eigen::Vector3d::UnitZ();  // the consensus of world up (unit)
  Eigen::Vector3d up_start_cam = Eigen::Vector3d::UnitZ();  // it in the first keyframe's camera
  double correction_deg = 0;  // angle between the consensus and the world z (the start's gravity)
  double sigma_deg = 0;       // standard error of the consensus (spread / sqrt(n))
  int samples = 0, outliers = 0;
  std::string message;
};

/// samples[0] is the first keyframe. Needs 3 samples within
/// start.confirm_gate_deg of their median direction.
StartConfirmation confirm_start(const std::vector<GravitySample>& samples, const StartOptions& opt);

}  // namespace popslam
