#include "popslam/core/option_checks.h"
#include "popslam/segment/classical_segmenter.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

namespace popslam {

void ClassicalSegmenterOptions::check() const {
  // The segmenter works on a downscaled copy (160 px by default); wider than 4096 px is wider
  // than the inputs, and upscaling adds nothing.
  if (work_width < 16 || work_width > 4096) throw Error("segment.classical.work_width must be in [16, 4096]");
  require_each("segment.classical",
               {{"seed_bottom_fraction", seed_bottom_fraction},
                {"seed_center_fraction", seed_center_fraction},
                {"other_top_fraction", other_top_fraction}},
               [](double f) { return f > 0 && f <= 1; }, "in (0, 1]");
  if (!(floor_uniform > 0 && floor_uniform < 1) || !(other_uniform > 0 && other_uniform <= 1))
    throw Error("segment.classical: floor_uniform must be in (0, 1), other_uniform in (0, 1]");
  if (!(chroma_range >= 4 && chroma_range <= 128)) throw Error("segment.classical.chroma_range must be in [4, 128]");
  if (seed_mode_blur < 0 || seed_mode_blur > 8) throw Error("segment.classical.seed_mode_blur must be in [0, 8]");
  if (climb_max_rows < 0 || climb_max_rows > 1000) throw Error("segment.classical.climb_max_rows must be in [0, 1000]");
  if (climb_min_columns < 1) throw Error("segment.classical.climb_min_columns must be >= 1");
  if (!(climb_smooth >= 0 && climb_smooth <= climb_edge && climb_edge <= 1)) throw Error("segment.classical: need 0 <= climb_smooth <= climb_edge <= 1");
  if (!(climb_chroma_tolerance >= 0)) throw Error("segment.classical.climb_chroma_tolerance must be >= 0");
  if (!(extra_min_area >= 0 && extra_min_area <= 1) || !(extra_max_texture >= 0))
    throw Error("segment.classical: extra_min_area must be in [0, 1], extra_max_texture >= 0");
  if (!(seed_flood_fraction >= 0 && seed_flood_fraction <= 1)) throw Error("segment.classical.seed_flood_fraction must be in [0, 1]");
  if (!(seed_second_mode_fraction >= 0 && seed_second_mode_fraction <= 1))
    throw Error("segment.classical.seed_second_mode_fraction must be in [0, 1]");
  if (seed_lightness_bins < 1 || seed_lightness_bins > 64) throw Error("segment.classical.seed_lightness_bins must be in [1, 64]");
  if (hist_bins < 2 || hist_bins > 64) throw Error("segment.classical.hist_bins must be in [2, 64]");
  if (!(llr_clip > 0)) throw Error("segment.classical: llr_clip must be > 0");
  require_each("segment.classical",
               {{"w_edge", w_edge},
                {"w_inside_edge", w_inside_edge},
                {"w_smooth", w_smooth},
                {"jump_cost", jump_cost},
                {"refine_smooth", refine_smooth},
                {"horizon_margin_px", horizon_margin_px}},
               [](double w) { return w >= 0; }, ">= 0");
  if (iterations < 1 || iterations > 20) throw Error("segment.classical.iterations must be in [1, 20]");
  if (refine_band_px < 0 || refine_band_px > 64) throw Error("segment.classical.refine_band_px must be in [0, 64]");
}

std::optional<std::vector<double>> floor_horizon_rows(const Camera& cam_in, const SE3& T_world_cam, int width,
                                                      int height) {
  Camera cam = cam_in;
  if (cam.width() != width || cam.height() != height) {
    if (cam.width() <= 0 || std::abs(cam.width() * height - cam.height() * width) > cam.width()) return std::nullopt;
    cam = cam.scaled(static_cast<double>(width) / cam.width());
  }
  const Eigen::Vector3d up = T_world_cam.rotation().transpose() * Eigen::Vector3d::UnitZ();
  if (!up.allFinite()) return std::nullopt;
  // Row v is below the horizon iff up . (x, (v - cy) / fy, 1) < 0. Solving
  // for v needs up_y / fy < 0 (camera upright); otherwise give up.
  const double ky = up.y() / cam.fy();
  if (!(ky < -1e-6)) return std::nullopt;
  std::vector<double> rows(width);
  for (int u = 0; u < width; ++u) {
    const double x = (u - cam.cx()) / cam.fx();
    // up.x x + up.y (v - cy) / fy + up.z = 0
    rows[u] = cam.cy() - (up.x() * x + up.z()) / ky;
  }
  return rows;
}

namespace {

constexpr double kInf = 1e30;

// Histogram counts blurred over the 3x3x3 neighbouring bins.
std::vector<double> blur_counts(const std::vector<double>& counts, int nb) {
  std::vector<double> blur(counts.size(), 0.0);
  const auto at = [nb](int l, int a, int b) { return (l * nb + a) * nb + b; };
  for (int l = 0; l < nb; ++l)
    for (int a = 0; a < nb; ++a)
      for (int b = 0; b < nb; ++b) {
        const double c = counts[at(l, a, b)];
        if (c == 0) continue;
        for (int dl = -1; dl <= 1; ++dl)
          for (int da = -1; da <= 1; ++da)
            for (int db = -1; db <= 1; ++db) {
              const int L = l + dl, A = a + da, B = b + db;
              if (L < 0 || A < 0 || B < 0 || L >= nb || A >= nb || B >= nb) continue;
              // Centre weight 8, faces 4, edges 2, corners 1.
              const int k = std::abs(dl) + std::abs(da) + std::abs(db);
              blur[at(L, A, B)] += c * (8 >> k);
            }
      }
  return blur;
}

// Colour histogram -> log density. The counts are blurred over the 3x3x3
// neighbouring bins (small lighting changes stay likely), then mixed with a
// uniform density of weight eps: eps is small for the floor (a colour never
// seen on the floor is unlikely floor) and large for "other" (anything not
// floor-like is other), so unseen colours get a negative LLR.
std::vector<double> log_density(const std::vector<double>& counts, int nb, double eps) {
  const std::vector<double> blur = blur_counts(counts, nb);
  double total = 0;
  for (double c : blur) total += c;
  const double uni = 1.0 / counts.size();
  std::vector<double> out(counts.size());
  for (size_t i = 0; i < counts.size(); ++i)
    out[i] = std::log((total > 0 ? (1 - eps) * blur[i] / total : 0.0) + (total > 0 ? eps : 1.0) * uni);
  return out;
}

// Exact minimiser of sum_u C_u(b_u) + sum_u min(a |b_u - b_{u+1}|, tau) over
// b_u in [0, n] (cost[u * (n + 1) + b], kInf = forbidden).
std::vector<int> dp_columns(const std::vector<double>& cost, int W, int n, double a, double tau) {
  const int K = n + 1;
  std::vector<double> D(cost.begin(), cost.begin() + K), M(K), Dn(K);
  std::vector<int> back(static_cast<size_t>(W) * K, 0), arg(K);
  for (int u = 1; u < W; ++u) {
    // M(b) = min_b' D(b') + a |b - b'| by two passes (L1 distance transform).
    int best = 0;
    for (int b = 0; b < K; ++b) {
      M[b] = D[b];
      arg[b] = b;
      if (b > 0 && M[b - 1] + a < M[b]) M[b] = M[b - 1] + a, arg[b] = arg[b - 1];
      if (D[b] < D[best]) best = b;
    }
    for (int b = K - 2; b >= 0; --b)
      if (M[b + 1] + a < M[b]) M[b] = M[b + 1] + a, arg[b] = arg[b + 1];
    const double jump = D[best] + tau;
    int* bk = &back[static_cast<size_t>(u) * K];
    for (int b = 0; b < K; ++b) {
      const double c = cost[static_cast<size_t>(u) * K + b];
      if (M[b] <= jump) {
        Dn[b] = c + M[b];
        bk[b] = arg[b];
      } else {
        Dn[b] = c + jump;
        bk[b] = best;
      }
    }
    std::swap(D, Dn);
  }
  std::vector<int> b(W);
  b[W - 1] = static_cast<int>(std::min_element(D.begin(), D.end()) - D.begin());
  for (int u = W - 1; u > 0; --u) b[u - 1] = back[static_cast<size_t>(u) * K + b[u]];
  return b;
}

}  // namespace

ClassicalSegmentation segment_floor_classical(const cv::Mat& input, const ClassicalSegmenterOptions& opt,
                                              const std::optional<Camera>& camera,
                                              const std::optional<SE3>& T_world_cam, const cv::Mat& oracle_labels,
                                              const FloorPrior* prior) {
  opt.check();
  if (!oracle_labels.empty() && (oracle_labels.type() != CV_8UC1 || oracle_labels.size() != input.size()))
    throw Error("segment_floor_classical: oracle labels must be CV_8U of the image's size");
  if (prior && (prior->probability.type() != CV_32FC1 || prior->probability.size() != input.size()))
    throw Error("segment_floor_classical: the floor prior must be CV_32F of the image's size");
  if (prior && (!(prior->weight >= 0) || !std::isfinite(prior->weight) || !(prior->seed_probability > 0.5) ||
                !(prior->seed_probability < 1)))
    throw Error("segment_floor_classical: prior weight must be >= 0 and seed probability in (0.5, 1)");
  ClassicalSegmentation res;
  if (input.empty() || input.depth() != CV_8U || (input.channels() != 3 && input.channels() != 1)) return res;
  cv::Mat bgr;
  if (input.channels() == 1)
    cv::cvtColor(input, bgr, cv::COLOR_GRAY2BGR);
  else
    bgr = input;
  const int W = bgr.cols, H = bgr.rows;
  res.boundary.assign(W, H);
  res.mask = cv::Mat(H, W, CV_8UC1, cv::Scalar(0));
  if (W < 4 || H < 4) return res;

  // Horizon bound at full resolution (first allowed floor row per column).
  std::vector<double> vmin_full(W, 0.0);
  if (opt.use_horizon && camera && T_world_cam) {
    if (auto hr = floor_horizon_rows(*camera, *T_world_cam, W, H)) {
      res.used_horizon = true;
      for (int u = 0; u < W; ++u) vmin_full[u] = std::clamp((*hr)[u] + opt.horizon_margin_px, 0.0, double(H));
    }
  }

  // Without a horizon, the "other" seed is the top rows (other_top_fraction):
  // the floor must not claim them either (a floor-coloured wall or door
  // running up a whole column otherwise joins the floor run).
  if (!res.used_horizon && opt.cap_top_without_horizon)
    std::fill(vmin_full.begin(), vmin_full.end(), opt.other_top_fraction * H);

  // ---- work resolution
  const int Ws = std::min(opt.work_width, W);
  const int Hs = std::max(4, static_cast<int>(std::lround(double(H) * Ws / W)));
  const double sx = double(W) / Ws, sy = double(H) / Hs;
  cv::Mat small, lab;
  cv::resize(bgr, small, {Ws, Hs}, 0, 0, cv::INTER_AREA);
  cv::cvtColor(small, lab, cv::COLOR_BGR2Lab);
  std::vector<int> vmin(Ws, 0);  // first allowed floor row (work res)
  for (int u = 0; u < Ws; ++u) {
    double m = 0;
    // The most restrictive full-res column inside this work column.
    for (int x = int(u * sx); x < std::min(W, int((u + 1) * sx)); ++x) m = std::max(m, vmin_full[x]);
    vmin[u] = std::clamp(static_cast<int>(std::ceil(m / sy)), 0, Hs);
  }

  const int nb = opt.hist_bins;
  // Indoor chroma lies close to grey (8-bit Lab a, b near 128): the a, b bins
  // span only 128 +- chroma_range so that e.g. a brown desk and a grey carpet
  // of the same lightness fall into different bins.
  const double chroma_scale = nb / (2.0 * opt.chroma_range);
  const auto chroma_bin = [&](int x) {
    return std::clamp(static_cast<int>(std::floor((x - 128) * chroma_scale + nb / 2.0)), 0, nb - 1);
  };
  std::vector<int> bin(static_cast<size_t>(Ws) * Hs);
  for (int v = 0; v < Hs; ++v) {
    const cv::Vec3b* p = lab.ptr<cv::Vec3b>(v);
    for (int u = 0; u < Ws; ++u)
      bin[v * Ws + u] = (p[u][0] * nb / 256) * nb * nb + chroma_bin(p[u][1]) * nb + chroma_bin(p[u][2]);
  }

  // Edge strength between rows b-1 and b: summed |Sobel_y| of L, a, b,
  // normalised by its 95th percentile so w_edge is image-independent.
  cv::Mat labf, gy;
  lab.convertTo(labf, CV_32FC3);
  cv::Mat gx;
  cv::Sobel(labf, gy, CV_32F, 0, 1, 3);
  cv::Sobel(labf, gx, CV_32F, 1, 0, 3);
  std::vector<float> g(static_cast<size_t>(Ws) * (Hs + 1), 0.f);
  for (int v = 1; v < Hs; ++v) {
    const cv::Vec3f* a = gy.ptr<cv::Vec3f>(v - 1);
    const cv::Vec3f* b = gy.ptr<cv::Vec3f>(v);
    for (int u = 0; u < Ws; ++u) {
      // Sobel at rows v-1 and v both see the step between them.
      float s = 0;
      for (int c = 0; c < 3; ++c) s += 0.5f * (std::abs(a[u][c]) + std::abs(b[u][c]));
      g[v * Ws + u] = s;
    }
  }
  // Texture inside the floor run: gradient magnitude in any direction
  // (objects standing on the floor have vertical edges, the floor has few).
  std::vector<float> gin(static_cast<size_t>(Ws) * (Hs + 1), 0.f);
  for (int v = 0; v < Hs; ++v) {
    const cv::Vec3f* a = gx.ptr<cv::Vec3f>(v);
    const cv::Vec3f* b = gy.ptr<cv::Vec3f>(v);
    for (int u = 0; u < Ws; ++u) {
      float sx = 0, sy = 0;
      for (int c = 0; c < 3; ++c) sx += std::abs(a[u][c]), sy += std::abs(b[u][c]);
      gin[v * Ws + u] = std::max(sx, sy);
    }
  }
  {
    std::vector<float> tmp(gin.begin(), gin.begin() + static_cast<long>(Hs) * Ws);
    const size_t k = tmp.size() * 99 / 100;
    std::nth_element(tmp.begin(), tmp.begin() + static_cast<long>(k), tmp.end());
    const float ref = std::max(tmp[k], 24.0f);
    for (float& x : gin) x = std::min(x / ref, 1.0f);
  }
  {
    std::vector<float> tmp(g.begin() + Ws, g.begin() + static_cast<long>(Hs) * Ws);
    const size_t k = tmp.size() * 99 / 100;
    std::nth_element(tmp.begin(), tmp.begin() + static_cast<long>(k), tmp.end());
    const float ref = std::max(tmp[k], 24.0f);  // flat images: no edge counts
    for (float& x : g) x = std::min(x / ref, 1.0f);
  }

  // Seeds.
  std::vector<char> is_floor(static_cast<size_t>(Ws) * Hs, 0), is_other(static_cast<size_t>(Ws) * Hs, 0);
  {
    const int v0 = static_cast<int>(Hs * (1.0 - opt.seed_bottom_fraction));
    const int u0 = static_cast<int>(Ws * (0.5 - 0.5 * opt.seed_center_fraction));
    const int u1 = static_cast<int>(Ws * (0.5 + 0.5 * opt.seed_center_fraction));
    // The floor seed is the dominant colour of the bottom-centre band: the
    // band may also hold furniture, the floor is its largest mode. Only
    // non-edge pixels vote; the seed keeps pixels within one bin of the mode.
    std::vector<double> band(nb * nb * nb, 0.0);
    for (int v = v0; v < Hs; ++v)
      for (int u = u0; u < u1; ++u)
        if (v >= vmin[u] && g[v * Ws + u] < 0.5f) band[bin[v * Ws + u]] += 1;
    std::vector<double> dens = band;
    for (int k = 0; k < opt.seed_mode_blur; ++k) dens = blur_counts(dens, nb);
    const int mode = static_cast<int>(std::max_element(dens.begin(), dens.end()) - dens.begin());
    const int ml = mode / (nb * nb), ma = (mode / nb) % nb, mb = mode % nb;
    // Seed colours: the bins near the mode, plus (seed_flood_fraction > 0)
    // every bin reachable from the mode through bins whose blurred density
    // stays above that fraction of the mode's: a shaded or mottled floor is
    // one connected blob in colour space, a distinct object another.
    std::vector<char> seed_bin(dens.size(), 0);
    for (int l = 0; l < nb; ++l)
      for (int a = 0; a < nb; ++a)
        for (int bb = 0; bb < nb; ++bb)
          seed_bin[(l * nb + a) * nb + bb] =
              std::abs(l - ml) <= opt.seed_lightness_bins && std::abs(a - ma) <= 1 && std::abs(bb - mb) <= 1;
    if (opt.seed_flood_fraction > 0) {
      const double thr = opt.seed_flood_fraction * dens[mode];
      std::vector<int> stack{mode};
      std::vector<char> seen(dens.size(), 0);
      seen[mode] = 1;
      while (!stack.empty()) {
        const int x = stack.back();
        stack.pop_back();
        seed_bin[x] = 1;
        const int l = x / (nb * nb), a = (x / nb) % nb, bb = x % nb;
        for (int dl = -1; dl <= 1; ++dl)
          for (int da = -1; da <= 1; ++da)
            for (int db = -1; db <= 1; ++db) {
              const int L = l + dl, A = a + da, B = bb + db;
              if (L < 0 || A < 0 || B < 0 || L >= nb || A >= nb || B >= nb) continue;
              const int y = (L * nb + A) * nb + B;
              if (!seen[y] && dens[y] >= thr) seen[y] = 1, stack.push_back(y);
            }
      }
    }
    // Two-coloured floors (tiles): the strongest peak outside the seed bins
    // joins when its density reaches seed_second_mode_fraction of the mode's.
    if (opt.seed_second_mode_fraction > 0) {
      int m2 = -1;
      for (size_t x = 0; x < dens.size(); ++x) {
        if (seed_bin[x]) continue;
        const int l = x / (nb * nb), a = (x / nb) % nb, bb = x % nb;
        // Only bins clear of the seed (not its blurred shoulder).
        bool near = false;
        for (int dl = -1; dl <= 1 && !near; ++dl)
          for (int da = -1; da <= 1 && !near; ++da)
            for (int db = -1; db <= 1 && !near; ++db) {
              const int L = l + dl, A = a + da, B = bb + db;
              if (L < 0 || A < 0 || B < 0 || L >= nb || A >= nb || B >= nb) continue;
              near = seed_bin[(L * nb + A) * nb + B];
            }
        if (!near && (m2 < 0 || dens[x] > dens[m2])) m2 = static_cast<int>(x);
      }
      if (m2 >= 0 && dens[m2] >= opt.seed_second_mode_fraction * dens[mode]) {
        const int l2 = m2 / (nb * nb), a2 = (m2 / nb) % nb, b2 = m2 % nb;
        for (int l = 0; l < nb; ++l)
          for (int a = 0; a < nb; ++a)
            for (int bb = 0; bb < nb; ++bb)
              if (std::abs(l - l2) <= opt.seed_lightness_bins && std::abs(a - a2) <= 1 && std::abs(bb - b2) <= 1)
                seed_bin[(l * nb + a) * nb + bb] = 1;
      }
    }
    for (int v = v0; v < Hs; ++v)
      for (int u = u0; u < u1; ++u) is_floor[v * Ws + u] = v >= vmin[u] && seed_bin[bin[v * Ws + u]];
    // With a horizon, "other" is what lies above it (possibly nothing: then
    // the other density is uniform); without, the top rows.
    if (res.used_horizon) {
      for (int u = 0; u < Ws; ++u)
        for (int v = 0; v < std::min(vmin[u], Hs); ++v) is_other[v * Ws + u] = 1;
    } else {
      const int vt = static_cast<int>(Hs * opt.other_top_fraction);
      for (int v = 0; v < vt; ++v)
        for (int u = 0; u < Ws; ++u) is_other[v * Ws + u] = 1;
    }
  }

  // Prior: log-odds at work resolution; its confident pixels replace the
  // seeds when they hold any floor (else the image's own seeds stay).
  std::vector<double> prior_llr;  // empty without a prior
  if (prior) {
    prior_llr.resize(static_cast<size_t>(Ws) * Hs);
    cv::Mat p;
    cv::resize(prior->probability, p, {Ws, Hs}, 0, 0, cv::INTER_AREA);
    const double s = prior->seed_probability;
    std::vector<char> pf(prior_llr.size(), 0), po(prior_llr.size(), 0);
    bool any_floor = false;
    for (int v = 0; v < Hs; ++v)
      for (int u = 0; u < Ws; ++u) {
        const double q = std::clamp(static_cast<double>(p.at<float>(v, u)), 1e-6, 1 - 1e-6);
        const size_t i = static_cast<size_t>(v) * Ws + u;
        prior_llr[i] = prior->weight * std::clamp(std::log(q / (1 - q)), -opt.llr_clip, opt.llr_clip);
        pf[i] = q > s && v >= vmin[u];
        po[i] = q < 1 - s;
        any_floor = any_floor || pf[i];
      }
    if (prior->seed && any_floor) {
      std::copy(pf.begin(), pf.end(), is_floor.begin());
      std::copy(po.begin(), po.end(), is_other.begin());
    }
  }

  // Oracle colour models: the labels at work resolution, mixed pixels
  // (between the two after INTER_AREA) in neither model.
  int iterations = opt.iterations;
  if (!oracle_labels.empty()) {
    cv::Mat f = oracle_labels == 255, o = oracle_labels == 0, fs, os;
    cv::resize(f, fs, {Ws, Hs}, 0, 0, cv::INTER_AREA);
    cv::resize(o, os, {Ws, Hs}, 0, 0, cv::INTER_AREA);
    for (int v = 0; v < Hs; ++v)
      for (int u = 0; u < Ws; ++u) {
        is_floor[v * Ws + u] = fs.at<uchar>(v, u) > 200;
        is_other[v * Ws + u] = os.at<uchar>(v, u) > 200;
      }
    iterations = 1;
  }

  const int K = Hs + 1;
  std::vector<double> cost(static_cast<size_t>(Ws) * K), llr(static_cast<size_t>(Ws) * Hs);
  std::vector<int> b;
  for (int it = 0; it < iterations; ++it) {
    std::vector<double> cf(nb * nb * nb, 0.0), co(nb * nb * nb, 0.0);
    for (size_t i = 0; i < bin.size(); ++i) {
      if (is_floor[i]) cf[bin[i]] += 1;
      if (is_other[i]) co[bin[i]] += 1;
    }
    const auto lf = log_density(cf, nb, opt.floor_uniform), lo = log_density(co, nb, opt.other_uniform);
    for (size_t i = 0; i < bin.size(); ++i)
      llr[i] = std::clamp(lf[bin[i]] - lo[bin[i]], -opt.llr_clip, opt.llr_clip);
    for (size_t i = 0; i < prior_llr.size(); ++i) llr[i] += prior_llr[i];
    for (int u = 0; u < Ws; ++u) {
      double* c = &cost[static_cast<size_t>(u) * K];
      c[Hs] = 0;  // no floor in this column
      // Floors are low-texture: every edge inside the floor run costs.
      for (int v = Hs - 1; v >= 0; --v) c[v] = c[v + 1] - llr[v * Ws + u] + opt.w_inside_edge * gin[v * Ws + u];
      for (int v = 0; v < Hs; ++v) c[v] -= opt.w_edge * g[v * Ws + u];
      for (int v = 0; v < std::min(vmin[u], Hs); ++v) c[v] = kInf;
    }
    b = dp_columns(cost, Ws, Hs, opt.w_smooth, opt.jump_cost);
    res.llr.create(Hs, Ws, CV_32F);
    for (int v = 0; v < Hs; ++v)
      for (int u = 0; u < Ws; ++u) res.llr.at<float>(v, u) = static_cast<float>(llr[v * Ws + u]);
    // Re-estimate the colour models, leaving a margin around the boundary.
    std::fill(is_floor.begin(), is_floor.end(), 0);
    std::fill(is_other.begin(), is_other.end(), 0);
    for (int u = 0; u < Ws; ++u)
      for (int v = 0; v < Hs; ++v) {
        // Floor-run pixels that the colour model already calls floor: keeps
        // furniture swallowed by the run from entering the floor model.
        if (v >= b[u] + 2 && llr[v * Ws + u] > 0) is_floor[v * Ws + u] = 1;
        if (v < b[u] - 2) is_other[v * Ws + u] = 1;
      }
  }

  // ---- contact strips: the floor next to an object's base is often shaded
  // (contact shadow) or lit differently, so its colour leaves the floor
  // model and the run stops short of the object, whose bottom edge, the
  // ground-wall edge the pop-up needs, is then never a boundary. Where the
  // run ends at a weak step, climb through smooth pixels of floor chroma;
  // when the climb meets a strong edge within climb_max_rows, the run
  // extends to it. Runs of fewer than climb_min_columns columns are undone.
  if (opt.climb_max_rows > 0) {
    // Mean chroma of the confident floor pixels (run interior, floor LLR).
    double sa = 0, sb = 0, n = 0;
    for (int u = 0; u < Ws; ++u)
      for (int v = b[u] + 2; v < Hs; ++v)
        if (llr[v * Ws + u] > 0) {
          const cv::Vec3b& p = lab.at<cv::Vec3b>(v, u);
          sa += p[1], sb += p[2], n += 1;
        }
    if (n > 0) {
      sa /= n, sb /= n;
      const auto floor_chroma = [&](int v, int u) {
        const cv::Vec3b& p = lab.at<cv::Vec3b>(v, u);
        return std::hypot(p[1] - sa, p[2] - sb) <= opt.climb_chroma_tolerance;
      };
      std::vector<int> climbed(Ws, -1);  // new first floor row per column, -1 = none
      for (int u = 0; u < Ws; ++u) {
        if (b[u] >= Hs || b[u] <= 0 || g[b[u] * Ws + u] >= opt.climb_edge) continue;
        for (int v = b[u] - 1, k = 1; v >= std::max(vmin[u], 1) && k <= opt.climb_max_rows; --v, ++k) {
          if (g[v * Ws + u] > opt.climb_smooth) {
            // A step begins; its peak (the Sobel response spans ~2 rows) is
            // the boundary if strong: row p is then the first floor row.
            int p = v;
            for (int w = v - 1; w >= std::max(vmin[u], 1) && w >= v - 2; --w)
              if (g[w * Ws + u] > g[p * Ws + u]) p = w;
            if (g[p * Ws + u] >= opt.climb_edge) climbed[u] = p;
            break;
          }
          if (!floor_chroma(v, u)) break;
        }
      }
      for (int u = 0; u < Ws;) {
        if (climbed[u] < 0) {
          ++u;
          continue;
        }
        int e = u;
        while (e < Ws && climbed[e] >= 0) ++e;
        if (e - u >= opt.climb_min_columns)
          for (int x = u; x < e; ++x) b[x] = climbed[x];
        u = e;
      }
    }
  }

  // ---- full resolution: interpolate, then snap to edges within the band.
  std::vector<double> B(W);
  for (int x = 0; x < W; ++x) {
    const double us = std::clamp((x + 0.5) / sx - 0.5, 0.0, Ws - 1.0);
    const int u0 = static_cast<int>(us), u1 = std::min(u0 + 1, Ws - 1);
    const double t = us - u0;
    const bool n0 = b[u0] >= Hs, n1 = b[u1] >= Hs;
    if (n0 && n1) B[x] = H;
    else if (n0 || n1) B[x] = (t < 0.5 ? n0 : n1) ? H : (n0 ? b[u1] : b[u0]) * sy;
    else B[x] = ((1 - t) * b[u0] + t * b[u1]) * sy;
  }
  const int R = opt.refine_band_px;
  std::vector<int> Bi(W);
  if (R > 0) {
    const int KR = 2 * R + 1;
    std::vector<double> cst(static_cast<size_t>(W) * KR, 0.0);
    for (int x = 0; x < W; ++x) {
      if (B[x] >= H) continue;
      for (int o = -R; o <= R; ++o) {
        const int r = static_cast<int>(std::lround(B[x])) + o;
        double& c = cst[static_cast<size_t>(x) * KR + o + R];
        if (r < 2 || r > H - 2 || r < vmin_full[x]) {
          c = (r < vmin_full[x]) ? kInf : 0.0;
          continue;
        }
        double s = 0;
        for (int ch = 0; ch < 3; ++ch) {
          const auto px = [&](int row) { return double(bgr.at<cv::Vec3b>(row, x)[ch]); };
          s += std::abs(px(r) + px(r + 1) - px(r - 1) - px(r - 2));
        }
        c = -s / 6.0;  // mean |step| per channel, 0..255
      }
    }
    // Offsets from the coarse curve, kept smooth along the curve.
    std::vector<int> o = dp_columns(cst, W, KR - 1, opt.refine_smooth, kInf);
    for (int x = 0; x < W; ++x)
      Bi[x] = B[x] >= H ? H : std::clamp(static_cast<int>(std::lround(B[x])) + o[x] - R, 0, H);
  } else {
    for (int x = 0; x < W; ++x) Bi[x] = B[x] >= H ? H : static_cast<int>(std::lround(B[x]));
  }
  for (int x = 0; x < W; ++x) {
    Bi[x] = std::max(Bi[x], static_cast<int>(std::ceil(vmin_full[x])));
    Bi[x] = std::min(Bi[x], H);
    res.boundary[x] = Bi[x];
    for (int v = Bi[x]; v < H; ++v) res.mask.at<uchar>(v, x) = 255;
  }

  // Floor seen again above an occluder (behind a cabinet): the one-run model
  // cannot hold it. Blobs above the curve and below the horizon whose colour
  // is clearly floor-like (smoothed LLR of the final model) and that are
  // low-texture join the mask when large enough to be more than noise. Only
  // with a horizon: without one, floor-coloured walls would join too.
  if (opt.extra_min_area > 0 && res.used_horizon) {
    cv::Mat L(Hs, Ws, CV_32F), T(Hs, Ws, CV_32F);
    for (int v = 0; v < Hs; ++v)
      for (int u = 0; u < Ws; ++u) {
        L.at<float>(v, u) = static_cast<float>(llr[v * Ws + u]);
        T.at<float>(v, u) = gin[v * Ws + u];
      }
    cv::blur(L, L, {5, 5});
    cv::blur(T, T, {5, 5});
    cv::Mat cand(Hs, Ws, CV_8U, cv::Scalar(0));
    for (int u = 0; u < Ws; ++u)
      for (int v = vmin[u]; v < b[u] - 1; ++v)
        if (L.at<float>(v, u) > opt.extra_min_llr && T.at<float>(v, u) < opt.extra_max_texture) cand.at<uchar>(v, u) = 255;
    cv::Mat lab_cc, stats, cents;
    const int n = cv::connectedComponentsWithStats(cand, lab_cc, stats, cents, 4, CV_32S);
    const double min_px = opt.extra_min_area * Ws * Hs;
    std::vector<uchar> big(n, 0);
    bool any = false;
    for (int k = 1; k < n; ++k) any |= (big[k] = stats.at<int>(k, cv::CC_STAT_AREA) >= min_px) != 0;
    if (any) {
      cv::Mat keep(Hs, Ws, CV_8U);
      for (int v = 0; v < Hs; ++v) {
        const int* l = lab_cc.ptr<int>(v);
        uchar* o = keep.ptr<uchar>(v);
        for (int u = 0; u < Ws; ++u) o[u] = big[l[u]] ? 255 : 0;
      }
      cv::Mat up;
      cv::resize(keep, up, {W, H}, 0, 0, cv::INTER_LINEAR);
      for (int v = 0; v < H; ++v) {
        const uchar* q = up.ptr<uchar>(v);
        uchar* m = res.mask.ptr<uchar>(v);
        for (int x = 0; x < W; ++x)
          if (q[x] > 127 && v >= vmin_full[x]) m[x] = 255;
      }
    }
  }
  return res;
}

}  // namespace popslam
