#pragma once
// A keyframe's dense samples for cloud.ply, kept compact for a long run.
// The samples are every step-th pixel (x and y, from step / 2) of a kept
// plane, which is exactly every step-th pixel of the keyframe's support runs
// (both come from the same pop-up labels and landmark ids): only their
// colours need keeping, 3 bytes a sample and only where cloud.ply takes its
// colours from the image. Stored as 12-byte PixelSamples they were up to
// 230 kB a keyframe (640x480 at step 4), ~100 kB on synthetic loop60.
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "popslam/pipeline/keyframe_support.h"

namespace popslam {

/// A sampled pop-up pixel of a keyframe, as the dense model reads it.
struct PixelSample {
  std::uint16_t u, v;
  std::int32_t landmark;
  std::uint8_t b, g, r;
};

struct KeyframeSamples {
  int step = 0;                   // 0 = no samples (the keyframe had no colour image)
  bool coloured = false;          // bgr holds the samples' colours
  std::vector<std::uint8_t> bgr;  // coloured: b, g, r of each sample, in the samples' order
};

/// The samples of support at every step-th pixel; their colours from bgr
/// (a pixel outside it takes the nearest edge pixel) when keep_colour. No
/// samples when bgr is empty.
KeyframeSamples sample_support(const KeyframeSupport& support, const cv::Mat& bgr, int step, bool keep_colour);

/// The samples, row by row (v, then u), each with its run's landmark; colour
/// 0 when none was kept.
std::vector<PixelSample> expand_samples(const KeyframeSupport& support, const KeyframeSamples& samples);

}  // namespace popslam
