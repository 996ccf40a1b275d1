#pragma once
// Order statistics by partial sorting (std::nth_element: linear time; the
// input is reordered). The pop-up and the GT tools take robust medians of
// per-column offsets and heights.
#include <algorithm>
#include <cstddef>
#include <vector>

namespace popslam {

/// The element of rank k (0-based) of v, v reordered; v must hold more than k.
inline double kth_smallest(std::vector<double>& v, std::size_t k) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

/// The upper median v[n / 2] of v (n > 0), v reordered.
inline double upper_median(std::vector<double>& v) { return kth_smallest(v, v.size() / 2); }

}  // namespace popslam
