#include "popslam/synth/renderer.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "popslam/core/error.h"

namespace popslam::synth {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kNear = 0.01;       // near clipping distance [m]
constexpr double kEdgeEps = 1e-3;    // span widening [px]: shared edges never crack
constexpr int kTile = 256;           // noise tile size [texels], periodic
constexpr double kLightRes = 0.10;   // light-map texel [m]: irradiance is smooth
constexpr int kGammaLut = 16384;
constexpr int kNoiseTable = 1 << 20;

// Uniform [0, 1) from a 64-bit generator, independent of the standard
// library's distributions so the bytes are the same everywhere.
double uni(std::mt19937_64& g) { return static_cast<double>(g() >> 11) * (1.0 / 9007199254740992.0); }

struct View {
  int w = 0, h = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  std::vector<double> xn, yn;  // ray components per column / row
  std::vector<float> xnf, ynf;
  void init(const Camera& c) {
    w = c.width();
    h = c.height();
    fx = c.fx();
    fy = c.fy();
    cx = c.cx();
    cy = c.cy();
    xn.resize(w);
    yn.resize(h);
    xnf.resize(w);
    ynf.resize(h);
    for (int u = 0; u < w; ++u) xnf[u] = static_cast<float>(xn[u] = (u - cx) / fx);
    for (int v = 0; v < h; ++v) ynf[v] = static_cast<float>(yn[v] = (v - cy) / fy);
  }
};

struct Poster {
  float s0, s1, t0, t1;
  cv::Mat3f img;  // linear RGB
};

// Per-face data that does not change with the view.
struct FaceStatic {
  Vector3d origin;
  double smin = 0, tmin = 0;
  int lw = 0, lh = 0;                 // light-map size
  std::vector<float> light[2];        // irradiance, front (normal side) and back
  std::vector<Poster> posters;
  float noise_off_s = 0, noise_off_t = 0;
};

// Per-face data for one view.
struct FaceView {
  bool visible = false;
  double nc[3], dc;  // plane in camera: nc . X + dc = 0
  float s0, sa, sb, sc, t0, ta, tb, tc;  // s = s0 + z (sa xn + sb yn + sc)
  int side;           // 0 = camera on the normal side
  float albedo[3];
  float noise_amp, noise_inv_scale;
  float grid_inv_u, grid_inv_v;    // 1 / pitch, 0 = no lines
  float grid_line_u, grid_line_v;  // line width [cells]
  float grid_dark, grid_jitter, grid_stagger;
};

}  // namespace

void RenderOptions::check() const {
  if (width < 8 || height < 8 || width > 16384 || height > 16384) throw Error("render width/height must be in [8, 16384]");
  if (samples < 1 || samples > 8) throw Error("render samples must be in [1, 8]");
  if (fx < 0 || fy < 0 || !std::isfinite(fx) || !std::isfinite(fy)) throw Error("render fx/fy must be >= 0 (0 = default)");
  if (noise_sigma < 0 || vignetting < 0 || vignetting >= 1 || exposure_variation < 0 || exposure_variation >= 1 ||
      motion_blur < 0 || motion_blur > 1 || !(gain > 0))
    throw Error("render noise_sigma >= 0, vignetting and exposure_variation in [0, 1), motion_blur in [0, 1], gain > 0");
  camera().check("render options");  // the same bounds on fx fy cx cy as a calibration file
}

Camera RenderOptions::camera() const {
  const double f = fx > 0 ? fx : 525.0 * width / 640.0;
  return Camera(f, fy > 0 ? fy : f, cx >= 0 ? cx : (width - 1) / 2.0, cy >= 0 ? cy : (height - 1) / 2.0, width, height);
}

RenderOptions RenderOptions::clean() const {
  RenderOptions o = *this;
  o.noise_sigma = 0;
  o.vignetting = 0;
  o.exposure_variation = 0;
  o.motion_blur = 0;
  return o;
}

