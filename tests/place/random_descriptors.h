#pragma once
// Descriptors for the place tests: noisy copies of a few random prototypes,
// so that clustering has structure to find (pure noise has none).
#include <opencv2/core.hpp>
#include <random>
#include <vector>

namespace popslam::test {

/// images matrices of n rows of 32 bytes; each row a prototype (of
/// prototypes) with each bit flipped with probability flip.
inline std::vector<cv::Mat> clustered_descriptors(int images, int n, int prototypes, double flip, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<cv::Mat> protos;
  for (int p = 0; p < prototypes; ++p) {
    cv::Mat m(1, 32, CV_8U);
    for (int b = 0; b < 32; ++b) m.at<uchar>(0, b) = static_cast<uchar>(rng() & 0xff);
    protos.push_back(m);
  }
  std::bernoulli_distribution flip_bit(flip);
  std::vector<cv::Mat> out;
  for (int i = 0; i < images; ++i) {
    cv::Mat m(n, 32, CV_8U);
    for (int r = 0; r < n; ++r) {
      protos[rng() % protos.size()].copyTo(m.row(r));
      for (int b = 0; b < 256; ++b)
        if (flip_bit(rng)) m.at<uchar>(r, b / 8) ^= static_cast<uchar>(1u << (b % 8));
    }
    out.push_back(m);
  }
  return out;
}

}  // namespace popslam::test
