#pragma once
// A short 320x240 rendering of a synthetic preset (one sample per pixel) for
// tests that need real rendered frames with exact poses, depth and masks.
#include "popslam/synth/synth_sequence.h"

namespace popslam::test {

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