struct Renderer::Impl {
  CompiledScene scene;
  RenderOptions opt;
  Camera cam;
  View base, ss;
  std::vector<float> tile;
  std::vector<FaceStatic> fs;
  std::vector<float> vignette;
  std::vector<std::uint8_t> gamma_lut;
  std::vector<float> noise_table;
  double expo_phase[2] = {0, 0};
  // Per-frame scratch, reused so that frames do not page-fault fresh memory
  // (a Renderer is therefore not to be shared between threads).
  struct Scratch {
    std::vector<FaceView> fvs;
    std::vector<float> wbuf, rgb;
    std::vector<int> ibuf;
    cv::Mat3f lin;
  };
  mutable Scratch scratch;

  Impl(CompiledScene sc, const RenderOptions& o) : scene(std::move(sc)), opt(o) {
    opt.check();
    cam = opt.camera();
    base.init(cam);
    ss.init(cam.scaled(opt.samples));
    std::mt19937_64 rng(static_cast<std::uint64_t>(opt.seed) * 0x9E3779B97F4A7C15ULL + 7);
    make_tile(rng);
    make_faces(rng);
    expo_phase[0] = 2 * M_PI * uni(rng);
    expo_phase[1] = 2 * M_PI * uni(rng);
    make_vignette();
    gamma_lut.resize(kGammaLut + 1);
    for (int i = 0; i <= kGammaLut; ++i)
      gamma_lut[i] = static_cast<std::uint8_t>(std::lround(255.0 * std::pow(static_cast<double>(i) / kGammaLut, 1 / 2.2)));
    noise_table.resize(kNoiseTable);
    for (auto& n : noise_table) {
      // Irwin-Hall of 4 uniforms: mean 2, variance 1/3.
      double s = 0;
      for (int k = 0; k < 4; ++k) s += uni(rng);
      n = static_cast<float>((s - 2) * std::sqrt(3.0));
    }
  }

  void make_vignette() {
    vignette.resize(static_cast<std::size_t>(base.w) * base.h);
    const double r2max = base.cx * base.cx + base.cy * base.cy;
    for (int v = 0; v < base.h; ++v)
      for (int u = 0; u < base.w; ++u) {
        const double du = u - base.cx, dv = v - base.cy;
        vignette[static_cast<std::size_t>(v) * base.w + u] = static_cast<float>(1 - opt.vignetting * (du * du + dv * dv) / r2max);
      }
  }

  void set_image_options(const RenderOptions& o) {
    o.check();
    opt = o;
    cam = opt.camera();
    base.init(cam);
    ss.init(cam.scaled(opt.samples));
    make_vignette();
  }

  // Periodic multi-octave value noise, normalised to max |v| = 1.
  void make_tile(std::mt19937_64& rng) {
    tile.assign(kTile * kTile, 0.f);
    double amp = 1;
    for (int cell : {32, 16, 8, 4}) {
      const int g = kTile / cell;
      std::vector<double> grid(g * g);
      for (auto& x : grid) x = 2 * uni(rng) - 1;
      for (int y = 0; y < kTile; ++y)
        for (int x = 0; x < kTile; ++x) {
          const double fx = static_cast<double>(x) / cell, fy = static_cast<double>(y) / cell;
          const int x0 = static_cast<int>(fx), y0 = static_cast<int>(fy);
          double ax = fx - x0, ay = fy - y0;
          ax = ax * ax * (3 - 2 * ax);  // smoothstep: no grid-line creases
          ay = ay * ay * (3 - 2 * ay);
          auto G = [&](int i, int j) { return grid[(j % g) * g + (i % g)]; };
          const double v = (1 - ay) * ((1 - ax) * G(x0, y0) + ax * G(x0 + 1, y0)) +
                           ay * ((1 - ax) * G(x0, y0 + 1) + ax * G(x0 + 1, y0 + 1));
          tile[y * kTile + x] += static_cast<float>(amp * v);
        }
      amp *= 0.5;
    }
    float m = 1e-6f;
    for (float v : tile) m = std::max(m, std::abs(v));
    for (auto& v : tile) v /= m;
  }

  static double falloff(double d, double r) {
    // 1 / (1 + (d/r)^2), windowed to zero at 3 r so far lights cost nothing.
    const double x = d / (3 * r);
    if (x >= 1) return 0;
    const double win = (1 - x * x) * (1 - x * x);
    return win / (1 + (d / r) * (d / r));
  }

