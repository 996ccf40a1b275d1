#pragma once
// A top-down plot of a run (OUT/topdown.png): the map's walls as the floor
// lines of their polygons, the keyframe trajectory, and the ground truth when
// it shares the estimate's frame (a run started from the GT pose). A glance
// at it tells a drifted or broken run from a good one before any metric.
#include <opencv2/core.hpp>
#include <vector>

#include "popslam/io/trajectory.h"
#include "popslam/mapping/landmark_map.h"

namespace popslam {

struct TopdownOptions {
  int max_side_px = 800;   // longer image side
  int margin_px = 30;
};

struct TopdownPlot {
  cv::Mat image;           // CV_8UC3, BGR
  double px_per_m = 1;     // world x, y [m] -> pixel: u = u0 + s x, v = v0 - s y
  double u0 = 0, v0 = 0;
  cv::Point2d to_px(double x, double y) const { return {u0 + px_per_m * x, v0 - px_per_m * y}; }
};

/// Colours: walls by plane_color(id), estimate red, ground truth black, a
/// green dot at the first keyframe; a 1 m grid and a scale bar. gt may be
/// empty. Deterministic for the same input.
TopdownPlot render_topdown(const Trajectory& est, const Trajectory& gt, const std::vector<Landmark>& landmarks,
                           const TopdownOptions& opt = {});

}  // namespace popslam
