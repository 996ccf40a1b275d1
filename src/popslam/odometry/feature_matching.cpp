#include "popslam/odometry/feature_matching.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
#include <immintrin.h>
#define POPSLAM_HAVE_X86_KERNELS 1
#endif

#include "popslam/core/error.h"

namespace popslam {

namespace {

// Descriptors as 64-bit words (zero-padded): Hamming distance by popcount.
struct Words {
  int n = 0, words = 0;
  std::vector<std::uint64_t> w;
  const std::uint64_t* row(int i) const { return w.data() + static_cast<std::size_t>(i) * static_cast<std::size_t>(words); }
};

Words to_words(const cv::Mat& d) {
  Words out;
  out.n = d.rows;
  out.words = (d.cols + 7) / 8;
  out.w.assign(static_cast<std::size_t>(out.n) * static_cast<std::size_t>(out.words), 0);
  for (int i = 0; i < d.rows; ++i) std::memcpy(out.w.data() + static_cast<std::size_t>(i) * static_cast<std::size_t>(out.words), d.ptr<uchar>(i), static_cast<std::size_t>(d.cols));
  return out;
}

// The matcher's inner loop is a descriptor comparison per candidate pair
// (~1M per cabinet keyframe pair: features cluster on the one textured
// object, so the search radius cannot prune them). The popcnt instruction is
// not in the x86-64 baseline; target_clones picks it at load time where the
// CPU has it, without -march flags.
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
#define POPSLAM_POPCNT_CLONES __attribute__((target_clones("popcnt", "default")))
#else
#define POPSLAM_POPCNT_CLONES
#endif

// Entries past the last of the grid's x, y, word_major (each word's run)
// and Best's back arrays: the avx2 kernel's eight-lane loads and stores at a
// tail stay in bounds without masked moves (microcoded on AMD).
constexpr int kLanePad = 8;

// Cur keypoints bucketed in square cells (counting sort, keypoint order kept
// within a cell). Cells are stored column by column (x outer, y inner), the
// order the search visits them in, so the cells of one column of the search
// window are one contiguous run of entries.
struct Grid {
  double cell = 1e9;
  int reach = 1;  // cells searched on each side
  int gw = 1, gh = 1;
  std::vector<int> start;  // gw*gh+1 offsets into the arrays below
  std::vector<float> x, y;
  std::vector<int> id;     // keypoint index in cur
  Words desc;              // one row per entry
  // 4-word descriptors also word-major (word w of entry s at w * n + s):
  // eight (four) entries' word w are one vector load for the avx512 (avx2) kernel.
  std::vector<std::uint64_t> word_major;
};

int cell_coord(float v, double cell, int n) {
  return std::clamp(static_cast<int>(std::floor(v / cell)), 0, n - 1);
}

Grid make_grid(const FeatureFrame& cur, const Words& words, double cell) {
  Grid g;
  g.cell = cell;
  float xmax = 0, ymax = 0;
  for (const cv::Point2f& k : cur.points) {
    xmax = std::max(xmax, k.x);
    ymax = std::max(ymax, k.y);
  }
  g.gw = std::min(1 + static_cast<int>(xmax / cell), 4096);
  g.gh = std::min(1 + static_cast<int>(ymax / cell), 4096);
  const int nc = static_cast<int>(cur.points.size());
  std::vector<int> c(static_cast<std::size_t>(nc));
  g.start.assign(static_cast<std::size_t>(g.gw * g.gh + 1), 0);
  for (int j = 0; j < nc; ++j) {
    const cv::Point2f& q = cur.points[static_cast<std::size_t>(j)];
    c[static_cast<std::size_t>(j)] = cell_coord(q.x, cell, g.gw) * g.gh + cell_coord(q.y, cell, g.gh);
    ++g.start[static_cast<std::size_t>(c[static_cast<std::size_t>(j)]) + 1];
  }
  for (std::size_t i = 1; i < g.start.size(); ++i) g.start[i] += g.start[i - 1];
  std::vector<int> fill(g.start.begin(), g.start.end() - 1);
  g.x.resize(static_cast<std::size_t>(nc + kLanePad));
  g.y.resize(static_cast<std::size_t>(nc + kLanePad));
  g.id.resize(static_cast<std::size_t>(nc));
  g.desc.n = nc;
  g.desc.words = words.words;
  g.desc.w.resize(words.w.size());
  if (words.words == 4) g.word_major.resize(words.w.size() + kLanePad);
  for (int j = 0; j < nc; ++j) {
    const auto s = static_cast<std::size_t>(fill[static_cast<std::size_t>(c[static_cast<std::size_t>(j)])]++);
    const cv::Point2f& q = cur.points[static_cast<std::size_t>(j)];
    g.x[s] = q.x;
    g.y[s] = q.y;
    g.id[s] = j;
    std::copy_n(words.row(j), words.words, g.desc.w.data() + s * static_cast<std::size_t>(words.words));
    if (words.words == 4)
      for (std::size_t w = 0; w < 4; ++w) g.word_major[w * static_cast<std::size_t>(nc) + s] = words.row(j)[w];
  }
  return g;
}

// The search window of a query: per column of cells, entries [begin, end).
struct Column {
  int begin = 0, end = 0;
};

// Fills cols (at most 2 reach + 1) for a query at p; returns their number.
int window(const Grid& g, const cv::Point2f& p, Column* cols) {
  // Clamped like the cur keypoints' cells (make_grid): a keypoint outside
  // the grid still visits the border cells that hold the clamped ones.
  const int gx = cell_coord(p.x, g.cell, g.gw), gy = cell_coord(p.y, g.cell, g.gh);
  const int cy0 = std::max(gy - g.reach, 0), cy1 = std::min(gy + g.reach, g.gh - 1);
  int n = 0;
  for (int cx = std::max(gx - g.reach, 0); cx <= std::min(gx + g.reach, g.gw - 1); ++cx) {
    const auto first = static_cast<std::size_t>(cx * g.gh + cy0), last = static_cast<std::size_t>(cx * g.gh + cy1);
    cols[n++] = {g.start[first], g.start[last + 1]};
  }
  return n;
}

constexpr int kNone = 1 << 30;
constexpr int kMaxColumns = 5;  // 2 reach + 1, reach <= 2

struct Best {
  std::vector<int> best, second, best_s;  // per prev keypoint; best_s: grid entry
  std::vector<int> back, back_i;          // per grid entry
};

// One candidate pair (query i, grid entry s) at Hamming distance d. Queries
// come in increasing i and visit an entry at most once, so keeping the
// first of equal back distances gives the smaller prev index a cur keypoint.
inline void consider_for_query(Best& b, std::size_t i, int s, int d) {
  if (d < b.best[i]) {
    b.second[i] = b.best[i];
    b.best[i] = d;
    b.best_s[i] = s;
  } else if (d < b.second[i]) {
    b.second[i] = d;
  }
}

// kW > 0: descriptors of exactly kW words (ORB: 4), unrolled; 0: any.
template <int kW>
POPSLAM_POPCNT_CLONES void search_scalar(const std::vector<cv::Point2f>& at, const Words& pw, const Grid& g, double r2,
                                         Best& b) {
  const int W = kW > 0 ? kW : pw.words;
  Column cols[kMaxColumns];
  for (int i = 0; i < pw.n; ++i) {
    const cv::Point2f& p = at[static_cast<std::size_t>(i)];
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
    const std::uint64_t* a = pw.row(i);
    const auto ui = static_cast<std::size_t>(i);
    const int nc = window(g, p, cols);
    for (int c = 0; c < nc; ++c)
      for (int s = cols[c].begin; s < cols[c].end; ++s) {
        const auto us = static_cast<std::size_t>(s);
        const float ex = p.x - g.x[us], ey = p.y - g.y[us];
        if (ex * ex + ey * ey > r2) continue;
        const std::uint64_t* q = g.desc.w.data() + us * static_cast<std::size_t>(W);
        int d = 0;
        for (int w = 0; w < W; ++w) d += __builtin_popcountll(a[w] ^ q[w]);
        consider_for_query(b, ui, s, d);
        if (d < b.back[us]) {
          b.back[us] = d;
          b.back_i[us] = i;
        }
      }
  }
}

#if defined(POPSLAM_HAVE_X86_KERNELS)
// Eight grid entries per step: radius test, four-word Hamming distance and
// the back update as vectors; the query's best / second-best update, which
// depends on order, runs lane by lane, only for the lanes that beat the
// current second best (few once the search has warmed up). Bit-identical to
// search_scalar: the radius test is the same float arithmetic (this file is
// built with -ffp-contract=off, so no fused multiply-add) compared in double.
__attribute__((target("avx512f,avx512vl,avx512vpopcntdq"))) void search_avx512(const std::vector<cv::Point2f>& at,
                                                                               const Words& pw, const Grid& g,
                                                                               double r2, Best& b) {
  const auto n = static_cast<std::size_t>(g.desc.n);
  const std::uint64_t* w0 = g.word_major.data();
  const std::uint64_t *w1 = w0 + n, *w2 = w0 + 2 * n, *w3 = w0 + 3 * n;
  const __m512d r2v = _mm512_set1_pd(r2);
  Column cols[kMaxColumns];
  alignas(32) int lane_d[8];
  for (int i = 0; i < pw.n; ++i) {
    const cv::Point2f& p = at[static_cast<std::size_t>(i)];
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
    const std::uint64_t* a = pw.row(i);
    const auto ui = static_cast<std::size_t>(i);
    const __m256 px = _mm256_set1_ps(p.x), py = _mm256_set1_ps(p.y);
    const __m512i a0 = _mm512_set1_epi64(static_cast<long long>(a[0])), a1 = _mm512_set1_epi64(static_cast<long long>(a[1]));
    const __m512i a2 = _mm512_set1_epi64(static_cast<long long>(a[2])), a3 = _mm512_set1_epi64(static_cast<long long>(a[3]));
    const __m256i iv = _mm256_set1_epi32(i);
    const int nc = window(g, p, cols);
    for (int c = 0; c < nc; ++c)
      for (int s = cols[c].begin; s < cols[c].end; s += 8) {
        const int left = cols[c].end - s;
        const auto m = static_cast<__mmask8>(left >= 8 ? 0xFF : (1u << left) - 1);
        const __m256 ex = _mm256_sub_ps(px, _mm256_maskz_loadu_ps(m, g.x.data() + s));
        const __m256 ey = _mm256_sub_ps(py, _mm256_maskz_loadu_ps(m, g.y.data() + s));
        const __m256 e2 = _mm256_add_ps(_mm256_mul_ps(ex, ex), _mm256_mul_ps(ey, ey));
        // Not greater (NaN included), as the scalar `if (e2 > r2) continue`.
        const __mmask8 in = _mm512_mask_cmp_pd_mask(m, _mm512_maskz_cvtps_pd(m, e2), r2v, _CMP_NGT_UQ);
        if (!in) continue;
        __m512i d = _mm512_popcnt_epi64(_mm512_xor_si512(a0, _mm512_maskz_loadu_epi64(in, w0 + s)));
        d = _mm512_add_epi64(d, _mm512_popcnt_epi64(_mm512_xor_si512(a1, _mm512_maskz_loadu_epi64(in, w1 + s))));
        d = _mm512_add_epi64(d, _mm512_popcnt_epi64(_mm512_xor_si512(a2, _mm512_maskz_loadu_epi64(in, w2 + s))));
        d = _mm512_add_epi64(d, _mm512_popcnt_epi64(_mm512_xor_si512(a3, _mm512_maskz_loadu_epi64(in, w3 + s))));
        const __m256i d32 = _mm512_maskz_cvtepi64_epi32(in, d);
        const __m256i back = _mm256_maskz_loadu_epi32(in, b.back.data() + s);
        const __mmask8 closer = _mm256_mask_cmplt_epi32_mask(in, d32, back);
        _mm256_mask_storeu_epi32(b.back.data() + s, closer, d32);
        _mm256_mask_storeu_epi32(b.back_i.data() + s, closer, iv);
        unsigned beat = _mm256_mask_cmplt_epi32_mask(in, d32, _mm256_set1_epi32(b.second[ui]));
        if (beat == 0) continue;
        _mm256_store_si256(reinterpret_cast<__m256i*>(lane_d), d32);
        // Lane order is entry order; a lane that no longer beats the second
        // best after an earlier lane's update changes nothing, as in scalar.
        for (; beat != 0; beat &= beat - 1) {
          const int l = __builtin_ctz(beat);
          consider_for_query(b, ui, s + l, lane_d[l]);
        }
      }
  }
}

bool cpu_has_avx512_kernel() {
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
         __builtin_cpu_supports("avx512vpopcntdq");
}
#else
bool cpu_has_avx512_kernel() { return false; }
#endif

#if defined(POPSLAM_HAVE_X86_KERNELS)
// Bits set per byte of v (each <= 8), from a 16-entry table per nibble.
__attribute__((target("avx2"))) inline __m256i popcount_bytes_avx2(__m256i v) {
  const __m256i nibble_bits = _mm256_setr_epi8(0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4,  //
                                               0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4);
  const __m256i low4 = _mm256_set1_epi8(0x0f);
  const __m256i lo = _mm256_shuffle_epi8(nibble_bits, _mm256_and_si256(v, low4));
  const __m256i hi = _mm256_shuffle_epi8(nibble_bits, _mm256_and_si256(_mm256_srli_epi16(v, 4), low4));
  return _mm256_add_epi8(lo, hi);
}

// Four consecutive 64-bit words.
__attribute__((target("avx2"))) inline __m256i load4_avx2(const std::uint64_t* q) {
  return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(q));
}

// The avx512 kernel's steps with AVX2, for CPUs without AVX-512 (AMD before
// Zen 4, older Intel): eight entries' radius test as vectors, then per half
// of four entries the four-word Hamming distance by the nibble-table
// popcount (pshufb) summed per 64-bit lane (psadbw), the back update as
// vectors and the query's, which depends on order, lane by lane in entry
// order for the lanes that beat its second best: the same matches as
// search_scalar. A column's tail reads the next entries (kLanePad past the
// last) and leaves them out by the lane mask.
__attribute__((target("avx2"))) void search_avx2(const std::vector<cv::Point2f>& at, const Words& pw, const Grid& g,
                                                 double r2, Best& b) {
  const auto n = static_cast<std::size_t>(g.desc.n);
  const std::uint64_t* w0 = g.word_major.data();
  const std::uint64_t *w1 = w0 + n, *w2 = w0 + 2 * n, *w3 = w0 + 3 * n;
  const __m256d r2v = _mm256_set1_pd(r2);
  Column cols[kMaxColumns];
  const __m256i lane_bit = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
  alignas(32) int lane_d[8];
  for (int i = 0; i < pw.n; ++i) {
    const cv::Point2f& p = at[static_cast<std::size_t>(i)];
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
    const std::uint64_t* a = pw.row(i);
    const auto ui = static_cast<std::size_t>(i);
    const __m256i iv = _mm256_set1_epi32(i);
    const __m256 px = _mm256_set1_ps(p.x), py = _mm256_set1_ps(p.y);
    const __m256i a0 = _mm256_set1_epi64x(static_cast<long long>(a[0])), a1 = _mm256_set1_epi64x(static_cast<long long>(a[1]));
    const __m256i a2 = _mm256_set1_epi64x(static_cast<long long>(a[2])), a3 = _mm256_set1_epi64x(static_cast<long long>(a[3]));
    const int nc = window(g, p, cols);
    for (int c = 0; c < nc; ++c)
      for (int s = cols[c].begin; s < cols[c].end; s += 8) {
        const int left = std::min(cols[c].end - s, 8);
        const __m256 ex = _mm256_sub_ps(px, _mm256_loadu_ps(g.x.data() + s));
        const __m256 ey = _mm256_sub_ps(py, _mm256_loadu_ps(g.y.data() + s));
        const __m256 e2 = _mm256_add_ps(_mm256_mul_ps(ex, ex), _mm256_mul_ps(ey, ey));
        // Not greater (NaN included) in double, as the scalar `if (e2 > r2) continue`.
        const int in_lo = _mm256_movemask_pd(_mm256_cmp_pd(_mm256_cvtps_pd(_mm256_castps256_ps128(e2)), r2v, _CMP_NGT_UQ));
        const int in_hi = _mm256_movemask_pd(_mm256_cmp_pd(_mm256_cvtps_pd(_mm256_extractf128_ps(e2, 1)), r2v, _CMP_NGT_UQ));
        const unsigned in = static_cast<unsigned>(in_lo | (in_hi << 4)) & ((1u << left) - 1);
        if (in == 0) continue;
        // Four-word Hamming distances of both halves, 64-bit lane sums.
        __m256i sums[2];
        for (int h = 0; h < 2; ++h) {
          const int sh = s + 4 * h;
          // Byte counts of the four words add up to at most 32: no overflow.
          __m256i cnt = popcount_bytes_avx2(_mm256_xor_si256(a0, load4_avx2(w0 + sh)));
          cnt = _mm256_add_epi8(cnt, popcount_bytes_avx2(_mm256_xor_si256(a1, load4_avx2(w1 + sh))));
          cnt = _mm256_add_epi8(cnt, popcount_bytes_avx2(_mm256_xor_si256(a2, load4_avx2(w2 + sh))));
          cnt = _mm256_add_epi8(cnt, popcount_bytes_avx2(_mm256_xor_si256(a3, load4_avx2(w3 + sh))));
          sums[h] = _mm256_sad_epu8(cnt, _mm256_setzero_si256());
        }
        // Eight 32-bit distances in entry order: (lo0 hi0 lo1 hi1 ...) -> (lo0..lo3 hi0..hi3).
        const __m256i d32 = _mm256_permutevar8x32_epi32(_mm256_or_si256(sums[0], _mm256_slli_epi64(sums[1], 32)),
                                                        _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7));
        const __m256i inv = _mm256_cmpgt_epi32(_mm256_and_si256(_mm256_set1_epi32(static_cast<int>(in)), lane_bit),
                                               _mm256_setzero_si256());
        // Blend and plain stores: a tail's lanes past the column rewrite
        // their own values, in bounds (kLanePad).
        auto* bp = reinterpret_cast<__m256i*>(b.back.data() + s);
        auto* bip = reinterpret_cast<__m256i*>(b.back_i.data() + s);
        const __m256i back = _mm256_loadu_si256(bp);
        const __m256i closer = _mm256_and_si256(inv, _mm256_cmpgt_epi32(back, d32));
        _mm256_storeu_si256(bp, _mm256_blendv_epi8(back, d32, closer));
        _mm256_storeu_si256(bip, _mm256_blendv_epi8(_mm256_loadu_si256(bip), iv, closer));
        unsigned beat = static_cast<unsigned>(_mm256_movemask_ps(_mm256_castsi256_ps(
                            _mm256_cmpgt_epi32(_mm256_set1_epi32(b.second[ui]), d32)))) & in;
        if (beat == 0) continue;
        _mm256_store_si256(reinterpret_cast<__m256i*>(lane_d), d32);
        // Lane order is entry order, as in the avx512 kernel.
        for (; beat != 0; beat &= beat - 1) {
          const int l = __builtin_ctz(beat);
          consider_for_query(b, ui, s + l, lane_d[l]);
        }
      }
  }
}