  static cv::Mat3f make_poster_image(std::mt19937_64& rng) {
    cv::Mat3b img(64, 48);
    auto col = [&] { return cv::Scalar(255 * uni(rng), 255 * uni(rng), 255 * uni(rng)); };
    img.setTo(col());
    const int n = 4 + static_cast<int>(uni(rng) * 6);
    for (int k = 0; k < n; ++k) {
      const cv::Point a(static_cast<int>(uni(rng) * 48), static_cast<int>(uni(rng) * 64));
      const cv::Point b(static_cast<int>(uni(rng) * 48), static_cast<int>(uni(rng) * 64));
      if (uni(rng) < 0.5)
        cv::rectangle(img, a, b, col(), cv::FILLED);
      else
        cv::circle(img, a, 3 + static_cast<int>(uni(rng) * 14), col(), cv::FILLED);
    }
    cv::Mat3f out;
    img.convertTo(out, CV_32FC3, 1 / 255.0);
    for (auto& p : out) p = cv::Vec3f(std::pow(p[0], 2.2f), std::pow(p[1], 2.2f), std::pow(p[2], 2.2f));
    return out;  // stored BGR like every OpenCV image
  }

  void make_faces(std::mt19937_64& rng) {
    fs.resize(scene.faces.size());
    for (std::size_t i = 0; i < scene.faces.size(); ++i) {
      const Face& f = scene.faces[i];
      FaceStatic& s = fs[i];
      s.origin = f.polygon[0];
      std::vector<Vector2d> st;
      double smax = -1e300, tmax = -1e300;
      s.smin = s.tmin = 1e300;
      for (const auto& p : f.polygon) {
        const Vector2d q(f.axis_u.dot(p - s.origin), f.axis_v.dot(p - s.origin));
        st.push_back(q);
        s.smin = std::min(s.smin, q.x());
        s.tmin = std::min(s.tmin, q.y());
        smax = std::max(smax, q.x());
        tmax = std::max(tmax, q.y());
      }
      s.noise_off_s = static_cast<float>(uni(rng) * kTile);
      s.noise_off_t = static_cast<float>(uni(rng) * kTile);
      // Light maps (static lights, no shadows: irradiance depends only on the point).
      s.lw = static_cast<int>(std::ceil((smax - s.smin) / kLightRes)) + 2;
      s.lh = static_cast<int>(std::ceil((tmax - s.tmin) / kLightRes)) + 2;
      for (int side = 0; side < 2; ++side) {
        auto& L = s.light[side];
        L.resize(static_cast<std::size_t>(s.lw) * s.lh);
        const Vector3d n = side == 0 ? f.normal : Vector3d(-f.normal);
        for (int y = 0; y < s.lh; ++y)
          for (int x = 0; x < s.lw; ++x) {
            const Vector3d p = s.origin + f.axis_u * (s.smin + x * kLightRes) + f.axis_v * (s.tmin + y * kLightRes);
            double e = scene.ambient;
            for (const auto& l : scene.lights) {
              const Vector3d d = l.position - p;
              const double dist = d.norm();
              const double c = n.dot(d) / std::max(dist, 1e-6);
              if (c > 0) e += l.intensity * c * falloff(dist, l.radius);
            }
            L[static_cast<std::size_t>(y) * s.lw + x] = static_cast<float>(e);
          }
      }
      // Posters: sparse rectangles inside the face, on walls at eye height.
      const Material& m = scene.materials[f.material];
      if (m.posters > 0) {
        double area = 0;
        for (std::size_t k = 0; k < st.size(); ++k) {
          const auto& a = st[k];
          const auto& b = st[(k + 1) % st.size()];
          area += a.x() * b.y() - b.x() * a.y();
        }
        area = std::abs(area) / 2;
        const int count = static_cast<int>(std::floor(m.posters * area + uni(rng)));
        for (int k = 0; k < count; ++k) {
          for (int attempt = 0; attempt < 20; ++attempt) {
            const double w = m.poster_size * (0.7 + 0.6 * uni(rng));
            const double h = w * (0.6 + 0.8 * uni(rng));
            const Vector2d c(s.smin + (smax - s.smin) * uni(rng), s.tmin + (tmax - s.tmin) * uni(rng));
            const Vector3d cw = s.origin + f.axis_u * c.x() + f.axis_v * c.y();
            if (f.label == FaceLabel::kWall && (cw.z() < 1.0 || cw.z() > 1.8)) continue;
            const Poster cand{static_cast<float>(c.x() - w / 2), static_cast<float>(c.x() + w / 2),
                              static_cast<float>(c.y() - h / 2), static_cast<float>(c.y() + h / 2), {}};
            bool ok = true;
            for (const auto& q : {Vector2d(cand.s0, cand.t0), Vector2d(cand.s1, cand.t0), Vector2d(cand.s0, cand.t1),
                                  Vector2d(cand.s1, cand.t1)})
              ok = ok && point_in_polygon(st, q);
            for (const auto& o : s.posters)
              ok = ok && (cand.s1 < o.s0 || cand.s0 > o.s1 || cand.t1 < o.t0 || cand.t0 > o.t1);
            if (!ok) continue;
            Poster p = cand;
            p.img = make_poster_image(rng);
            s.posters.push_back(std::move(p));
            break;
          }
        }
      }
    }
  }

