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
//  planes/<stem>.png   per keyframe (depth_output keyframe): landmark id + 1 per pixel
//  edges/<stem>.json   per keyframe: its selected ground-wall edges in image
//                      coordinates and the landmark of each (io/keyframe_edges.h)
//  topdown.png     walls and trajectory from above (pipeline/topdown_plot.h)
//  stats.json      SlamStats; "per_keyframe": one array per field of
//                  SlamStats::KeyframeRow and "ms", the stage timings of each
//                  keyframe (the report's plots)
//  config.yaml     the run configuration as used (the YAML of `popslam run
//                  --config`, command-line overrides applied)
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "popslam/core/yaml_config.h"
#include "popslam/geometry/plane_label.h"  // label_name, label_color
#include "popslam/mapping/landmark_map.h"
#include "popslam/pipeline/slam_stats.h"
#include "popslam/popup/popup_model.h"

namespace popslam {

/// cloud.ply's colours.
enum class CloudColor { kLabel, kPlane, kImage };
constexpr std::array<EnumName<CloudColor>, 3> enum_names(CloudColor) {
  return {{{"label", CloudColor::kLabel}, {"plane", CloudColor::kPlane}, {"image", CloudColor::kImage}}};
}
/// What OUT/depth and OUT/labels show.
enum class DepthOutput { kKeyframe, kMap };
constexpr std::array<EnumName<DepthOutput>, 2> enum_names(DepthOutput) {
  return {{{"keyframe", DepthOutput::kKeyframe}, {"map", DepthOutput::kMap}}};
}

/// What a run writes besides the trajectory and the map (the run
/// configuration's `outputs`; the SLAM keeps its dense samples for them).
struct OutputOptions {
  int cloud_step = 4;
  double cloud_voxel = 0.02;
  CloudColor cloud_color = CloudColor::kLabel;
  DepthOutput depth_output = DepthOutput::kKeyframe;
  bool object_tops = true;

  template <class V>
  void visit(V& v) {
    v("cloud_step", cloud_step, "cloud.ply keeps every cloud_step-th pixel in x and y");
    v("cloud_voxel", cloud_voxel, "cloud.ply keeps one point per cube of this side, the first keyframe's, so that it grows with the mapped area, not with the keyframes (0 = every sample of every keyframe) [m]");
    v("cloud_color", cloud_color, "cloud.ply colour: label | plane | image");
    v("depth_output", depth_output, "OUT/depth and OUT/labels: keyframe (each keyframe's own pop-up pixels on the optimised landmark planes at the final pose) or map (every landmark's extent rendered at the final pose)");
    v("object_tops", object_tops, "a floor pixel whose ray meets the top of a mapped object (faces of two directions sharing one top height) before the floor is put on that top, still labelled ground (depth, labels, cloud; with depth_output map the tops are rendered): a cabinet's top seen from above passes the floor's colour test");
  }
  void check() const;
};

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
