#pragma once
// OUT/edges/<stem>.json: the ground-wall edges the front end selected in one
// keyframe (lines/edge_selection.h, before the pop-up refines them), for the
// report's overlay:
//   {"image": [width, height], "edges": [{"p0": [u, v], "p1": [u, v], "plane": id}, ...]}
// u, v in pixels of the input image (u = column, v = row); plane is the map
// landmark (planes.json id) of the wall popped from the edge, -1 when no kept
// wall came from it (too short, no floor below, seen edge-on, refused).
#include <Eigen/Core>
#include <string>
#include <vector>

namespace popslam {

struct KeyframeEdge {
  Eigen::Vector2d p0 = Eigen::Vector2d::Zero(), p1 = Eigen::Vector2d::Zero();
  int plane = -1;
};

struct KeyframeEdges {
  int width = 0, height = 0;  // the image the coordinates are in
  std::vector<KeyframeEdge> edges;
};

/// Throws InputError naming the file when it cannot be written.
void write_keyframe_edges(const std::string& path, const KeyframeEdges& edges);
/// Throws InputError naming the file when it is missing, not JSON or not of
/// the layout above (a size that is not two positive integers, an endpoint
/// that is not two finite numbers, a plane that is not an integer).
KeyframeEdges read_keyframe_edges(const std::string& path);

}  // namespace popslam
