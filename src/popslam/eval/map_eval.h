#pragma once
// Map quality of a `popslam run` output against ground-truth depth, as
// Pop-up SLAM Table I: depth error of the rendered plane map and the normal
// error of the map planes against RANSAC planes of the GT depth.
#include <string>
#include <vector>

#include "popslam/eval/depth_metrics.h"
#include "popslam/io/sequence.h"

namespace popslam {

struct DepthEvalFrame {
  std::string stem;       // rgb file stem of the keyframe
  DepthErrorStats stats;  // this keyframe alone
};

struct DepthEvalResult {
  DepthErrorStats stats;  // pixel-weighted over the evaluated keyframes
  int frames = 0;         // keyframes with a prediction and GT depth
  std::vector<DepthEvalFrame> per_frame;  // in sequence order: where a map's error comes from
};

/// For every frame of the dataset with GT depth and a predicted
/// pred_dir/<rgb stem>.png (16-bit, m * 5000): mean |z_pred - z_gt| and the
/// fraction within 0.1 m over the pixels labelled ground/wall/ceiling in
/// pred_dir/../labels/<stem>.png (or with any predicted depth when there is
/// no label image), and the coverage (labelled / all pixels).
DepthEvalResult evaluate_depth_dir(const std::string& dataset, DatasetFormat format, const std::string& camera,
                                   const std::string& pred_dir);

struct PlaneEvalResult {
  int frames = 0;
  int matches = 0;          // (keyframe, map plane) pairs matched to a GT plane
  double mean_angle_deg = 0;    // overlap-weighted mean normal error
  double median_angle_deg = 0;  // over matches
};

/// Normal error of the map planes (run_dir/planes.json, at the poses of
/// run_dir/trajectory.txt, over each keyframe's pixels of run_dir/planes/
/// <stem>.png when the run wrote them, else the planes' extents rendered)
/// against sequential-RANSAC planes of each
/// keyframe's GT depth (eval/gt_planes.h), matched by pixel overlap
/// (eval/depth_metrics.h match_plane_normals).
PlaneEvalResult evaluate_planes_dir(const std::string& dataset, DatasetFormat format, const std::string& camera,
                                    const std::string& run_dir);

/// Text lines, or one JSON object (mean_abs_error_m, within_0.1m, coverage,
/// frames, compared_pixels and per_frame: stem, mean_abs_error_m,
/// within_0.1m, coverage, compared_pixels).
std::string depth_eval_report(const DepthEvalResult& r, bool json);
std::string plane_eval_report(const PlaneEvalResult& r, bool json);

}  // namespace popslam
