#pragma once
// Timestamp association, exactly as TUM's associate.py: every pair (a, b)
// with |a - (b + offset)| < max_diff is a candidate; candidates are taken in
// order of increasing difference (ties by a, then b) when neither side is
// used yet; the result is sorted by a.
#include <cstddef>
#include <optional>
#include <utility>
#include <vector>

namespace popslam {

/// a and b must be sorted increasingly. Returns index pairs (i into a, j into b).
std::vector<std::pair<std::size_t, std::size_t>> associate_stamps(const std::vector<double>& a,
                                                                  const std::vector<double>& b,
                                                                  double max_diff = 0.02, double offset = 0);

/// Index of the stamp in sorted `stamps` nearest to t if |stamp - t| < max_diff
/// (ties: the earlier stamp).
std::optional<std::size_t> nearest_stamp(const std::vector<double>& stamps, double t, double max_diff = 0.02);

}  // namespace popslam
