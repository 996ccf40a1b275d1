#pragma once
// Measuring ground segmentation: floor IoU of a GroundSegmenter against
// reference masks (the corridor samples' masks, or ground-truth floor masks
// derived from GT depth + pose with eval/gt_planes.h), and, for multi-class
// backends (SegmentationResult::labels), wall and ceiling IoU where the GT
// has them (classes_<id>.png, or the ceiling and wall planes of the GT depth).
#include <functional>
#include <optional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "popslam/io/sequence.h"
#include "popslam/segment/ground_segmenter.h"

namespace popslam {

struct SegmentationSample {
  std::string name;
  cv::Mat bgr;
  cv::Mat gt;     // CV_8U 255 = ground
  cv::Mat valid;  // CV_8U 255 = pixel is scored (empty = all)
  cv::Mat gt_wall;      // CV_8U 255 = wall; empty = no wall GT
  cv::Mat gt_ceiling;   // CV_8U 255 = ceiling; empty = no ceiling GT
  cv::Mat class_valid;  // CV_8U 255 = scored for wall / ceiling (empty = as valid)
  SegmentationHints hints;
};

struct FrameSegmentationScore {
  std::string name;
  double iou = 0, precision = 0, recall = 0;
  bool ok = false;  // segmenter returned a mask of the right size
  // Set when the GT has the class in this frame and the segmenter gave labels.
  std::optional<double> wall_iou, ceiling_iou;
};

struct SegmentationScore {
  std::string set;
  std::vector<FrameSegmentationScore> frames;
  double mean_iou = 0, median_iou = 0, min_iou = 0;
  double mean_precision = 0, mean_recall = 0;
  int n_failed = 0;        // frames without a usable mask (scored as IoU 0)
  double mean_ms = 0;      // wall time per segment() call
  double mean_wall_iou = 0, mean_ceiling_iou = 0;  // over the frames that have them
  int wall_frames = 0, ceiling_frames = 0;          // frames with a wall / ceiling IoU
};

/// IoU |P n G| / |P u G| over valid pixels (1 when both are empty);
/// precision |P n G| / |P| and recall |P n G| / |G| (1 when the divisor is 0).
double mask_iou(const cv::Mat& pred, const cv::Mat& gt, const cv::Mat& valid = {}, double* precision = nullptr,
                double* recall = nullptr);

/// Mean/median/min IoU, mean precision/recall and failures of the frames
/// whose index i satisfies keep(i) (all when keep is empty); mean_ms is left 0.
SegmentationScore summarize_segmentation(const std::vector<FrameSegmentationScore>& frames,
                                         const std::string& set_name = "",
                                         const std::function<bool(size_t)>& keep = {});

/// Wall and ceiling IoU of one frame into f (left unset when the sample has
/// no such GT pixel among the class-valid ones, or r has no labels of the
/// sample's size). Predicted wall: labels == wall; ceiling: ceiling_mask.
void score_classes(const SegmentationResult& r, const SegmentationSample& s, FrameSegmentationScore& f);

/// Runs seg on every sample and scores it. Never throws for a bad mask: the
/// frame counts as failed with IoU 0. on_frame (optional) sees each sample
/// with its predicted mask (empty when the segmenter failed) and its score.
using SegmentationFrameCallback =
    std::function<void(const SegmentationSample&, const cv::Mat& pred, const FrameSegmentationScore&)>;
SegmentationScore evaluate_segmentation(GroundSegmenter& seg, const std::vector<SegmentationSample>& samples,
                                        const std::string& set_name = "",
                                        const SegmentationFrameCallback& on_frame = {});

/// The same for any per-sample function returning a mask (an empty or
/// mis-sized mask counts as failed), e.g. the oracles of colour_oracle.h,
/// which see the sample's GT.
using SampleSegmentation = std::function<cv::Mat(const SegmentationSample&)>;
SegmentationScore evaluate_segmentation(const SampleSegmentation& seg, const std::vector<SegmentationSample>& samples,
                                        const std::string& set_name = "",
                                        const SegmentationFrameCallback& on_frame = {});

/// Images rgb_<id>.<ext> with masks label_<id>.png in one folder (the
/// popup_corridor_samples layout). No hints besides the stem. An optional
/// classes_<id>.png (0 other, 1 floor, 2 wall, 3 ceiling, 255 ignore) gives
/// the wall and ceiling GT (the floor GT stays label_<id>.png).
std::vector<SegmentationSample> load_labelled_samples(const std::string& dir);

struct DepthGtOptions {
  std::string camera = "";  // preset or calibration file; "" = by folder (icl / tum-fr3)
  DatasetFormat format = DatasetFormat::kAuto;
  bool pose_prior = true;   // give the GT roll/pitch/height (floor-aligned T_world_cam) as hints
  double floor_tol = 0.03;  // GT floor: |distance to the floor plane| < max(tol, k_sigma * sigma_z(z)) [m]
  double k_sigma = 3.0;     // with sigma_z(z) = 0.0012 + 0.0019 (z - 0.4)^2 m, the Kinect axial noise (kinect_axial_sigma)
                            // model of Nguyen et al. 2012 (far floor would otherwise be missed); 0 = off
  int max_frames = 0;       // 0 = all
  bool refine_per_frame = true;  // re-fit the floor to each frame's depth first (gt_floor_mask_refined):
                                 // absorbs per-frame GT pose / depth bias that loses the far floor
  bool trim_feet = true;  // without the band of wall within floor_tol at each foot (trim_floor_mask_at_feet)
  bool class_gt = true;   // also the wall and ceiling GT (below)
  // A GT wall is a RANSAC plane of the frame's depth whose normal is within
  // wall_max_tilt_deg of horizontal: large planes' RANSAC normals on ICL /
  // Kinect depth are within ~2-3 deg and the floor-aligned world within
  // ~1 deg, so 10 deg keeps every wall with margin while no real wall is
  // tilted that far ...
  double wall_max_tilt_deg = 10;
  // ... holding at least this fraction of the frame's valid pixels: 3% of
  // 640x480 is ~9000 px, a 95 px square; desk fronts, drawers and monitors
  // stay below it in most frames, walls of the views that show them above.
  // (Large vertical faces of furniture, the TUM cabinet's sides, do count:
  // geometrically they are the walls pop-up SLAM raises.)
  double min_wall_fraction = 0.03;
};

/// A TUM/ICL sequence with GT depth and poses: the floor plane is estimated
/// from the GT depth (estimate_floor), GT masks are the pixels whose GT 3D
/// point lies on it within the depth-dependent tolerance, valid = pixels with
/// depth; hints carry the standard camera and, with pose_prior,
/// the pose in the floor-aligned world (z up, floor at z = 0). With
/// class_gt, GT ceiling = pixels on the ceiling plane (FloorAlignment::
/// ceiling_height, re-fitted per frame like the floor, same tolerance; none
/// when the views show no ceiling), GT wall = pixels on the large vertical
/// planes (wall_max_tilt_deg, min_wall_fraction) within the same tolerance,
/// neither floor nor ceiling.
std::vector<SegmentationSample> load_depth_gt_samples(const std::string& seq_dir, const DepthGtOptions& opt = {});

/// The wall and ceiling GT of one depth frame (as load_depth_gt_samples)
/// into s.gt_wall / s.gt_ceiling, given its floor GT in s.gt (those pixels
/// are neither) and T_up_cam, the camera in the floor-aligned world (z up,
/// floor at z = 0); ceiling_height nullopt = no ceiling GT (left empty).
void add_depth_class_gt(SegmentationSample& s, const cv::Mat& depth, const Camera& cam, const SE3& T_up_cam,
                        std::optional<double> ceiling_height, const DepthGtOptions& opt = {});

/// What `popslam eval-segment` scores: a folder of rgb_<id> / label_<id>.png
/// pairs (labelled samples), or a sequence with GT depth and poses (GT floor
/// from depth + pose, load_depth_gt_samples).
struct SegmentDatasetOptions {
  DatasetFormat format = DatasetFormat::kAuto;  // sequences
  std::string camera;           // preset or calibration file ("" = by folder for sequences, none for samples)
  bool pose_prior = true;       // sequences: GT roll/pitch/height as hints
  double level_height = 0;      // labelled samples: > 0 = hint a level camera this high [m] (needs camera)
  int max_frames = 0;           // 0 = all
  bool class_gt = true;         // sequences: also wall / ceiling GT (DepthGtOptions::class_gt; a RANSAC per frame)
};

/// Loads either layout (labelled samples when the folder holds label_* files).
/// Labelled samples get the camera as hint where its size matches the image.
/// Throws InputError for a missing folder, bad camera or no usable frames.
std::vector<SegmentationSample> load_segmentation_dataset(const std::string& dir, const SegmentDatasetOptions& opt);

/// Text lines ("mean_iou 0.812", ...) or, with json, one JSON object with
/// keys set, segmenter, frames, mean_iou, median_iou, min_iou,
/// mean_precision, mean_recall, failed, mean_ms, wall_iou, wall_frames,
/// ceiling_iou, ceiling_frames (the IoUs n/a / null without frames) and
/// per_frame (name, iou, precision, recall, ok, wall_iou, ceiling_iou).
std::string segmentation_report(const SegmentationScore& s, const std::string& segmenter, bool json);

/// Overlay for inspection: prediction in green, missed GT floor in red,
/// false floor in blue, invalid pixels darkened.
cv::Mat draw_segmentation_overlay(const cv::Mat& bgr, const cv::Mat& pred, const cv::Mat& gt,
                                  const cv::Mat& valid = {});

}  // namespace popslam
