#pragma once
// A bag-of-words vector: the vocabulary words an image's descriptors fall
// into, each with its tf-idf weight, L1-normalised; and the L1 similarity of
// two such vectors (Nister and Stewenius, CVPR 2006; Galvez-Lopez and
// Tardos, T-RO 2012).
#include <cstdint>
#include <vector>

namespace popslam {

using WordId = std::uint32_t;

struct WordWeight {
  WordId word = 0;
  float weight = 0;  // > 0
};

/// Sparse, sorted by word, weights summing to 1 (empty: no descriptor fell
/// into a word with a non-zero weight).
struct BowVector {
  std::vector<WordWeight> entries;
  bool empty() const { return entries.empty(); }
  std::size_t size() const { return entries.size(); }
};

/// s(a, b) = 1 - 0.5 |a - b|_1 in [0, 1] (1: the same vector). For
/// L1-normalised non-negative vectors it equals the sum over the words in
/// common of min(a_w, b_w), so only those are visited.
double l1_score(const BowVector& a, const BowVector& b);

}  // namespace popslam
