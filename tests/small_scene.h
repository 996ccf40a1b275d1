#pragma once
// A short 320x240 rendering of a synthetic preset (one sample per pixel) for
// tests that need real rendered frames with exact poses, depth and masks.
#include <opencv2/imgproc.hpp>

#include "popslam/synth/synth_sequence.h"

namespace popslam::test {

/// The grey image of a rendered BGR frame.
inline cv::Mat grey(const cv::Mat& bgr) {
  cv::Mat g;
  cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
  return g;
}

inline synth::SynthSequence small_scene(const char* preset, int frames) {
  synth::TrajectoryOptions t;
  t.frames = frames;
  synth::RenderOptions r;
  r.width = 320;
  r.height = 240;
  r.samples = 1;
  return synth::render_sequence(synth::preset_scene(preset), t, r);
}

}  // namespace popslam::test
