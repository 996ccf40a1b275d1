#include "popslam/place/vocabulary.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <random>

#include "popslam/core/error.h"
#include "popslam/place/binary_kmedians.h"

namespace popslam {

void VocabularyOptions::check() const {
  // Child counts are stored in one byte.
  if (branching < 2 || branching > 255) throw Error("vocabulary: branching must be in [2, 255]");
  if (levels < 1 || levels > 10) throw Error("vocabulary: levels must be in [1, 10]");
  if (iterations < 0) throw Error("vocabulary: iterations must be >= 0");
  if (seed < 0) throw Error("vocabulary: seed must be >= 0");
}

void Vocabulary::require_nodes() const {
  if (child_count_.empty()) throw Error("vocabulary: empty (neither trained nor loaded)");
}

void Vocabulary::index_nodes() {
  const std::size_t n = child_count_.size();
  first_child_.assign(n, 0);
  word_.assign(n, -1);
  std::uint32_t next = 1, words = 0;
  for (std::size_t i = 0; i < n; ++i) {
    first_child_[i] = next;
    next += child_count_[i];
    if (child_count_[i] == 0) word_[i] = static_cast<std::int32_t>(words++);
  }
}

Vocabulary Vocabulary::train(const std::vector<cv::Mat>& image_descriptors, const VocabularyOptions& opt) {
  opt.check();
  std::vector<Descriptor256> all;
  std::vector<std::pair<std::size_t, std::size_t>> image_range;  // [begin, end) into all
  for (const cv::Mat& m : image_descriptors) {
    const std::vector<Descriptor256> d = to_descriptors(m);
    image_range.emplace_back(all.size(), all.size() + d.size());
    all.insert(all.end(), d.begin(), d.end());
  }
  if (all.empty()) throw Error("vocabulary: no training descriptors");

  Vocabulary v;
  v.branching_ = opt.branching;
  v.levels_ = opt.levels;
  v.child_count_.push_back(0);
  v.centroid_.push_back(Descriptor256{});
  // Breadth first: a node's children are appended when it is split, so they
  // are consecutive and the nodes come out in the order the file stores them.
  struct Pending {
    std::size_t node;
    int depth;
    std::vector<int> members;
  };
  std::deque<Pending> queue;
  {
    std::vector<int> members(all.size());
    for (std::size_t i = 0; i < all.size(); ++i) members[i] = static_cast<int>(i);
    queue.push_back({0, 0, std::move(members)});
  }
  std::mt19937 rng(static_cast<std::mt19937::result_type>(opt.seed));
  while (!queue.empty()) {
    Pending p = std::move(queue.front());
    queue.pop_front();
    // A node with at most k descriptors stays a word: splitting it would
    // make words of single descriptors.
    if (p.depth >= opt.levels || static_cast<int>(p.members.size()) <= opt.branching) continue;
    KMediansResult r = kmedians_binary(all, p.members, opt.branching, opt.iterations, rng);
    if (r.centres.size() < 2) continue;  // all members alike
    const std::size_t first = v.child_count_.size();
    v.child_count_[p.node] = static_cast<std::uint8_t>(r.centres.size());
    std::vector<std::vector<int>> child_members(r.centres.size());
    for (std::size_t i = 0; i < p.members.size(); ++i)
      child_members[static_cast<std::size_t>(r.assignment[i])].push_back(p.members[i]);
    for (std::size_t c = 0; c < r.centres.size(); ++c) {
      v.child_count_.push_back(0);
      v.centroid_.push_back(r.centres[c]);
      queue.push_back({first + c, p.depth + 1, std::move(child_members[c])});
    }
  }
  v.index_nodes();

  // idf(w) = log(N / n_w), N the training images with descriptors, n_w
  // those with a descriptor in w (a word no image reaches counts as in one).
  const auto n_words = static_cast<std::size_t>(std::count(v.child_count_.begin(), v.child_count_.end(), 0));
  std::vector<int> images_with(n_words, 0);
  std::vector<WordId> words;
  for (const auto& [begin, end] : image_range) {
    words.clear();
    for (std::size_t i = begin; i < end; ++i) words.push_back(v.descend(all[i], 0, nullptr));
    std::sort(words.begin(), words.end());
    words.erase(std::unique(words.begin(), words.end()), words.end());
    for (WordId w : words) ++images_with[w];
  }
  const auto n_images = static_cast<double>(
      std::count_if(image_range.begin(), image_range.end(), [](const auto& r) { return r.first < r.second; }));
  v.idf_.resize(n_words);
  for (std::size_t w = 0; w < n_words; ++w)
    v.idf_[w] = static_cast<float>(std::log(n_images / std::max(images_with[w], 1)));
  return v;
}

WordId Vocabulary::descend(const Descriptor256& d, int level, std::uint32_t* node_at_level) const {
  std::uint32_t node = 0;
  int depth = 0;
  while (child_count_[node] > 0) {
    const std::uint32_t first = first_child_[node];
    node = first + static_cast<std::uint32_t>(nearest_descriptor(d, &centroid_[first], child_count_[node]).index);
    if (++depth == level && node_at_level) *node_at_level = node;
  }
  if (node_at_level && depth < level) *node_at_level = node;
  return static_cast<WordId>(word_[node]);
}

BowVector Vocabulary::weigh(std::vector<WordId>& words) const {
  std::sort(words.begin(), words.end());
  BowVector v;
  double total = 0;
  for (std::size_t i = 0; i < words.size();) {
    std::size_t j = i;
    while (j < words.size() && words[j] == words[i]) ++j;
    const double w = static_cast<double>(j - i) * idf_[words[i]];
    if (w > 0) {  // a word in every training image carries nothing
      v.entries.push_back({words[i], static_cast<float>(w)});
      total += w;
    }
    i = j;
  }
  for (WordWeight& e : v.entries) e.weight = static_cast<float>(e.weight / total);
  return v;
}

BowVector Vocabulary::transform(const cv::Mat& descriptors) const {
  require_nodes();
  const std::vector<Descriptor256> d = to_descriptors(descriptors);
  std::vector<WordId> words;
  words.reserve(d.size());
  for (const Descriptor256& x : d) words.push_back(descend(x, 0, nullptr));
  return weigh(words);
}

BowVector Vocabulary::transform(const cv::Mat& descriptors, int level, DirectIndex& direct) const {
  require_nodes();
  if (level < 1 || level > levels_) throw Error("vocabulary: direct index level must be in [1, levels]");
  const std::vector<Descriptor256> d = to_descriptors(descriptors);
  std::vector<WordId> words;
  words.reserve(d.size());
  std::vector<std::pair<std::uint32_t, int>> node_feature;
  node_feature.reserve(d.size());
  for (std::size_t i = 0; i < d.size(); ++i) {
    std::uint32_t node = 0;
    words.push_back(descend(d[i], level, &node));
    node_feature.emplace_back(node, static_cast<int>(i));
  }
  std::sort(node_feature.begin(), node_feature.end());
  direct.clear();
  for (const auto& [node, feature] : node_feature) {
    if (direct.empty() || direct.back().first != node) direct.emplace_back(node, std::vector<int>{});
    direct.back().second.push_back(feature);
  }
  return weigh(words);
}

}  // namespace popslam
