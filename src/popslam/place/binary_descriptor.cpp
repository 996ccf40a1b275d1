#include "popslam/place/binary_descriptor.h"

#include <cstring>

#include "popslam/core/error.h"

namespace popslam {

std::vector<Descriptor256> to_descriptors(const cv::Mat& rows) {
  std::vector<Descriptor256> out;
  if (rows.empty()) return out;
  if (rows.type() != CV_8UC1 || rows.cols != 32)
    throw Error("place: descriptors must be CV_8U rows of 32 bytes (256-bit ORB), got " + std::to_string(rows.cols) +
                " columns of type " + std::to_string(rows.type()));
  out.resize(static_cast<std::size_t>(rows.rows));
  for (int i = 0; i < rows.rows; ++i) std::memcpy(out[static_cast<std::size_t>(i)].data(), rows.ptr<uchar>(i), 32);
  return out;
}

// popcnt is not in the x86-64 baseline: target_clones picks it at load time
// where the CPU has it, without -march flags (as odometry/feature_matching.cpp).
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
__attribute__((target_clones("popcnt", "default")))
#endif
NearestDescriptor nearest_descriptor(const Descriptor256& d, const Descriptor256* set, int n) {
  NearestDescriptor best{0, hamming(d, set[0])};
  for (int i = 1; i < n; ++i) {
    const int h = hamming(d, set[i]);
    if (h < best.distance) best = {i, h};
  }
  return best;
}

}  // namespace popslam