  // Per-face camera-frame quantities; culls faces behind or edge-on.
  void face_views(const SE3& T, std::vector<FaceView>& out) const {
    const Eigen::Matrix3d R = T.rotation();
    const Vector3d C = T.translation();
    out.resize(scene.faces.size());
    for (std::size_t i = 0; i < scene.faces.size(); ++i) {
      const Face& f = scene.faces[i];
      FaceView& fv = out[i];
      const double dc = f.normal.dot(C) + f.offset;  // signed distance of the camera
      fv.visible = std::abs(dc) > 1e-9 && (f.two_sided || dc > 0);
      if (!fv.visible) continue;
      const Vector3d nc = R.transpose() * f.normal;
      for (int k = 0; k < 3; ++k) fv.nc[k] = nc[k];
      fv.dc = dc;
      fv.side = dc > 0 ? 0 : 1;
      const FaceStatic& s = fs[i];
      const Vector3d co = C - s.origin;
      const Vector3d gu = R.transpose() * f.axis_u, gv = R.transpose() * f.axis_v;
      fv.s0 = static_cast<float>(f.axis_u.dot(co));
      fv.sa = static_cast<float>(gu.x());
      fv.sb = static_cast<float>(gu.y());
      fv.sc = static_cast<float>(gu.z());
      fv.t0 = static_cast<float>(f.axis_v.dot(co));
      fv.ta = static_cast<float>(gv.x());
      fv.tb = static_cast<float>(gv.y());
      fv.tc = static_cast<float>(gv.z());
      const Material& m = scene.materials[f.material];
      // Material colours are display (gamma) values; shade in linear light. BGR.
      for (int k = 0; k < 3; ++k) fv.albedo[k] = static_cast<float>(std::pow(m.color[2 - k], 2.2));
      fv.noise_amp = static_cast<float>(m.noise);
      fv.noise_inv_scale = static_cast<float>(1.0 / m.noise_scale);
      fv.grid_inv_u = m.grid_u > 0 ? static_cast<float>(1 / m.grid_u) : 0.f;
      fv.grid_inv_v = m.grid_v > 0 ? static_cast<float>(1 / m.grid_v) : 0.f;
      fv.grid_line_u = static_cast<float>(m.grid_line) * fv.grid_inv_u;
      fv.grid_line_v = static_cast<float>(m.grid_line) * fv.grid_inv_v;
      fv.grid_dark = static_cast<float>(1 - m.grid_contrast);
      fv.grid_jitter = static_cast<float>(m.grid_jitter);
      fv.grid_stagger = static_cast<float>(m.grid_stagger);
    }
  }

