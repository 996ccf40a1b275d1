#pragma once
// Pop-up Plane SLAM over a sequence of keyframes (Pop-up SLAM Sec. IV). Each
// keyframe (process) takes these steps, each a part with its own file:
//
//   1. lines          line segments of the image (front_end.h)
//   2. motion         odometry from the previous keyframe(s): ORB features +
//                     PnP on their pop-up depth, or an external odometry;
//                     else the constant-velocity model (motion_tracker.h);
//                     the first keyframe: the start pose (manhattan_attitude.h),
//                     checked over the first keyframes (start_confirmation.h)
//   3. attitude       the Manhattan vanishing points correct the predicted
//                     rotation and give a rotation prior; a far rotation is
//                     arbitrated by the feature matches (manhattan_attitude.h)
//   4. fallback       a direct alignment where the features failed (optional)
//   5. pop-up         ground mask, ground-wall edges and the plane model at
//                     the predicted pose (front_end.h, Sec. III)
//   6. association    good planes matched with the landmarks (graph_builder.h,
//                     Sec. IV-C)
//   7. loop closure   older keyframes near the prediction or like it (loop_closer.h)
//   8. graph          pose node, odometry / loop / prior factors, plane,
//                     ground-edge and top-edge measurements (graph_builder.h)
//   9. keyframe       measurements, features and dense samples stored
//                     (keyframe_store.h)
//  10. solve          incremental, or batch every optimisation.batch_every
//                     keyframes and after a loop; re-pop-up of every stored
//                     measurement at the optimised poses (Sec. IV-B); the
//                     backward rotation check; the Manhattan frame updated
//
// finish(): re-pop-up + batch solves to convergence, final map and dense model.
//
// Bad input: a keyframe without ground or planes is propagated by the motion
// model (its pose still enters the graph through the odometry factor); an
// optimisation that yields non-finite values is rolled back; nothing NaN
// reaches the outputs. Deterministic: same input, same output.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "popslam/geometry/camera.h"
#include "popslam/io/trajectory.h"
#include "popslam/mapping/landmark_map.h"
#include "popslam/pipeline/frame_input.h"
#include "popslam/pipeline/graph_builder.h"
#include "popslam/pipeline/keyframe_support.h"
#include "popslam/pipeline/manhattan_attitude.h"
#include "popslam/pipeline/outputs.h"
#include "popslam/pipeline/slam_options.h"
#include "popslam/pipeline/slam_stats.h"
#include "popslam/pipeline/start_confirmation.h"

namespace popslam {

struct FrameTrack;  // odometry/direct_odometry.h

/// What happened at one keyframe (value out).
struct KeyframeResult {
  int keyframe = -1;
  double timestamp = 0;
  SE3 T_world_cam_predicted;
  SE3 T_world_cam;          // after this keyframe's optimisation
  int planes_measured = 0;  // good planes sent to the graph
  int planes_associated = 0;
  int planes_new = 0;
  int planes_oblique = 0;   // walls dropped as seen nearly edge-on
  bool odometry_ok = false; // an odometry gave the motion (else the motion model)
  bool direct_overruled = false;  // odometry.source = hybrid: the features replaced the direct motion
  int odometry_inliers = 0;
  bool has_ground = false;
  bool under_constrained = false;
  double ms_odometry = 0;
  double ms_segmentation = 0, ms_lines_edges = 0, ms_popup = 0, ms_association = 0, ms_optimisation = 0,
         ms_total = 0;
};

/// A keyframe's semi-dense depth as the direct odometry left it (camera z
/// [m], CV_32F, 0 = no estimate): its stereo and pop-up fusion done.
struct SemiDenseDepth {
  std::string stem;  // the keyframe's rgb stem
  cv::Mat depth;
};

/// What happened to one input frame (add_frame, value out).
struct FrameResult {
  bool keyframe = false;
  std::optional<KeyframeResult> kf;  // when the frame became a keyframe
  bool tracked = false;              // the direct tracking aligned it to the keyframe
  SE3 T_world_cam;                   // the current estimate
  std::string keyframe_reason;       // first | distance | rotation | overlap | lost | every (forced)
  double ms_tracking = 0;
  std::optional<SemiDenseDepth> finished;  // a new keyframe: the previous one's semi-dense depth
};

struct SlamOutput {
  Trajectory trajectory;               // keyframes, final poses, input timestamps
  Trajectory frames;                   // every frame given to add_frame (keyframes included), final poses:
                                       // its keyframe's times its tracked motion from it
  std::vector<std::string> stems;      // rgb stem per keyframe
  std::vector<Landmark> landmarks;     // final map
  std::vector<CloudPoint> cloud;       // dense semantic model
  std::vector<KeyframeSupport> support;  // per keyframe: landmark id per pixel (its pop-up)
  std::vector<KeyframeEdges> edges;      // per keyframe: its selected ground-wall edges, plane = landmark id
  std::optional<SemiDenseDepth> last_semi_dense;  // direct odometry: the last keyframe's (the others: FrameResult::finished)
  SlamStats stats;
};

class SlamSystem {
 public:
  /// cam must be standard (fy > 0, no distortion): see io's to_standard_convention.
  /// outputs: the dense model's sampling and colours, object tops in it.
  SlamSystem(const Camera& cam, SlamOptions opt, OutputOptions outputs = {});
  ~SlamSystem();
  SlamSystem(const SlamSystem&) = delete;
  SlamSystem& operator=(const SlamSystem&) = delete;

  /// Processes the next keyframe (synchronous, deterministic).
  KeyframeResult process(const FrameInput& frame);
  /// The next input frame. With odometry.source = direct | hybrid it is
  /// tracked against the current keyframe and becomes a keyframe (process)
  /// when the motion asks for one, tracking is lost, or force_keyframe;
  /// with the other sources every call is a keyframe.
  FrameResult add_frame(const FrameInput& frame, bool force_keyframe = false);
  /// Final batch optimisation and map; the system is finished afterwards.
  SlamOutput finish();

  /// start.from = vp: why this frame cannot be the first keyframe (its
  /// segmented floor covers less than start.min_floor_fraction of the image,
  /// or it has no vertical vanishing point); empty when it can.
  std::string start_blocker(const FrameInput& frame);
  /// start.from = vp: the first keyframe's world up in its camera, instead of
  /// its own vanishing point's (a re-run with the confirmation's consensus).
  /// Only before the first frame.
  void set_start_up(const Eigen::Vector3d& up_cam);
  /// start.from = vp with start.confirm_keyframes > 0: the check of the
  /// start's gravity, once start.confirm_keyframes keyframes are in (up to
  /// twice as many while they do not agree); nullopt before.
  const std::optional<StartConfirmation>& start_confirmation() const;

  /// The current estimate of keyframe k's pose.
  SE3 pose(int k) const;
  const LandmarkMap& map() const;
  /// Planes of the current map as renderable PoppedPlanes (plane_world,
  /// polygon_world, label), e.g. for plane_render's depth_from_planes.
  std::vector<PoppedPlane> map_planes() const;
  const Camera& camera() const;
  int keyframes() const;

 private:
  /// process() with the frame's direct tracking against the previous keyframe (add_frame).
  KeyframeResult process(const FrameInput& frame, const FrameTrack* direct);

  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace popslam
