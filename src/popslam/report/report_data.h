#pragma once
// What the HTML report shows of a run folder (`popslam run --out`), as one
// JSON object the viewer reads (web/src/main.js):
//  planes, object_tops      planes.json
//  keyframes                keyframes.txt (else trajectory.txt): t, p (xyz), q (xyzw), stem
//  trajectory               trajectory.txt (every frame where the run tracks every frame)
//  gt                       --gt FILE, else groundtruth_keyframes.txt; positions in the
//                           run's world after the ATE alignment
//  eval                     ATE (eval/ate.h) and RPE between consecutive keyframes (eval/rpe.h);
//                           with --dataset, the depth/ error and the planes' normal error against
//                           its GT depth (eval/map_eval.h, as eval-depth and eval-planes, the camera
//                           config.yaml names); map_eval_missing: why they are not there
//  cloud                    cloud.ply thinned (report/ply_cloud.h), base64 float32 xyz + uint8 rgb
//  per_keyframe             stats.json "per_keyframe": stage timings, graph size, motion source
//  stats, config            stats.json (without per_keyframe), config.yaml
//  thumbs                   report/keyframe_thumbnails.h, by keyframe index
//  edges                    edges/<stem>.json of the same keyframes (report/edge_overlay.h)
//  notes                    what is missing or unusable: the page shows them
// Times are seconds from the first keyframe. A missing file is a note; a
// file that is there but malformed throws InputError (CLI: exit 2).
#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>

#include "popslam/eval/alignment.h"
#include "popslam/report/keyframe_thumbnails.h"

namespace popslam {

struct ReportOptions {
  std::string run_dir;   // the run's output folder
  std::string gt;        // ground-truth TUM trajectory (empty: the run's groundtruth_keyframes.txt)
  std::string dataset;   // the run's dataset, for the keyframes' images (empty: none)
  std::string align = "auto";  // GT alignment: none | se3 | sim3 | auto (none when the run started from the GT, else sim3)
  std::size_t max_cloud_points = 200000;
  ThumbnailOptions thumbnails;
};

nlohmann::json report_data(const ReportOptions& opt);

}  // namespace popslam