bool cpu_has_avx2_kernel() { return __builtin_cpu_supports("avx2"); }
#else
bool cpu_has_avx2_kernel() { return false; }
#endif

const char* kernel_name(MatchKernel k) {
  switch (k) {
    case MatchKernel::automatic: return "automatic";
    case MatchKernel::scalar: return "scalar";
    case MatchKernel::avx512: return "avx512";
    case MatchKernel::avx2: return "avx2";
  }
  return "?";
}

}  // namespace

bool match_kernel_available(MatchKernel kernel) {
  if (kernel == MatchKernel::avx512) return cpu_has_avx512_kernel();
  if (kernel == MatchKernel::avx2) return cpu_has_avx2_kernel();
  return true;
}

namespace {
MatchKernel automatic_kernel() {
  if (cpu_has_avx512_kernel()) return MatchKernel::avx512;
  if (cpu_has_avx2_kernel()) return MatchKernel::avx2;
  return MatchKernel::scalar;
}
}  // namespace

const char* automatic_match_kernel() { return kernel_name(automatic_kernel()); }

// Lowe-ratio matches prev -> cur (mutually best, or see mutual) among the
// cur keypoints within radius_px (0 = any distance) of each prev feature's
// search centre at[i] (non-finite: not searched).
std::vector<cv::DMatch> match_features_at(const FeatureFrame& prev, const std::vector<cv::Point2f>& at,
                                          const FeatureFrame& cur, double radius_px, int max_hamming, double ratio,
                                          bool mutual, MatchKernel kernel) {
  if (!match_kernel_available(kernel))
    throw Error(std::string("match_features: this CPU cannot run the ") + kernel_name(kernel) + " kernel");
  std::vector<cv::DMatch> out;
  const int np = prev.descriptors.rows, nc = cur.descriptors.rows;
  if (np == 0 || nc < 2 || prev.descriptors.cols != cur.descriptors.cols) return out;
  if (prev.descriptors.type() != CV_8U || cur.descriptors.type() != CV_8U)
    throw Error("match_features: descriptors must be CV_8U rows (binary)");
  if (static_cast<int>(at.size()) != np || static_cast<int>(cur.points.size()) != nc)
    throw Error("match_features: one search centre per prev descriptor and one keypoint per cur descriptor needed");
  const double r2 = radius_px > 0 ? radius_px * radius_px : 1e300;
  // Cells of half the radius, 5x5 of them searched: 6.25 r^2 of area
  // tested instead of 9 r^2 (docs/experiments/speed.md). A tie for the best
  // distance fails the ratio test, so the visiting order does not change the
  // result.
  const int reach = radius_px > 0 ? 2 : 1;
  const double cell = radius_px > 0 ? radius_px / reach : 1e9;
  const Words pw = to_words(prev.descriptors);
  Grid g = make_grid(cur, to_words(cur.descriptors), cell);
  g.reach = reach;
  Best b;
  b.best.assign(static_cast<std::size_t>(np), kNone);
  b.second.assign(static_cast<std::size_t>(np), kNone);
  b.best_s.assign(static_cast<std::size_t>(np), -1);
  b.back.assign(static_cast<std::size_t>(nc + kLanePad), kNone);
  b.back_i.assign(static_cast<std::size_t>(nc + kLanePad), -1);
  const MatchKernel run = kernel == MatchKernel::automatic ? automatic_kernel() : kernel;
  if (pw.words == 4 && run == MatchKernel::avx512) {
#if defined(POPSLAM_HAVE_X86_KERNELS)
    search_avx512(at, pw, g, r2, b);
#endif
  } else if (pw.words == 4 && run == MatchKernel::avx2) {
#if defined(POPSLAM_HAVE_X86_KERNELS)
    search_avx2(at, pw, g, r2, b);
#endif
  } else if (pw.words == 4) {
    search_scalar<4>(at, pw, g, r2, b);
  } else {
    search_scalar<0>(at, pw, g, r2, b);
  }
  // Mutual: a cur keypoint goes to the prev feature nearest it in
  // descriptor among all that searched it; otherwise among those that passed
  // their ratio test (the smaller index on ties, in both).
  std::vector<int> owner(static_cast<std::size_t>(nc), -1);
  for (int i = 0; i < np; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const int s = b.best_s[ui];
    if (s < 0 || b.best[ui] > max_hamming) continue;
    if (b.second[ui] < kNone && b.best[ui] > ratio * b.second[ui]) continue;
    const auto us = static_cast<std::size_t>(s);
    if (mutual) {
      if (b.back_i[us] == i) owner[us] = i;
    } else if (owner[us] < 0 || b.best[ui] < b.best[static_cast<std::size_t>(owner[us])]) {
      owner[us] = i;
    }
  }
  for (int i = 0; i < np; ++i) {
    const int s = b.best_s[static_cast<std::size_t>(i)];
    if (s >= 0 && owner[static_cast<std::size_t>(s)] == i)
      out.emplace_back(i, g.id[static_cast<std::size_t>(s)], static_cast<float>(b.best[static_cast<std::size_t>(i)]));
  }
  return out;
}

// Keyframes move a bounded amount: the radius also turns the O(N^2)
// descriptor comparison into a local one.
std::vector<cv::DMatch> match_features(const FeatureFrame& prev, const FeatureFrame& cur,
                                       const FeatureOdometryOptions& opt, MatchKernel kernel) {
  std::vector<cv::Point2f> at(static_cast<std::size_t>(prev.descriptors.rows),
                              cv::Point2f(std::numeric_limits<float>::quiet_NaN(), 0.f));
  for (std::size_t i = 0; i < at.size() && i < prev.points.size(); ++i) at[i] = prev.points[i];
  return match_features_at(prev, at, cur, opt.search_radius_px, opt.max_hamming, opt.ratio, true, kernel);
}

}  // namespace popslam