  // Nearest-face inverse depth and face index per pixel of view v.
  void raster(const View& v, const SE3& T, const std::vector<FaceView>& fvs, std::vector<float>& wbuf,
              std::vector<int>& ibuf) const {
    const std::size_t n = static_cast<std::size_t>(v.w) * v.h;
    wbuf.resize(n);
    ibuf.resize(n);
    std::fill(wbuf.begin(), wbuf.end(), 0.f);
    std::fill(ibuf.begin(), ibuf.end(), -1);
    const Eigen::Matrix3d Rt = T.rotation().transpose();
    const Vector3d C = T.translation();
    std::vector<Vector3d> pc, clipped;
    std::vector<double> px, py, xs;
    for (std::size_t i = 0; i < scene.faces.size(); ++i) {
      const FaceView& fv = fvs[i];
      if (!fv.visible) continue;
      const Face& f = scene.faces[i];
      pc.clear();
      for (const auto& p : f.polygon) pc.push_back(Rt * (p - C));
      // Sutherland-Hodgman against z >= kNear.
      clipped.clear();
      for (std::size_t k = 0; k < pc.size(); ++k) {
        const Vector3d& a = pc[k];
        const Vector3d& b = pc[(k + 1) % pc.size()];
        const bool ia = a.z() >= kNear, ib = b.z() >= kNear;
        if (ia) clipped.push_back(a);
        if (ia != ib) clipped.push_back(a + (b - a) * ((kNear - a.z()) / (b.z() - a.z())));
      }
      if (clipped.size() < 3) continue;
      px.clear();
      py.clear();
      double ymin = 1e300, ymax = -1e300, xmin = 1e300, xmax = -1e300;
      for (const auto& p : clipped) {
        px.push_back(v.fx * p.x() / p.z() + v.cx);
        py.push_back(v.fy * p.y() / p.z() + v.cy);
        ymin = std::min(ymin, py.back());
        ymax = std::max(ymax, py.back());
        xmin = std::min(xmin, px.back());
        xmax = std::max(xmax, px.back());
      }
      if (xmax < -1 || xmin > v.w || ymax < -1 || ymin > v.h) continue;
      const int v0 = std::max(0, static_cast<int>(std::ceil(ymin - kEdgeEps)));
      const int v1 = std::min(v.h - 1, static_cast<int>(std::floor(ymax + kEdgeEps)));
      // Inverse depth 1/z = -(nc . r) / dc, affine in (u, v).
      const double A = -fv.nc[0] / (v.fx * fv.dc), B = -fv.nc[1] / (v.fy * fv.dc);
      const double C0 = -(fv.nc[2] - fv.nc[0] * v.cx / v.fx - fv.nc[1] * v.cy / v.fy) / fv.dc;
      const float Af = static_cast<float>(A);
      const int fi = static_cast<int>(i);
      const std::size_t m = px.size();
      for (int row = v0; row <= v1; ++row) {
        xs.clear();
        for (std::size_t k = 0; k < m; ++k) {
          const std::size_t j = (k + 1) % m;
          const double ya = py[k], yb = py[j];
          if ((ya <= row) != (yb <= row)) xs.push_back(px[k] + (row - ya) * (px[j] - px[k]) / (yb - ya));
        }
        if (xs.size() < 2) {
          // A row through a vertex only (horizontal extremum): one-pixel check.
          continue;
        }
        std::sort(xs.begin(), xs.end());
        float* wr = wbuf.data() + static_cast<std::size_t>(row) * v.w;
        int* ir = ibuf.data() + static_cast<std::size_t>(row) * v.w;
        const float wrow = static_cast<float>(B * row + C0);
        for (std::size_t k = 0; k + 1 < xs.size(); k += 2) {
          const int u0 = std::max(0, static_cast<int>(std::ceil(xs[k] - kEdgeEps)));
          const int u1 = std::min(v.w - 1, static_cast<int>(std::floor(xs[k + 1] + kEdgeEps)));
          for (int u = u0; u <= u1; ++u) {
            const float w = Af * static_cast<float>(u) + wrow;
            if (w > wr[u]) {
              wr[u] = w;
              ir[u] = fi;
            }
          }
        }
      }
    }
  }

  static float bilinear(const float* img, int w, int h, float x, float y) {
    x = std::clamp(x, 0.f, static_cast<float>(w - 1) - 1e-3f);
    y = std::clamp(y, 0.f, static_cast<float>(h - 1) - 1e-3f);
    const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
    const float ax = x - x0, ay = y - y0;
    const float* p = img + static_cast<std::size_t>(y0) * w + x0;
    return (1 - ay) * ((1 - ax) * p[0] + ax * p[1]) + ay * ((1 - ax) * p[w] + ax * p[w + 1]);
  }

