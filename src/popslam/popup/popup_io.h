#pragma once
// Writing a pop-up model for people and tools: depth.png (16-bit, m * 5000,
// 0 = no plane), labels.png (8-bit PlaneLabel: 0 none, 1 ground, 2 wall,
// 3 ceiling), overlay.png (image, coloured planes, selected edges), cloud.ply
// (binary PLY, world frame, coloured) and planes.json.
#include <string>

#include "popslam/geometry/camera.h"
#include "popslam/popup/popup_model.h"

namespace popslam {

/// The image with the planes blended in (ground green, walls in a palette by
/// index, ceiling blue) and the ground edges drawn in red.
cv::Mat draw_popup_overlay(const cv::Mat& image_bgr, const PopupModel& model, double alpha = 0.45);

/// planes.json content: pose, camera and per plane its label, plane_cam,
/// plane_world (a, b, c, d), ground edge, polygons, distance and good flag.
std::string popup_planes_json(const PopupModel& model, const Camera& cam);

/// Writes the five files into out_dir (created if missing). Throws
/// popslam::InputError naming the file when it cannot be written.
void write_popup_outputs(const std::string& out_dir, const PopupModel& model, const Camera& cam,
                         const cv::Mat& image_bgr, int cloud_step = 2);

}  // namespace popslam
