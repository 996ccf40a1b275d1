#include "popslam/place/binary_kmedians.h"

#include <cstdint>

#include "popslam/core/error.h"

namespace popslam {

namespace {

// Uniform in [0, bound) from two raw draws (the modulo bias is below 2^-30
// for any bound the training sees; what matters is that it is portable).
std::uint64_t draw(std::mt19937& rng, std::uint64_t bound) {
  const std::uint64_t hi = rng(), lo = rng();
  return ((hi << 32) | lo) % bound;
}

std::vector<Descriptor256> seed_centres(const std::vector<Descriptor256>& all, const std::vector<int>& members, int k,
                                        std::mt19937& rng) {
  const std::size_t n = members.size();
  std::vector<Descriptor256> centres;
  centres.push_back(all[static_cast<std::size_t>(members[draw(rng, n)])]);
  std::vector<std::uint64_t> d2(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto h = static_cast<std::uint64_t>(hamming(all[static_cast<std::size_t>(members[i])], centres[0]));
    d2[i] = h * h;
  }
  while (static_cast<int>(centres.size()) < k) {
    std::uint64_t total = 0;
    for (std::uint64_t x : d2) total += x;
    if (total == 0) break;  // every member equals a centre: no more distinct values
    std::uint64_t r = draw(rng, total);
    std::size_t pick = 0;
    while (r >= d2[pick]) r -= d2[pick++];
    const Descriptor256 c = all[static_cast<std::size_t>(members[pick])];
    centres.push_back(c);
    for (std::size_t i = 0; i < n; ++i) {
      const auto h = static_cast<std::uint64_t>(hamming(all[static_cast<std::size_t>(members[i])], c));
      if (h * h < d2[i]) d2[i] = h * h;
    }
  }
  return centres;
}

// Nearest centre per member; returns whether any assignment changed.
bool assign(const std::vector<Descriptor256>& all, const std::vector<int>& members,
            const std::vector<Descriptor256>& centres, std::vector<int>& assignment) {
  bool changed = false;
  const int nc = static_cast<int>(centres.size());
  for (std::size_t i = 0; i < members.size(); ++i) {
    const int a = nearest_descriptor(all[static_cast<std::size_t>(members[i])], centres.data(), nc).index;
    if (a != assignment[i]) {
      assignment[i] = a;
      changed = true;
    }
  }
  return changed;
}

}  // namespace

void majority_centres(const std::vector<Descriptor256>& all, const std::vector<int>& members,
                      const std::vector<int>& assignment, int k, std::vector<Descriptor256>& centres,
                      std::vector<int>& count) {
  std::vector<std::array<int, 256>> ones(static_cast<std::size_t>(k));
  for (auto& o : ones) o.fill(0);
  count.assign(static_cast<std::size_t>(k), 0);
  for (std::size_t i = 0; i < members.size(); ++i) {
    const auto c = static_cast<std::size_t>(assignment[i]);
    const Descriptor256& d = all[static_cast<std::size_t>(members[i])];
    ++count[c];
    for (int w = 0; w < 4; ++w) {
      std::uint64_t bits = d[static_cast<std::size_t>(w)];
      while (bits) {  // set bits only: ORB descriptors are about half ones
        ++ones[c][static_cast<std::size_t>(w * 64 + __builtin_ctzll(bits))];
        bits &= bits - 1;
      }
    }
  }
  centres.assign(static_cast<std::size_t>(k), Descriptor256{});
  for (std::size_t c = 0; c < static_cast<std::size_t>(k); ++c)
    for (int b = 0; b < 256; ++b)
      if (2 * ones[c][static_cast<std::size_t>(b)] > count[c])
        centres[c][static_cast<std::size_t>(b / 64)] |= std::uint64_t{1} << (b % 64);
}

KMediansResult kmedians_binary(const std::vector<Descriptor256>& all, const std::vector<int>& members, int k,
                               int iterations, std::mt19937& rng) {
  if (members.empty() || k < 1) throw Error("place: k-medians needs members and k >= 1");
  KMediansResult r;
  r.centres = seed_centres(all, members, k, rng);
  r.assignment.assign(members.size(), -1);
  assign(all, members, r.centres, r.assignment);
  std::vector<int> count;
  for (int it = 0; it < iterations; ++it) {
    majority_centres(all, members, r.assignment, static_cast<int>(r.centres.size()), r.centres, count);
    if (!assign(all, members, r.centres, r.assignment)) break;
  }
  // Drop centres left without members (renumbering the rest in order). The
  // centres are not updated again: each member stays with its nearest centre,
  // the one a descent of the tree takes it to.
  count.assign(r.centres.size(), 0);
  for (int a : r.assignment) ++count[static_cast<std::size_t>(a)];
  std::vector<int> renumber(r.centres.size(), -1);
  std::vector<Descriptor256> kept;
  for (std::size_t c = 0; c < r.centres.size(); ++c)
    if (count[c] > 0) {
      renumber[c] = static_cast<int>(kept.size());
      kept.push_back(r.centres[c]);
    }
  for (int& a : r.assignment) a = renumber[static_cast<std::size_t>(a)];
  r.centres = std::move(kept);
  return r;
}

}  // namespace popslam
