#pragma once
// Files written by `popslam run` (the contract other tools rely on):
//  trajectory.txt  TUM, camera-to-world, one line per keyframe
//  planes.json     every landmark: id, label, world plane (n, d), 3D polygon,
//                  top_height (an object face's estimated top, 0 = none),
//                  top_group (faces sharing that top: one object; -1 = none),
//                  observations; object_tops: each object's top rectangle
//                  (mapping/object_top.h)
//  cloud.ply       dense coloured semantic model (binary little-endian PLY)
//  depth/<stem>.png, labels/<stem>.png   per keyframe, from the final map
//  topdown.png     walls and trajectory from above (pipeline/topdown_plot.h)
//  stats.json      SlamStats
#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "popslam/mapping/landmark_map.h"
#include "popslam/pipeline/slam_stats.h"

namespace popslam {

struct CloudPoint {
  Eigen::Vector3f p;
  std::uint8_t r = 0, g = 0, b = 0;
  std::uint8_t label = 0;
  int plane = -1;
};

/// The landmarks as renderable planes for popup/plane_render.h
/// depth_from_planes (plane_world, polygon_world, label); landmarks without
/// a finite plane or a polygon are left out.
std::vector<PoppedPlane> renderable_planes(const std::vector<Landmark>& landmarks);

/// Label name as written to planes.json: none | ground | wall | ceiling.
const char* label_name(PlaneLabel l);
/// Colour (BGR) of a label (ground green, wall blue-ish, ceiling yellow).
cv::Vec3b label_color(PlaneLabel l);
/// A distinct deterministic colour (BGR) for a plane id.
cv::Vec3b plane_color(int id);

void write_planes_json(const std::string& path, const std::vector<Landmark>& landmarks);
void write_cloud_ply(const std::string& path, const std::vector<CloudPoint>& cloud);
void write_stats_json(const std::string& path, const SlamStats& stats);
/// 8-bit label image (PlaneLabel values).
void write_labels_png(const std::string& path, const cv::Mat& labels);
/// 16-bit PNG of landmark id + 1 per pixel (0 = none) from a CV_16S index
/// (-1 = none): OUT/planes/<stem>.png, read back by eval-planes.
void write_plane_ids_png(const std::string& path, const cv::Mat& plane_index);

}  // namespace popslam
