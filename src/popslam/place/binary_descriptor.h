#pragma once
// 256-bit binary descriptors (ORB: rows of 32 bytes) as four 64-bit words,
// and the nearest of a set of them by Hamming distance: the inner loop of
// both the vocabulary's training and its transform.
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace popslam {

using Descriptor256 = std::array<std::uint64_t, 4>;

/// The rows of a CV_8U matrix of 32 columns (throws popslam::Error otherwise;
/// an empty matrix gives none).
std::vector<Descriptor256> to_descriptors(const cv::Mat& rows);

/// Hamming distance [bits].
inline int hamming(const Descriptor256& a, const Descriptor256& b) {
  return __builtin_popcountll(a[0] ^ b[0]) + __builtin_popcountll(a[1] ^ b[1]) + __builtin_popcountll(a[2] ^ b[2]) +
         __builtin_popcountll(a[3] ^ b[3]);
}

struct NearestDescriptor {
  int index = -1;
  int distance = 0;
};

/// The nearest of set[0..n) to d; the lowest index among equally near ones
/// (so results do not depend on anything but the order). n >= 1.
NearestDescriptor nearest_descriptor(const Descriptor256& d, const Descriptor256* set, int n);

}  // namespace popslam
