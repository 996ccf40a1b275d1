#include "popslam/place/vocabulary.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <numeric>

#include "popslam/core/error.h"
#include "popslam/place/binary_kmedians.h"
#include "random_descriptors.h"

namespace popslam {
namespace {

VocabularyOptions small_tree() {
  VocabularyOptions o;
  o.branching = 4;
  o.levels = 3;
  o.seed = 5;
  return o;
}

TEST(Kmedians, FindsWellSeparatedPrototypes) {
  // 4 prototypes, 5 % of bits flipped: members are ~13 bits from their
  // prototype and ~128 from the others, so k = 4 must put each prototype's
  // copies in one cluster (k-means++ seeding picks one per prototype with
  // overwhelming probability: a second pick in the same group weighs 13^2
  // against 128^2).
  const std::vector<cv::Mat> imgs = test::clustered_descriptors(1, 400, 4, 0.05, 3);
  const std::vector<Descriptor256> all = to_descriptors(imgs[0]);
  std::vector<int> members(all.size());
  std::iota(members.begin(), members.end(), 0);
  std::mt19937 rng(1);
  const KMediansResult r = kmedians_binary(all, members, 4, 8, rng);
  ASSERT_EQ(r.centres.size(), 4u);
  for (std::size_t i = 0; i < all.size(); ++i)
    EXPECT_LT(hamming(all[i], r.centres[static_cast<std::size_t>(r.assignment[i])]), 40) << i;
}

TEST(Kmedians, MajorityCentreIsBitwiseMedian) {
  std::vector<Descriptor256> all = {{0b0111, 0, 0, 0}, {0b0011, 0, 0, 0}, {0b0001, 0, 0, ~0ull}};
  std::vector<Descriptor256> centres;
  std::vector<int> count;
  majority_centres(all, {0, 1, 2}, {0, 0, 0}, 1, centres, count);
  EXPECT_EQ(count[0], 3);
  EXPECT_EQ(centres[0][0], 0b0011u);
  EXPECT_EQ(centres[0][3], 0u);
}

TEST(Vocabulary, TreeShapeAndIdf) {
  const Vocabulary v = Vocabulary::train(test::clustered_descriptors(8, 100, 16, 0.1, 1), small_tree());
  EXPECT_EQ(v.branching(), 4);
  EXPECT_EQ(v.levels(), 3);
  // 800 descriptors fill the tree: at most 1 + 4 + 16 + 64 nodes, 64 words.
  EXPECT_LE(v.node_count(), 85u);
  EXPECT_LE(v.word_count(), 64u);
  EXPECT_GT(v.word_count(), 16u);
  for (WordId w = 0; w < v.word_count(); ++w) {
    EXPECT_GE(v.idf(w), 0.0f);
    EXPECT_LE(v.idf(w), std::log(8.0f) + 1e-6f);
  }
}

TEST(Vocabulary, DeterministicForSameInputAndSeed) {
  const auto data = test::clustered_descriptors(6, 100, 12, 0.1, 2);
  const std::string a = testing::TempDir() + "vocab_a.bin", b = testing::TempDir() + "vocab_b.bin",
                    c = testing::TempDir() + "vocab_c.bin";
  Vocabulary::train(data, small_tree()).save(a);
  Vocabulary::train(data, small_tree()).save(b);
  VocabularyOptions other = small_tree();
  other.seed = 6;
  Vocabulary::train(data, other).save(c);
  const auto bytes = [](const std::string& p) {
    std::ifstream f(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
  };
  EXPECT_EQ(bytes(a), bytes(b));
  EXPECT_FALSE(bytes(a).empty());
  EXPECT_NE(bytes(a), bytes(c));  // the seed is used
}

TEST(Vocabulary, TransformIsNormalisedAndSorted) {
  const auto data = test::clustered_descriptors(8, 100, 16, 0.1, 4);
  const Vocabulary v = Vocabulary::train(data, small_tree());
  const BowVector b = v.transform(data[0]);
  ASSERT_FALSE(b.empty());
  double sum = 0;
  for (std::size_t i = 0; i < b.size(); ++i) {
    EXPECT_GT(b.entries[i].weight, 0.0f);
    EXPECT_LT(b.entries[i].word, v.word_count());
    if (i > 0) {
      EXPECT_LT(b.entries[i - 1].word, b.entries[i].word);
    }
    sum += b.entries[i].weight;
  }
  EXPECT_NEAR(sum, 1.0, 1e-5);
  EXPECT_NEAR(l1_score(b, b), 1.0, 1e-5);
  EXPECT_TRUE(v.transform(cv::Mat()).empty());
  EXPECT_THROW(v.transform(cv::Mat(3, 16, CV_8U, cv::Scalar(0))), Error);
}

TEST(Vocabulary, DirectIndexGroupsEveryFeatureOnce) {
  const auto data = test::clustered_descriptors(8, 100, 16, 0.1, 4);
  const Vocabulary v = Vocabulary::train(data, small_tree());
  DirectIndex direct;
  const BowVector with = v.transform(data[1], 2, direct);
  const BowVector without = v.transform(data[1]);
  ASSERT_EQ(with.size(), without.size());
  std::vector<int> seen;
  for (std::size_t i = 0; i < direct.size(); ++i) {
    // Depth-2 nodes are 5..20 in breadth-first order (1 root, 4 at depth 1).
    EXPECT_GE(direct[i].first, 5u);
    EXPECT_LE(direct[i].first, 20u);
    if (i > 0) {
      EXPECT_LT(direct[i - 1].first, direct[i].first);
    }
    seen.insert(seen.end(), direct[i].second.begin(), direct[i].second.end());
  }
  std::sort(seen.begin(), seen.end());
  std::vector<int> all(100);
  std::iota(all.begin(), all.end(), 0);
  EXPECT_EQ(seen, all);
  EXPECT_THROW(v.transform(data[1], 4, direct), Error);
}

TEST(Vocabulary, RejectsBadOptionsAndNoData) {
  VocabularyOptions o = small_tree();
  o.branching = 1;
  EXPECT_THROW(o.check(), Error);
  o = small_tree();
  o.levels = 0;
  EXPECT_THROW(o.check(), Error);
  EXPECT_THROW(Vocabulary::train({}, small_tree()), Error);
  EXPECT_THROW(Vocabulary{}.transform(cv::Mat(1, 32, CV_8U, cv::Scalar(0))), Error);  // neither trained nor loaded
}

}  // namespace
}  // namespace popslam