  // Tile / plank grid: dark lines at the cell borders and a per-cell albedo
  // factor from a hash of the cell (no table: cells are unbounded).
  static float grid(const FaceView& fv, float sc, float tc) {
    float g = 1;
    int ci = 0, cj = 0;
    if (fv.grid_inv_v > 0) {
      const float y = tc * fv.grid_inv_v, fl = std::floor(y);
      cj = static_cast<int>(fl);
      if (y - fl < fv.grid_line_v) g = fv.grid_dark;
    }
    if (fv.grid_inv_u > 0) {
      const float x = sc * fv.grid_inv_u + fv.grid_stagger * static_cast<float>(cj), fl = std::floor(x);
      ci = static_cast<int>(fl);
      if (x - fl < fv.grid_line_u) g = fv.grid_dark;
    }
    if (fv.grid_jitter > 0) {
      std::uint32_t h = static_cast<std::uint32_t>(ci) * 0x9E3779B1u ^ static_cast<std::uint32_t>(cj) * 0x85EBCA77u;
      h ^= h >> 15;
      h *= 0x2C1B3C6Du;
      h ^= h >> 12;
      g *= 1 + fv.grid_jitter * (static_cast<float>(h) * (2.f / 4294967296.f) - 1);
    }
    return g;
  }

  // Linear BGR radiance of every sample of view v.
  void shade(const View& v, const std::vector<FaceView>& fvs, const std::vector<float>& wbuf,
             const std::vector<int>& ibuf, std::vector<float>& rgb) const {
    rgb.resize(static_cast<std::size_t>(v.w) * v.h * 3);
    std::fill(rgb.begin(), rgb.end(), 0.f);
    for (int row = 0; row < v.h; ++row) {
      const float yn = v.ynf[row];
      for (int u = 0; u < v.w; ++u) {
        const std::size_t idx = static_cast<std::size_t>(row) * v.w + u;
        const int fi = ibuf[idx];
        if (fi < 0) continue;
        const FaceView& fv = fvs[fi];
        const FaceStatic& s = fs[fi];
        const float z = 1.f / wbuf[idx];
        const float xn = v.xnf[u];
        const float sc = fv.s0 + z * (fv.sa * xn + fv.sb * yn + fv.sc);
        const float tc = fv.t0 + z * (fv.ta * xn + fv.tb * yn + fv.tc);
        const float irr = bilinear(s.light[fv.side].data(), s.lw, s.lh, (sc - static_cast<float>(s.smin)) * (1 / static_cast<float>(kLightRes)),
                                   (tc - static_cast<float>(s.tmin)) * (1 / static_cast<float>(kLightRes)));
        float* out = rgb.data() + idx * 3;
        const Poster* hit = nullptr;
        for (const auto& p : s.posters)
          if (sc >= p.s0 && sc <= p.s1 && tc >= p.t0 && tc <= p.t1) hit = &p;
        if (hit) {
          const int px = std::clamp(static_cast<int>((sc - hit->s0) / (hit->s1 - hit->s0) * hit->img.cols), 0, hit->img.cols - 1);
          const int py = std::clamp(static_cast<int>((tc - hit->t0) / (hit->t1 - hit->t0) * hit->img.rows), 0, hit->img.rows - 1);
          const cv::Vec3f c = hit->img(py, px);
          for (int k = 0; k < 3; ++k) out[k] = c[k] * irr;
          continue;
        }
        float tex = 1;
        if (fv.noise_amp > 0) {
          float x = sc * fv.noise_inv_scale + s.noise_off_s, y = tc * fv.noise_inv_scale + s.noise_off_t;
          x -= std::floor(x / kTile) * kTile;
          y -= std::floor(y / kTile) * kTile;
          int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
          const float ax = x - x0, ay = y - y0;
          x0 &= kTile - 1;
          y0 &= kTile - 1;
          const int x1 = (x0 + 1) & (kTile - 1), y1 = (y0 + 1) & (kTile - 1);
          const float nz = (1 - ay) * ((1 - ax) * tile[y0 * kTile + x0] + ax * tile[y0 * kTile + x1]) +
                           ay * ((1 - ax) * tile[y1 * kTile + x0] + ax * tile[y1 * kTile + x1]);
          tex = 1 + fv.noise_amp * nz;
        }
        if (fv.grid_inv_u > 0 || fv.grid_inv_v > 0) tex *= grid(fv, sc, tc);
        const float e = irr * tex;
        out[0] = fv.albedo[0] * e;
        out[1] = fv.albedo[1] * e;
        out[2] = fv.albedo[2] * e;
      }
    }
  }

