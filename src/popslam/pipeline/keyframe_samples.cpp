#include "popslam/pipeline/keyframe_samples.h"

#include <algorithm>

namespace popslam {

namespace {

// Calls f(u, v, landmark) for each step-th pixel of the runs, in their order
// (rows ascending, runs left to right: encode_support's).
template <class F>
void for_each_sample(const KeyframeSupport& support, int step, F&& f) {
  if (step <= 0) return;
  const int first = step / 2;
  for (const KeyframeSupport::Run& run : support.runs) {
    if (run.v < first || (run.v - first) % step != 0) continue;
    const int end = run.u0 + run.length;
    // The first sampled column at or after u0.
    int u = run.u0 <= first ? first : first + (run.u0 - first + step - 1) / step * step;
    for (; u < end; u += step) f(u, static_cast<int>(run.v), run.landmark);
  }
}

}  // namespace

KeyframeSamples sample_support(const KeyframeSupport& support, const cv::Mat& bgr, int step, bool keep_colour) {
  KeyframeSamples s;
  if (bgr.empty() || step <= 0) return s;
  s.step = step;
  s.coloured = keep_colour;
  if (!keep_colour) return s;
  for_each_sample(support, step, [&](int u, int v, int) {
    const cv::Vec3b c = bgr.ptr<cv::Vec3b>(std::min(v, bgr.rows - 1))[std::min(u, bgr.cols - 1)];
    s.bgr.insert(s.bgr.end(), {c[0], c[1], c[2]});
  });
  s.bgr.shrink_to_fit();  // grown by doubling: up to twice its size otherwise
  return s;
}

std::vector<PixelSample> expand_samples(const KeyframeSupport& support, const KeyframeSamples& samples) {
  std::vector<PixelSample> out;
  std::size_t i = 0;
  for_each_sample(support, samples.step, [&](int u, int v, int landmark) {
    PixelSample p{static_cast<std::uint16_t>(u), static_cast<std::uint16_t>(v), landmark, 0, 0, 0};
    if (samples.coloured && i + 2 < samples.bgr.size()) {
      p.b = samples.bgr[i];
      p.g = samples.bgr[i + 1];
      p.r = samples.bgr[i + 2];
    }
    i += 3;
    out.push_back(p);
  });
  return out;
}

}  // namespace popslam
