#include "popslam/place/keyframe_database.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "popslam/core/error.h"

namespace popslam {
namespace {

// A random L1-normalised vector over a vocabulary of `words` words.
BowVector random_bow(std::mt19937& rng, int nonzero, int words) {
  std::vector<WordId> w;
  while (static_cast<int>(w.size()) < nonzero) {
    const WordId x = rng() % static_cast<unsigned>(words);
    if (std::find(w.begin(), w.end(), x) == w.end()) w.push_back(x);
  }
  std::sort(w.begin(), w.end());
  BowVector b;
  double total = 0;
  for (WordId x : w) {
    const float v = 0.1f + static_cast<float>(rng() % 1000) / 1000.0f;
    b.entries.push_back({x, v});
    total += v;
  }
  for (auto& e : b.entries) e.weight = static_cast<float>(e.weight / total);
  return b;
}

// s = 1 - 0.5 |a - b|_1 over all words, the definition the index must match.
double l1_by_definition(const BowVector& a, const BowVector& b) {
  std::map<WordId, double> d;
  for (const auto& e : a.entries) d[e.word] += e.weight;
  for (const auto& e : b.entries) d[e.word] -= e.weight;
  double l1 = 0;
  for (const auto& [w, x] : d) l1 += std::abs(x);
  return 1 - 0.5 * l1;
}

TEST(BowVector, L1ScoreMatchesDefinition) {
  std::mt19937 rng(3);
  for (int i = 0; i < 50; ++i) {
    const BowVector a = random_bow(rng, 40, 200), b = random_bow(rng, 60, 200);
    EXPECT_NEAR(l1_score(a, b), l1_by_definition(a, b), 1e-6);
  }
  const BowVector a = random_bow(rng, 40, 200);
  EXPECT_NEAR(l1_score(a, a), 1.0, 1e-6);
  BowVector disjoint;
  disjoint.entries.push_back({1000, 1.0f});
  EXPECT_EQ(l1_score(a, disjoint), 0.0);
}

TEST(KeyframeDatabase, QueryScoresAreTheL1ScoresInOrder) {
  std::mt19937 rng(4);
  KeyframeDatabase db;
  std::vector<BowVector> kf;
  for (int i = 0; i < 200; ++i) {
    kf.push_back(random_bow(rng, 30, 500));
    db.add(10 * i, kf.back());
  }
  const BowVector q = random_bow(rng, 30, 500);
  const std::vector<PlaceMatch> r = db.query(q, 20, 1000000);
  ASSERT_EQ(r.size(), 20u);
  // The brute-force ranking over every keyframe.
  std::vector<PlaceMatch> all;
  for (int i = 0; i < 200; ++i) all.push_back({10 * i, l1_score(q, kf[static_cast<std::size_t>(i)])});
  std::sort(all.begin(), all.end(), [](auto& a, auto& b) { return a.score != b.score ? a.score > b.score : a.id < b.id; });
  for (std::size_t i = 0; i < r.size(); ++i) {
    EXPECT_EQ(r[i].id, all[i].id);
    EXPECT_EQ(r[i].score, all[i].score);  // same float terms, same order
  }
}

TEST(KeyframeDatabase, ExcludesNewerAndNeighbours) {
  std::mt19937 rng(5);
  KeyframeDatabaseOptions o;
  o.min_id_gap = 5;
  o.max_results = 100;
  KeyframeDatabase db(o);
  const BowVector same = random_bow(rng, 20, 100);
  for (int id = 0; id < 30; ++id) db.add(id, same);
  // Every keyframe scores 1: only ids <= 20 - 5 may come back.
  const std::vector<PlaceMatch> r = db.query(same, 20);
  ASSERT_EQ(r.size(), 16u);
  for (const PlaceMatch& m : r) EXPECT_LE(m.id, 15);
  EXPECT_EQ(r.front().id, 0);  // equal scores: lower id first
  EXPECT_TRUE(db.query(same, 3).empty());
  EXPECT_EQ(db.query(same, 3, 10).size(), 3u);
  EXPECT_THROW(db.add(29, same), Error);  // ids must increase
}

TEST(KeyframeDatabase, NormalisedByTheKeyframeBefore) {
  std::mt19937 rng(6);
  KeyframeDatabaseOptions o;
  o.min_id_gap = 10;
  KeyframeDatabase db(o);
  // Keyframe 0 has words below 1000, the others words from 1000 on.
  const BowVector loop = random_bow(rng, 30, 1000);
  db.add(0, loop);
  for (int id = 1; id < 20; ++id) {
    BowVector v = random_bow(rng, 30, 1000);
    for (auto& e : v.entries) e.word += 1000;
    db.add(id, v);
  }
  // The query is half keyframe 0 and half keyframe 19 (the one before it):
  // 0.5 against both, so keyframe 0 normalised is 1.
  BowVector q;
  for (const auto& e : loop.entries) q.entries.push_back({e.word, e.weight * 0.5f});
  for (const auto& e : db.vector_of(19).entries) q.entries.push_back({e.word, e.weight * 0.5f});
  const double neighbour = *db.neighbour_score(q, 20);
  EXPECT_NEAR(neighbour, l1_score(q, db.vector_of(19)), 1e-12);
  const std::vector<PlaceMatch> raw = db.query(q, 20), norm = db.query_normalized(q, 20);
  ASSERT_FALSE(raw.empty());
  ASSERT_EQ(raw.size(), norm.size());
  EXPECT_EQ(raw.front().id, 0);
  EXPECT_NEAR(raw.front().score, 0.5, 1e-6);
  EXPECT_NEAR(norm.front().score, 1.0, 1e-5);
  for (std::size_t i = 0; i < raw.size(); ++i) EXPECT_NEAR(norm[i].score, raw[i].score / neighbour, 1e-12);
  EXPECT_FALSE(db.neighbour_score(q, 0).has_value());  // nothing before keyframe 0
  EXPECT_FALSE(normalized_score(0.3, 0.001, 0.005).has_value());
  EXPECT_DOUBLE_EQ(*normalized_score(0.3, 0.6, 0.005), 0.5);
}

TEST(KeyframeDatabase, OptionsChecked) {
  KeyframeDatabaseOptions o;
  o.max_results = 0;
  EXPECT_THROW(KeyframeDatabase{o}, Error);
  o = {};
  o.min_neighbour_score = 2;
  EXPECT_THROW(o.check(), Error);
}

}  // namespace
}  // namespace popslam