  RenderedFrame geometry(const View& v, const std::vector<FaceView>& fvs, const std::vector<float>& /*wbuf*/,
                         const std::vector<int>& ibuf) const {
    RenderedFrame f;
    f.depth = cv::Mat1f(v.h, v.w, 0.f);
    f.ground_mask = cv::Mat1b(v.h, v.w, static_cast<std::uint8_t>(0));
    f.plane_ids = cv::Mat_<std::uint16_t>(v.h, v.w, static_cast<std::uint16_t>(0));
    f.classes = cv::Mat1b(v.h, v.w, static_cast<std::uint8_t>(kClassNone));
    for (int row = 0; row < v.h; ++row) {
      float* d = f.depth.ptr<float>(row);
      std::uint8_t* m = f.ground_mask.ptr<std::uint8_t>(row);
      std::uint16_t* pid = f.plane_ids.ptr<std::uint16_t>(row);
      std::uint8_t* cls = f.classes.ptr<std::uint8_t>(row);
      for (int u = 0; u < v.w; ++u) {
        const int fi = ibuf[static_cast<std::size_t>(row) * v.w + u];
        if (fi < 0) continue;
        const FaceView& fv = fvs[fi];
        // Exact ray-plane intersection in double: z = -dc / (nc . r).
        const double den = fv.nc[0] * v.xn[u] + fv.nc[1] * v.yn[row] + fv.nc[2];
        d[u] = static_cast<float>(-fv.dc / den);
        const Face& face = scene.faces[fi];
        m[u] = face.label == FaceLabel::kGround ? 255 : 0;
        pid[u] = static_cast<std::uint16_t>(face.plane_id);
        cls[u] = surface_class(face.segment_class);
      }
    }
    return f;
  }
};

Renderer::Renderer(CompiledScene scene, const RenderOptions& opt) : impl_(std::make_unique<Impl>(std::move(scene), opt)) {}
Renderer::~Renderer() = default;
Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&&) noexcept = default;
void Renderer::set_image_options(const RenderOptions& o) { impl_->set_image_options(o); }
const Camera& Renderer::camera() const { return impl_->cam; }
const CompiledScene& Renderer::scene() const { return impl_->scene; }

RenderedFrame Renderer::render_geometry(const SE3& T) const {
  auto& fvs = impl_->scratch.fvs;
  auto& wbuf = impl_->scratch.wbuf;
  auto& ibuf = impl_->scratch.ibuf;
  impl_->face_views(T, fvs);
  impl_->raster(impl_->base, T, fvs, wbuf, ibuf);
  return impl_->geometry(impl_->base, fvs, wbuf, ibuf);
}

