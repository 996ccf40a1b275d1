#pragma once
// k-medians clustering of binary descriptors in Hamming space: k-means++
// seeding (centres drawn with probability proportional to the squared
// distance to the nearest centre so far), then alternate assignment to the
// nearest centre and bitwise-majority centres (the median of each bit, which
// minimises the summed Hamming distance). Integer arithmetic and raw
// std::mt19937 draws only, so the result is the same on every platform.
#include <random>
#include <vector>

#include "popslam/place/binary_descriptor.h"

namespace popslam {

struct KMediansResult {
  std::vector<Descriptor256> centres;  // at most k, none empty
  std::vector<int> assignment;         // per member: index into centres
};

/// Clusters all[members[i]] into at most k groups with at most iterations
/// centre updates (stops early when no assignment changes). Fewer than k
/// centres when the members have fewer distinct values. members non-empty.
KMediansResult kmedians_binary(const std::vector<Descriptor256>& all, const std::vector<int>& members, int k,
                               int iterations, std::mt19937& rng);

/// Bitwise majority of all[members[i]] over the members with assignment ==
/// cluster, for every cluster in [0, k) (ties: bit 0); count[c] = its size.
void majority_centres(const std::vector<Descriptor256>& all, const std::vector<int>& members,
                      const std::vector<int>& assignment, int k, std::vector<Descriptor256>& centres,
                      std::vector<int>& count);

}  // namespace popslam
