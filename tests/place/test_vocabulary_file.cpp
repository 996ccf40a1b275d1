// The vocabulary file: round trip, and every way a file can be bad is an
// InputError that names it.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <iterator>

#include "popslam/core/error.h"
#include "popslam/place/vocabulary.h"
#include "random_descriptors.h"

namespace popslam {
namespace {

std::string read_bytes(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

void write_bytes(const std::string& p, const std::string& bytes) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

class VocabularyFile : public testing::Test {
 protected:
  void SetUp() override {
    VocabularyOptions o;
    o.branching = 4;
    o.levels = 3;
    data_ = test::clustered_descriptors(6, 100, 12, 0.1, 7);
    vocab_ = Vocabulary::train(data_, o);
    vocab_.save(path_);
    bytes_ = read_bytes(path_);
  }
  // Loading throws InputError whose file is the path and whose message has
  // the given words.
  void expect_rejected(const std::string& bytes, const std::string& words) {
    const std::string bad = testing::TempDir() + "vocab_bad.bin";
    write_bytes(bad, bytes);
    try {
      Vocabulary::load(bad);
      ADD_FAILURE() << "loaded a bad file (" << words << ")";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), bad);
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  }
  // Replaces the checksum by that of the altered bytes, so that a later
  // check has to find the problem.
  static std::string with_checksum(std::string b) {
    std::uint64_t h = 14695981039346656037ull;
    for (std::size_t i = 0; i + 8 < b.size(); ++i) {
      h ^= static_cast<unsigned char>(b[i]);
      h *= 1099511628211ull;
    }
    std::memcpy(b.data() + b.size() - 8, &h, 8);
    return b;
  }

  std::string path_ = testing::TempDir() + "vocab_file.bin";
  std::vector<cv::Mat> data_;
  Vocabulary vocab_;
  std::string bytes_;
};

TEST_F(VocabularyFile, RoundTripIsExact) {
  const Vocabulary back = Vocabulary::load(path_);
  EXPECT_EQ(back.branching(), vocab_.branching());
  EXPECT_EQ(back.levels(), vocab_.levels());
  EXPECT_EQ(back.node_count(), vocab_.node_count());
  ASSERT_EQ(back.word_count(), vocab_.word_count());
  for (WordId w = 0; w < back.word_count(); ++w) EXPECT_EQ(back.idf(w), vocab_.idf(w));
  // Same words and weights to the bit, and the same file when saved again.
  for (const cv::Mat& d : data_) {
    const BowVector a = vocab_.transform(d), b = back.transform(d);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a.entries[i].word, b.entries[i].word);
      EXPECT_EQ(a.entries[i].weight, b.entries[i].weight);
    }
  }
  const std::string again = testing::TempDir() + "vocab_again.bin";
  back.save(again);
  EXPECT_EQ(read_bytes(again), bytes_);
  // Header 28 + 33 a node + 4 a word + checksum 8 (docs/place.md).
  EXPECT_EQ(bytes_.size(), 28 + 33 * vocab_.node_count() + 4 * vocab_.word_count() + 8);
}

TEST_F(VocabularyFile, MissingFileNamesIt) {
  const std::string missing = testing::TempDir() + "no_such_vocabulary.bin";
  try {
    Vocabulary::load(missing);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), missing);
  }
}

TEST_F(VocabularyFile, Truncated) {
  expect_rejected(bytes_.substr(0, bytes_.size() - 1), "truncated");
  expect_rejected(bytes_.substr(0, bytes_.size() / 2), "truncated");
  expect_rejected(bytes_.substr(0, 10), "truncated");
  expect_rejected("", "truncated");
}

TEST_F(VocabularyFile, TrailingBytes) { expect_rejected(bytes_ + "x", "after the end"); }

TEST_F(VocabularyFile, WrongMagic) {
  std::string b = bytes_;
  b[0] = 'X';
  expect_rejected(b, "magic");
}

TEST_F(VocabularyFile, WrongVersion) {
  std::string b = bytes_;
  b[8] = 2;  // version, little-endian u32 after the magic
  expect_rejected(b, "version 2");
}

TEST_F(VocabularyFile, ChecksumMismatch) {
  // A flipped bit anywhere in the centroids, the idf weights or the
  // checksum itself.
  for (std::size_t at : {bytes_.size() / 2, bytes_.size() - 9, bytes_.size() - 1}) {
    std::string b = bytes_;
    b[at] = static_cast<char>(b[at] ^ 0x10);
    expect_rejected(b, "checksum");
  }
}

TEST_F(VocabularyFile, InconsistentTreeWithValidChecksum) {
  std::string b = bytes_;
  b[28] = 0;  // the root's child count: the tree no longer reaches its nodes
  expect_rejected(with_checksum(b), "tree");
  b = bytes_;
  b[12] = 1;  // k = 1
  expect_rejected(with_checksum(b), "bad k");
}

}  // namespace
}  // namespace popslam
