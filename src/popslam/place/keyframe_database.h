#pragma once
// Keyframes' bag-of-words vectors with an inverted index (word -> the
// keyframes that contain it and their weight), queried for the stored
// keyframes most similar to an image: the candidate stage of loop closure by
// appearance (Galvez-Lopez and Tardos, T-RO 2012, Sec. V). The score is the
// L1 one of bow_vector.h, accumulated over the query's words only.
#include <cstddef>
#include <optional>
#include <vector>

#include "popslam/place/bow_vector.h"

namespace popslam {

struct KeyframeDatabaseOptions {
  int max_results = 10;
  int min_id_gap = 20;
  double min_neighbour_score = 0.005;

  template <class V>
  void visit(V& v) {
    v("max_results", max_results, "candidates a query returns at the most, best first");
    v("min_id_gap", min_id_gap, "keyframes fewer than this many ids before the query are its neighbours, not loop candidates");
    v("min_neighbour_score", min_neighbour_score, "normalised scores need the query to score at least this against the keyframe before it (below, the ratio is noise: nothing is returned)");
  }
  void check() const;
};

struct PlaceMatch {
  int id = 0;
  double score = 0;
};

class KeyframeDatabase {
 public:
  explicit KeyframeDatabase(KeyframeDatabaseOptions opt = {});

  /// Ids must increase from one add to the next (throws popslam::Error
  /// otherwise): "newer" and "the keyframe before" are by id.
  void add(int id, const BowVector& v);

  /// The at most max_results stored keyframes with id <= max_id that share a
  /// word with v, by L1 score, best first (equal scores: lower id first).
  std::vector<PlaceMatch> query(const BowVector& v, int max_results, int max_id) const;
  /// Loop candidates of keyframe query_id: options' max_results among the
  /// keyframes with id <= query_id - min_id_gap.
  std::vector<PlaceMatch> query(const BowVector& v, int query_id) const;
  /// The same with each score divided by v's score against the newest
  /// keyframe before query_id (its best recent neighbour); empty when there is
  /// none or that score is below min_neighbour_score.
  std::vector<PlaceMatch> query_normalized(const BowVector& v, int query_id) const;

  /// v's score against the newest stored keyframe with id < query_id.
  std::optional<double> neighbour_score(const BowVector& v, int query_id) const;

  std::size_t size() const { return ids_.size(); }
  const BowVector& vector_of(std::size_t index) const { return vectors_[index]; }
  int id_of(std::size_t index) const { return ids_[index]; }
  const KeyframeDatabaseOptions& options() const { return opt_; }

 private:
  struct Posting {
    std::uint32_t keyframe;  // index in ids_ (postings are in add order)
    float weight;
  };
  KeyframeDatabaseOptions opt_;
  std::vector<int> ids_;
  std::vector<BowVector> vectors_;
  std::vector<std::vector<Posting>> inverted_;  // per word, grown as words appear
};

/// score / neighbour, or nothing when neighbour < min_neighbour (the query
/// is too unlike even the keyframe before it for the ratio to mean anything).
std::optional<double> normalized_score(double score, double neighbour, double min_neighbour);

}  // namespace popslam
