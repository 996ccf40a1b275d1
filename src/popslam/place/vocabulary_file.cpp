// The vocabulary file (docs/place.md): a 28-byte header, the child count and
// centroid of every node, the idf of every word, and an FNV-1a 64 checksum of
// all that precedes it. Little-endian, no padding; read in one go.
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>

#include "popslam/core/error.h"
#include "popslam/place/vocabulary.h"

namespace popslam {

static_assert(std::endian::native == std::endian::little, "the vocabulary file is read and written little-endian");

namespace {

constexpr char kMagic[8] = {'P', 'O', 'P', 'V', 'O', 'C', 'A', 'B'};
constexpr std::uint32_t kVersion = 1;
constexpr std::size_t kHeaderBytes = 8 + 5 * 4;  // magic, version, k, L, nodes, words
constexpr std::size_t kNodeBytes = 1 + 32;
constexpr std::size_t kChecksumBytes = 8;

std::uint64_t fnv1a64(const char* p, std::size_t n) {
  std::uint64_t h = 14695981039346656037ull;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(p[i]);
    h *= 1099511628211ull;
  }
  return h;
}

template <class T>
void put(std::vector<char>& out, const T& x) {
  const auto* p = reinterpret_cast<const char*>(&x);
  out.insert(out.end(), p, p + sizeof(T));
}

template <class T>
T get(const std::vector<char>& in, std::size_t& at) {
  T x;
  std::memcpy(&x, in.data() + at, sizeof(T));
  at += sizeof(T);
  return x;
}

}  // namespace

void Vocabulary::save(const std::string& path) const {
  require_nodes();
  std::vector<char> out;
  out.reserve(kHeaderBytes + node_count() * kNodeBytes + word_count() * 4 + kChecksumBytes);
  out.insert(out.end(), kMagic, kMagic + 8);
  put(out, kVersion);
  put(out, static_cast<std::uint32_t>(branching_));
  put(out, static_cast<std::uint32_t>(levels_));
  put(out, static_cast<std::uint32_t>(node_count()));
  put(out, static_cast<std::uint32_t>(word_count()));
  const auto* counts = reinterpret_cast<const char*>(child_count_.data());
  out.insert(out.end(), counts, counts + child_count_.size());
  const auto* centroids = reinterpret_cast<const char*>(centroid_.data());
  out.insert(out.end(), centroids, centroids + centroid_.size() * 32);
  const auto* idf = reinterpret_cast<const char*>(idf_.data());
  out.insert(out.end(), idf, idf + idf_.size() * 4);
  put(out, fnv1a64(out.data(), out.size()));
  std::ofstream f(path, std::ios::binary);
  if (!f || !f.write(out.data(), static_cast<std::streamsize>(out.size())) || !f.flush())
    throw Error("vocabulary: cannot write " + path);
}

Vocabulary Vocabulary::load(const std::string& path) {
  const auto fail = [&](const std::string& why) { return InputError(path, 0, "vocabulary: " + why); };
  std::ifstream f(path, std::ios::binary | std::ios::ate);
  if (!f) throw fail("cannot open the file");
  const std::streamoff size = f.tellg();
  if (size < 0) throw fail("cannot read the file");
  std::vector<char> in(static_cast<std::size_t>(size));
  f.seekg(0);
  if (!f.read(in.data(), size)) throw fail("cannot read the file");

  if (in.size() < kHeaderBytes) throw fail("truncated (" + std::to_string(in.size()) + " bytes, no header)");
  if (std::memcmp(in.data(), kMagic, 8) != 0) throw fail("not a popslam vocabulary (wrong magic)");
  std::size_t at = 8;
  const auto version = get<std::uint32_t>(in, at);
  if (version != kVersion)
    throw fail("format version " + std::to_string(version) + ", this build reads " + std::to_string(kVersion));
  const auto k = get<std::uint32_t>(in, at), levels = get<std::uint32_t>(in, at);
  const auto nodes = get<std::uint32_t>(in, at), words = get<std::uint32_t>(in, at);
  // 64-bit arithmetic: a corrupt count cannot overflow the expected size.
  const std::uint64_t expected = kHeaderBytes + std::uint64_t{nodes} * kNodeBytes + std::uint64_t{words} * 4 +
                                 kChecksumBytes;
  if (in.size() < expected)
    throw fail("truncated (" + std::to_string(in.size()) + " bytes, the header announces " +
               std::to_string(expected) + ")");
  if (in.size() > expected)
    throw fail(std::to_string(in.size() - expected) + " bytes after the end the header announces");
  std::size_t sum_at = in.size() - kChecksumBytes;
  if (get<std::uint64_t>(in, sum_at) != fnv1a64(in.data(), in.size() - kChecksumBytes))
    throw fail("checksum mismatch (corrupt file)");

  // A valid checksum over an inconsistent tree means a writer bug: still bad input.
  if (k < 2 || k > 255 || levels < 1 || levels > 10 || nodes < 1) throw fail("bad k, levels or node count");
  Vocabulary v;
  v.branching_ = static_cast<int>(k);
  v.levels_ = static_cast<int>(levels);
  v.child_count_.resize(nodes);
  std::memcpy(v.child_count_.data(), in.data() + at, nodes);
  at += nodes;
  v.centroid_.resize(nodes);
  std::memcpy(v.centroid_.data(), in.data() + at, std::size_t{nodes} * 32);
  at += std::size_t{nodes} * 32;
  v.idf_.resize(words);
  std::memcpy(v.idf_.data(), in.data() + at, std::size_t{words} * 4);

  std::uint64_t children = 0, leaves = 0;
  std::vector<std::uint8_t> depth(nodes, 0);
  for (std::uint32_t i = 0; i < nodes; ++i) {
    const std::uint8_t c = v.child_count_[i];
    if (c > k) throw fail("node " + std::to_string(i) + " has more than k children");
    if (c == 0) ++leaves;
    for (std::uint8_t j = 0; j < c; ++j) {
      const std::uint64_t child = 1 + children + j;  // breadth first: after its parent
      if (child <= i || child >= nodes || depth[i] + 1u > levels) throw fail("the tree does not fit its node count or levels");
      depth[child] = static_cast<std::uint8_t>(depth[i] + 1);
    }
    children += c;
  }
  if (children + 1 != nodes || leaves != words) throw fail("the tree does not match its node and word counts");
  for (float x : v.idf_)
    if (!std::isfinite(x) || x < 0) throw fail("an idf weight is negative or not finite");
  v.index_nodes();
  return v;
}

}  // namespace popslam
