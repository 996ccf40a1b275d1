#pragma once
// A vocabulary tree over 256-bit binary descriptors (Nister and Stewenius,
// CVPR 2006, with binary words as in Galvez-Lopez and Tardos, T-RO 2012):
// hierarchical k-medians in Hamming space, k children per node and at most L
// levels; the leaves are the words, each with an idf weight from the training
// images. An image's descriptors descend the tree to their words, which makes
// a bag-of-words vector (bow_vector.h).
//
// Default k = 10, L = 4: at most 10^4 = 10,000 words. The file costs 33 bytes
// a node (child count + centroid) and 4 a word, so about 0.4 MB, loaded in a
// few milliseconds; L = 5 (100,000 words) would be about 4 MB and needs
// millions of training descriptors to give each word more than a handful,
// where the shipped vocabulary's 437,000 (a real corridor and rendered
// rooms, models/README.md) give about 44 a word at L = 4.
#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

#include "popslam/place/binary_descriptor.h"
#include "popslam/place/bow_vector.h"

namespace popslam {

/// The vocabulary shipped in models/ (models/README.md).
inline constexpr const char* kShippedVocabularyFile = "orb_vocabulary.bin";

struct VocabularyOptions {
  int branching = 10;  // k
  int levels = 4;      // L
  int iterations = 8;
  int seed = 1;

  template <class V>
  void visit(V& v) {
    v("branching", branching, "children per node of the vocabulary tree (k)");
    v("levels", levels, "depth of the tree (L): at most k^L words");
    v("iterations", iterations, "k-medians centre updates per node (fewer when the assignment settles)");
    v("seed", seed, "seed of the k-means++ draws: same descriptors and seed, same vocabulary to the byte");
  }
  void check() const;
};

/// Per feature, the node at a chosen level of the tree its descriptor passes
/// through, grouped by node (sorted by node): features in one node are the
/// candidates for matching one another (guided matching between keyframes).
using DirectIndex = std::vector<std::pair<std::uint32_t, std::vector<int>>>;

class Vocabulary {
 public:
  /// Trains on the descriptors of each training image (one cv::Mat an image,
  /// CV_8U rows of 32 bytes). Throws popslam::Error without descriptors.
  static Vocabulary train(const std::vector<cv::Mat>& image_descriptors, const VocabularyOptions& opt);

  /// The file format is in docs/place.md. A missing, truncated, malformed or
  /// corrupt file (checksum) throws popslam::InputError naming it.
  static Vocabulary load(const std::string& path);
  /// Throws popslam::Error when the file cannot be written or the
  /// vocabulary is empty (default-constructed).
  void save(const std::string& path) const;

  /// The bag-of-words vector of an image's descriptors: per word the sum of
  /// its idf over the descriptors in it (tf-idf), L1-normalised. Throws
  /// popslam::Error for descriptors that are not 32-byte CV_8U rows or an
  /// empty vocabulary.
  BowVector transform(const cv::Mat& descriptors) const;
  /// The same, also filling direct with each descriptor's node at depth
  /// level (1 = the root's children; a word above that level stands for itself).
  BowVector transform(const cv::Mat& descriptors, int level, DirectIndex& direct) const;

  int branching() const { return branching_; }
  int levels() const { return levels_; }
  std::size_t node_count() const { return child_count_.size(); }
  std::size_t word_count() const { return idf_.size(); }
  float idf(WordId w) const { return idf_[w]; }

 private:
  void index_nodes();  // first_child_ and word_ from child_count_
  void require_nodes() const;  // throws popslam::Error for a default-constructed vocabulary
  WordId descend(const Descriptor256& d, int level, std::uint32_t* node_at_level) const;
  BowVector weigh(std::vector<WordId>& words) const;

  int branching_ = 0, levels_ = 0;
  // Nodes in breadth-first order, the root first: the children of a node are
  // consecutive, so the child counts alone give the tree (and the file).
  std::vector<std::uint8_t> child_count_;
  std::vector<Descriptor256> centroid_;  // root: zero
  std::vector<float> idf_;               // per word; words are the leaves in node order
  std::vector<std::uint32_t> first_child_;
  std::vector<std::int32_t> word_;  // per node: its word, -1 for inner nodes
};

}  // namespace popslam
