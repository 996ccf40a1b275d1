#include "popslam/place/keyframe_database.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <string>

#include "popslam/core/error.h"

namespace popslam {

void KeyframeDatabaseOptions::check() const {
  if (max_results < 1) throw Error("keyframe database: max_results must be >= 1");
  if (min_id_gap < 0) throw Error("keyframe database: min_id_gap must be >= 0");
  if (!(min_neighbour_score >= 0 && min_neighbour_score <= 1))
    throw Error("keyframe database: min_neighbour_score must be in [0, 1]");
}

KeyframeDatabase::KeyframeDatabase(KeyframeDatabaseOptions opt) : opt_(opt) { opt_.check(); }

void KeyframeDatabase::add(int id, const BowVector& v) {
  if (!ids_.empty() && id <= ids_.back())
    throw Error("keyframe database: id " + std::to_string(id) + " added after " + std::to_string(ids_.back()));
  const auto k = static_cast<std::uint32_t>(ids_.size());
  ids_.push_back(id);
  vectors_.push_back(v);
  for (const WordWeight& e : v.entries) {
    if (e.word >= inverted_.size()) inverted_.resize(std::size_t{e.word} + 1);
    inverted_[e.word].push_back({k, e.weight});
  }
}

std::vector<PlaceMatch> KeyframeDatabase::query(const BowVector& v, int max_results, int max_id) const {
  // Keyframes [0, n) have id <= max_id; postings are in keyframe order, so
  // each list is read up to the first keyframe past n.
  const auto n = static_cast<std::size_t>(std::upper_bound(ids_.begin(), ids_.end(), max_id) - ids_.begin());
  std::vector<PlaceMatch> out;
  if (n == 0 || max_results < 1) return out;
  std::vector<double> score(n, 0.0);
  std::vector<std::uint32_t> touched;
  for (const WordWeight& q : v.entries) {
    if (q.word >= inverted_.size()) continue;
    for (const Posting& p : inverted_[q.word]) {
      if (p.keyframe >= n) break;
      if (score[p.keyframe] == 0) touched.push_back(p.keyframe);
      score[p.keyframe] += std::min(q.weight, p.weight);
    }
  }
  out.reserve(touched.size());
  for (std::uint32_t k : touched) out.push_back({ids_[k], score[k]});
  const auto better = [](const PlaceMatch& a, const PlaceMatch& b) {
    return a.score != b.score ? a.score > b.score : a.id < b.id;
  };
  const std::size_t m = std::min(out.size(), static_cast<std::size_t>(max_results));
  std::partial_sort(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(m), out.end(), better);
  out.resize(m);
  return out;
}

std::vector<PlaceMatch> KeyframeDatabase::query(const BowVector& v, int query_id) const {
  const long long max_id = static_cast<long long>(query_id) - opt_.min_id_gap;
  if (max_id < INT_MIN) return {};
  return query(v, opt_.max_results, static_cast<int>(max_id));
}

std::optional<double> KeyframeDatabase::neighbour_score(const BowVector& v, int query_id) const {
  const auto it = std::lower_bound(ids_.begin(), ids_.end(), query_id);
  if (it == ids_.begin()) return std::nullopt;
  return l1_score(v, vectors_[static_cast<std::size_t>(it - ids_.begin()) - 1]);
}

std::vector<PlaceMatch> KeyframeDatabase::query_normalized(const BowVector& v, int query_id) const {
  const std::optional<double> neighbour = neighbour_score(v, query_id);
  if (!neighbour) return {};
  std::vector<PlaceMatch> out = query(v, query_id);
  for (PlaceMatch& m : out) {
    const std::optional<double> s = normalized_score(m.score, *neighbour, opt_.min_neighbour_score);
    if (!s) return {};
    m.score = *s;
  }
  return out;
}

std::optional<double> normalized_score(double score, double neighbour, double min_neighbour) {
  if (!(neighbour >= min_neighbour) || neighbour <= 0) return std::nullopt;
  return score / neighbour;
}

}  // namespace popslam
