#include "popslam/io/associate.h"

#include <algorithm>
#include <cmath>
#include <tuple>

namespace popslam {

std::vector<std::pair<std::size_t, std::size_t>> associate_stamps(const std::vector<double>& a,
                                                                  const std::vector<double>& b,
                                                                  double max_diff, double offset) {
  // Sorted inputs let us enumerate only the candidates inside the window
  // instead of all |a| x |b| pairs; the candidate set is the same.
  std::vector<std::tuple<double, std::size_t, std::size_t>> cand;
  std::size_t lo = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    while (lo < b.size() && b[lo] + offset <= a[i] - max_diff) ++lo;
    for (std::size_t j = lo; j < b.size() && b[j] + offset < a[i] + max_diff; ++j) {
      const double d = std::abs(a[i] - (b[j] + offset));
      if (d < max_diff) cand.emplace_back(d, i, j);
    }
  }
  std::sort(cand.begin(), cand.end());
  std::vector<char> used_a(a.size(), 0), used_b(b.size(), 0);
  std::vector<std::pair<std::size_t, std::size_t>> out;
  for (const auto& [d, i, j] : cand) {
    if (used_a[i] || used_b[j]) continue;
    used_a[i] = used_b[j] = 1;
    out.emplace_back(i, j);
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::optional<std::size_t> nearest_stamp(const std::vector<double>& stamps, double t, double max_diff) {
  if (stamps.empty()) return std::nullopt;
  const auto it = std::lower_bound(stamps.begin(), stamps.end(), t);
  std::size_t best = stamps.size();
  double best_d = max_diff;
  auto consider = [&](std::size_t k) {
    const double d = std::abs(stamps[k] - t);
    if (d < best_d) best_d = d, best = k;
  };
  const std::size_t k = static_cast<std::size_t>(it - stamps.begin());
  if (k > 0) consider(k - 1);
  if (k < stamps.size()) consider(k);
  if (best == stamps.size()) return std::nullopt;
  return best;
}

}  // namespace popslam