RenderedFrame Renderer::render(const SE3& T, double t, int index, const SE3* T_prev) const {
  const Impl& I = *impl_;
  const RenderOptions& o = I.opt;
  auto& fvs = I.scratch.fvs;
  auto& wbuf = I.scratch.wbuf;
  auto& rgb = I.scratch.rgb;
  auto& ibuf = I.scratch.ibuf;
  I.face_views(T, fvs);
  I.raster(I.base, T, fvs, wbuf, ibuf);
  RenderedFrame out = I.geometry(I.base, fvs, wbuf, ibuf);
  const int W = I.base.w, H = I.base.h, S = o.samples;
  cv::Mat3f& lin = I.scratch.lin;
  lin.create(H, W);
  if (S == 1) {
    I.shade(I.base, fvs, wbuf, ibuf, rgb);
    std::copy(rgb.begin(), rgb.end(), reinterpret_cast<float*>(lin.data));
  } else {
    I.raster(I.ss, T, fvs, wbuf, ibuf);
    I.shade(I.ss, fvs, wbuf, ibuf, rgb);
    const float norm = 1.f / static_cast<float>(S * S);
    for (int v = 0; v < H; ++v) {
      cv::Vec3f* dst = lin.ptr<cv::Vec3f>(v);
      for (int u = 0; u < W; ++u) {
        float acc[3] = {0, 0, 0};
        for (int j = 0; j < S; ++j) {
          const float* src = rgb.data() + (static_cast<std::size_t>(v * S + j) * I.ss.w + u * S) * 3;
          for (int i = 0; i < S * 3; i += 3) {
            acc[0] += src[i];
            acc[1] += src[i + 1];
            acc[2] += src[i + 2];
          }
        }
        dst[u] = cv::Vec3f(acc[0] * norm, acc[1] * norm, acc[2] * norm);
      }
    }
  }
  if (o.motion_blur > 0 && T_prev) {
    // Linear blur along the image motion of the centre pixel's scene point
    // (uniform-motion approximation of the shutter integral).
    const int uc = W / 2, vc = H / 2;
    const double zc = out.depth.at<float>(vc, uc);
    if (zc > 0) {
      const Vector3d Pw = T * I.cam.back_project(Vector2d(uc, vc), zc);
      const auto prev = I.cam.project(T_prev->inverse() * Pw);
      if (prev) {
        const Vector2d d = (Vector2d(uc, vc) - *prev) * o.motion_blur;
        const double len = d.norm();
        if (len > 0.5 && len < std::max(W, H)) {
          const int k = 2 * static_cast<int>(std::ceil(len / 2)) + 1;
          cv::Mat1f kernel(k, k, 0.f);
          const int nsteps = static_cast<int>(std::ceil(2 * len)) + 1;
          for (int i = 0; i < nsteps; ++i) {
            const Vector2d q = Vector2d(k / 2, k / 2) + d * (static_cast<double>(i) / (nsteps - 1) - 0.5);
            kernel(std::clamp(static_cast<int>(std::lround(q.y())), 0, k - 1),
                   std::clamp(static_cast<int>(std::lround(q.x())), 0, k - 1)) += 1.f;
          }
          kernel /= static_cast<float>(cv::sum(kernel)[0]);
          cv::filter2D(lin, lin, -1, kernel, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
        }
      }
    }
  }
  const double g = o.gain * (1 + o.exposure_variation * (0.7 * std::sin(2 * M_PI * t / 11.0 + I.expo_phase[0]) +
                                                         0.3 * std::sin(2 * M_PI * t / 3.7 + I.expo_phase[1])));
  out.rgb = cv::Mat3b(H, W);
  // Sensor noise: a seeded window into a fixed Gaussian table.
  std::mt19937_64 nrng(static_cast<std::uint64_t>(o.seed) * 1000003ULL + static_cast<std::uint64_t>(index) * 7919ULL + 1);
  std::size_t noff = nrng() & (kNoiseTable - 1);
  const float sigma = static_cast<float>(o.noise_sigma);
  const float gf = static_cast<float>(g);
  for (int v = 0; v < H; ++v) {
    const cv::Vec3f* src = lin.ptr<cv::Vec3f>(v);
    cv::Vec3b* dst = out.rgb.ptr<cv::Vec3b>(v);
    const float* vig = I.vignette.data() + static_cast<std::size_t>(v) * W;
    for (int u = 0; u < W; ++u) {
      const float f = gf * vig[u];
      for (int k = 0; k < 3; ++k) {
        const float x = std::clamp(src[u][k] * f, 0.f, 1.f);
        float val = I.gamma_lut[static_cast<int>(x * kGammaLut + 0.5f)];
        if (sigma > 0) {
          val += sigma * I.noise_table[noff];
          noff = (noff + 1) & (kNoiseTable - 1);
        }
        dst[u][k] = static_cast<std::uint8_t>(std::clamp(val, 0.f, 255.f) + 0.5f);
      }
    }
  }
  return out;
}

}  // namespace popslam::synth
