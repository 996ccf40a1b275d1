#include "popslam/synth/random_scene.h"

#include <algorithm>
#include <cmath>

#include "popslam/core/error.h"

namespace popslam::synth {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;
using Polygon = std::vector<Vector2d>;

double signed_area(const Polygon& p) {
  double a = 0;
  for (std::size_t i = 0, j = p.size() - 1; i < p.size(); j = i++) a += p[j].x() * p[i].y() - p[i].x() * p[j].y();
  return a / 2;
}

double segment_distance(const Vector2d& p, const Vector2d& a, const Vector2d& b) {
  const Vector2d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-12), 0.0, 1.0);
  return (a + t * ab - p).norm();
}

// Display colour from hue [0, 1), saturation and value.
Vector3d hsv(double h, double s, double v) {
  h = (h - std::floor(h)) * 6;
  const int i = static_cast<int>(h) % 6;
  const double f = h - std::floor(h), p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  switch (i) {
    case 0: return {v, t, p};
    case 1: return {q, v, p};
    case 2: return {p, v, t};
    case 3: return {p, q, v};
    case 4: return {t, p, v};
    default: return {v, p, q};
  }
}

Vector3d grey(SceneRng& r, double lo, double hi, double tint) {
  const double g = r.uniform(lo, hi);
  Vector3d c(g, g, g);
  for (int k = 0; k < 3; ++k) c[k] += r.uniform(-tint, tint);
  return c.cwiseMax(0.0).cwiseMin(1.0);
}

// Smooth value noise of a random amplitude and texel (log-uniform: texels
// from 5 mm grain to 0.3 m blotches are all seen).
void random_noise(SceneRng& r, Material& m, double max_amp) {
  m.noise = r.uniform(0, max_amp);
  m.noise_scale = r.log_uniform(0.005, 0.3);
}

void random_grid(SceneRng& r, Material& m, double pitch_u, double pitch_v, double contrast_hi, double jitter_hi) {
  m.grid_u = pitch_u;
  m.grid_v = pitch_v;
  m.grid_line = r.uniform(0.002, 0.012);
  m.grid_contrast = r.uniform(0.05, contrast_hi);
  m.grid_jitter = r.uniform(0, jitter_hi);
}

// Floors over the whole range real ones take: greys, beige, wood, carpets,
// near-white glossy, near-black, and now and then any colour at all.
Material random_floor(SceneRng& r, const RandomSceneOptions& opt) {
  Material m;
  const int kind = r.integer(0, 9);
  double max_noise = 0.25;
  switch (kind) {
    case 0: m.color = grey(r, 0.5, 0.75, 0.03); break;   // light grey
    case 1: m.color = grey(r, 0.12, 0.35, 0.03); break;  // dark grey
    case 2: m.color = hsv(r.uniform(0.07, 0.13), r.uniform(0.15, 0.35), r.uniform(0.6, 0.85)); break;  // beige
    case 3: m.color = hsv(r.uniform(0.04, 0.1), r.uniform(0.4, 0.75), r.uniform(0.3, 0.7)); break;     // wood
    case 4: m.color = hsv(r.uniform(-0.03, 0.03), r.uniform(0.4, 0.8), r.uniform(0.25, 0.6)); break;   // red carpet
    case 5: m.color = hsv(r.uniform(0.55, 0.68), r.uniform(0.3, 0.7), r.uniform(0.2, 0.6)); break;     // blue carpet
    case 6: m.color = hsv(r.uniform(0.25, 0.42), r.uniform(0.3, 0.7), r.uniform(0.2, 0.55)); break;    // green carpet
    case 7:  // near-white glossy: faint texture
      m.color = grey(r, 0.82, 0.95, 0.02);
      max_noise = 0.06;
      break;
    case 8: m.color = grey(r, 0.03, 0.1, 0.015); break;  // near-black
    default: m.color = hsv(r.uniform(), r.uniform(0, 0.8), r.uniform(0.1, 0.9)); break;
  }
  random_noise(r, m, max_noise);
  if (kind >= 4 && kind <= 6) m.noise_scale = r.log_uniform(0.005, 0.03);  // carpet grain
  if (r.chance(opt.floor_pattern_probability)) {
    if (kind == 3) {  // planks: long along u, narrow across, joints staggered
      random_grid(r, m, r.uniform(0.8, 2.2), r.uniform(0.08, 0.25), 0.4, 0.2);
      m.grid_stagger = r.uniform(0.2, 0.8);
    } else if (kind >= 4 && kind <= 6) {  // carpet tiles
      random_grid(r, m, 0.5, 0.5, 0.15, 0.12);
    } else {
      const double pitch = r.uniform(0.2, 1.2);
      random_grid(r, m, pitch, r.chance(0.8) ? pitch : r.uniform(0.2, 1.2), 0.5, 0.12);
    }
  }
  if (r.chance(opt.floor_poster_probability)) {
    m.posters = r.uniform(0.02, 0.3);
    m.poster_size = r.uniform(0.3, 1.5);  // rugs, mats, floor markings
  }
  return m;
}

Vector3d pale_or_white(SceneRng& r, double white_share, double saturated_share) {
  const double u = r.uniform();
  if (u < white_share) return grey(r, 0.78, 0.96, 0.025);
  if (u < 1 - saturated_share) return hsv(r.uniform(), r.uniform(0.06, 0.3), r.uniform(0.7, 0.95));
  return hsv(r.uniform(), r.uniform(0.3, 0.8), r.uniform(0.3, 0.9));
}

// Anything a door, a cabinet or a desk is made of.
Vector3d furniture_colour(SceneRng& r) {
  switch (r.integer(0, 4)) {
    case 0: return hsv(r.uniform(0.04, 0.1), r.uniform(0.35, 0.7), r.uniform(0.25, 0.7));  // wood
    case 1: return grey(r, 0.75, 0.95, 0.02);
    case 2: return grey(r, 0.15, 0.55, 0.02);
    case 3: return grey(r, 0.03, 0.12, 0.01);
    default: return hsv(r.uniform(), r.uniform(0.3, 0.9), r.uniform(0.2, 0.9));
  }
}

Material plain(SceneRng& r, const Vector3d& colour, double max_noise) {
  Material m;
  m.color = colour;
  random_noise(r, m, max_noise);
  return m;
}

std::vector<Vector2d> rect(double x0, double y0, double x1, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

// Corridor of half-width h along +x with a branch of length l2 going +y:
// at the end (turn) or at x = xb (T junction).
Polygon corridor_polygon(double l1, double h, double l2, double xb, bool t_junction) {
  if (!t_junction) return {{0, -h}, {l1, -h}, {l1, h + l2}, {l1 - 2 * h, h + l2}, {l1 - 2 * h, h}, {0, h}};
  return {{0, -h}, {l1, -h}, {l1, h}, {xb + h, h}, {xb + h, h + l2}, {xb - h, h + l2}, {xb - h, h}, {0, h}};
}

struct Builder {
  const RandomSceneOptions& opt;
  SceneRng& r;
  Scene s;
  Polygon poly;  // counter-clockwise: the inside is left of every edge
  double height = 2.5;
  std::vector<std::pair<Vector2d, double>> taken;  // footprint circles (doors, boxes)

  Vector2d edge_point(std::size_t i, double t) const { return poly[i] + t * (poly[(i + 1) % poly.size()] - poly[i]); }
  Vector2d edge_dir(std::size_t i) const { return (poly[(i + 1) % poly.size()] - poly[i]).normalized(); }
  double edge_len(std::size_t i) const { return (poly[(i + 1) % poly.size()] - poly[i]).norm(); }

  bool free(const Vector2d& c, double radius) const {
    for (const auto& [q, rq] : taken)
      if ((c - q).norm() < radius + rq) return false;
    return true;
  }

  // A box's four footprint corners inside the floor, at least `margin` from
  // the walls.
  bool fits(const Vector2d& c, const Vector2d& u, double su, double sv, double margin) const {
    const Vector2d v(-u.y(), u.x());
    for (int i = 0; i < 4; ++i) {
      const Vector2d p = c + u * ((i & 1 ? 0.5 : -0.5) * su) + v * ((i & 2 ? 0.5 : -0.5) * sv);
      if (!point_in_polygon(poly, p)) return false;
      for (std::size_t k = 0; k < poly.size(); ++k)
        if (segment_distance(p, poly[k], poly[(k + 1) % poly.size()]) < margin) return false;
    }
    return true;
  }

  Vector2d random_inside() {
    return random_floor_point(s, r, [](const Vector2d&) { return true; }, 1000).value_or(poly[0]);
  }

  void materials() {
    // A scene-wide tint of every albedo stands in for warm or cool light.
    const Vector3d tint(1 + r.uniform(-0.08, 0.08), 1 + r.uniform(-0.04, 0.04), 1 + r.uniform(-0.08, 0.08));
    s.materials["floor"] = random_floor(r, opt);
    Material wall = plain(r, pale_or_white(r, 0.65, 0.1), 0.08);
    if (r.chance(opt.wall_poster_probability)) {
      wall.posters = r.uniform(0.01, 0.3);
      wall.poster_size = r.uniform(0.3, 1.0);
    }
    if (r.chance(0.08)) random_grid(r, wall, r.uniform(0.1, 0.4), r.uniform(0.1, 0.4), 0.4, 0.05);  // wall tiles
    s.materials["wall"] = wall;
    Material ceiling = plain(r, pale_or_white(r, 0.8, 0.03), 0.04);
    if (r.chance(0.35)) random_grid(r, ceiling, 0.6, 0.6, 0.3, 0.03);  // suspended ceiling tiles
    s.materials["ceiling"] = ceiling;
    s.materials["baseboard"] = plain(r, r.chance(0.6) ? grey(r, 0.05, 0.35, 0.03) : grey(r, 0.7, 0.95, 0.02), 0.03);
    s.materials["frame"] = plain(r, furniture_colour(r), 0.04);
    for (auto& [name, m] : s.materials) m.color = m.color.cwiseProduct(tint).cwiseMin(1.0);
  }

  void walls() {
    Wall w;
    w.points = poly;
    w.closed = true;
    w.height = height;
    w.material = "wall";
    if (r.chance(0.7)) {
      w.baseboard.height = r.uniform(0.05, 0.15);
      w.baseboard.depth = r.uniform(0.005, 0.008);  // behind the door panel (depth / 3 >= 0.0083 proud)
    }
    s.walls.push_back(w);
    s.floor.push_back({poly, "floor"});
  }

  void doors() {
    const int n = r.integer(0, opt.max_doors);
    for (int k = 0; k < n; ++k) {
      for (int attempt = 0; attempt < 20; ++attempt) {
        const std::size_t e = static_cast<std::size_t>(r.integer(0, static_cast<int>(poly.size()) - 1));
        Door d;
        d.width = r.uniform(0.75, 1.0);
        d.height = std::min(r.uniform(1.95, 2.15), height - 0.1);
        d.frame = r.uniform(0.04, 0.08);
        d.depth = r.uniform(0.025, 0.04);
        const double len = edge_len(e), half = d.width / 2 + d.frame + 0.15;
        if (len < 2 * half) continue;
        const double t = r.uniform(half / len, 1 - half / len);
        d.at = edge_point(e, t);
        const Vector2d dir = edge_dir(e);
        d.yaw_deg = std::atan2(dir.y(), dir.x()) * 180 / M_PI;
        if (!free(d.at, d.width / 2 + 0.4)) continue;
        d.material = "frame";
        d.panel_material = "door" + std::to_string(k);
        s.materials[d.panel_material] = plain(r, furniture_colour(r), 0.06);
        taken.emplace_back(d.at, d.width / 2 + 0.4);  // keep the doorway clear of furniture
        s.doors.push_back(d);
        break;
      }
    }
  }

  void add_box(const Vector2d& c, const Vector2d& u, const Vector3d& size, double z0, const std::string& material) {
    Box b;
    b.center = c;
    b.size = size;
    b.yaw_deg = std::atan2(u.y(), u.x()) * 180 / M_PI;
    b.z0 = z0;
    b.material = material;
    s.boxes.push_back(b);
    taken.emplace_back(c, 0.5 * std::hypot(size.x(), size.y()));
  }

  // Furniture: desks (solid or a floating top), cabinets and shelves against
  // walls, floating shelves, boxes on the floor.
  void furniture(int n) {
    for (int k = 0; k < n; ++k) {
      const std::string mat = "box" + std::to_string(k);
      s.materials[mat] = plain(r, furniture_colour(r), 0.08);
      const int type = r.integer(0, 5);
      const bool against_wall = type <= 2 ? r.chance(0.7) : type == 3;
      for (int attempt = 0; attempt < 30; ++attempt) {
        Vector3d size;
        double z0 = 0;
        switch (type) {
          case 0: size = {r.uniform(1.0, 1.8), r.uniform(0.6, 0.9), r.uniform(0.7, 0.8)}; break;  // solid desk
          case 1:  // desk top (a floating slab)
            size = {r.uniform(1.0, 1.8), r.uniform(0.6, 0.9), r.uniform(0.02, 0.05)};
            z0 = r.uniform(0.68, 0.76);
            break;
          case 2: size = {r.uniform(0.4, 1.2), r.uniform(0.35, 0.6), r.uniform(0.4, 2.0)}; break;  // cabinet
          case 3:  // wall shelf
            size = {r.uniform(0.6, 1.5), r.uniform(0.2, 0.4), r.uniform(0.02, 0.04)};
            z0 = r.uniform(0.3, std::min(1.9, height - 0.3));
            break;
          case 4: size = {r.uniform(0.6, 1.2), r.uniform(0.6, 1.2), r.uniform(0.4, 0.75)}; break;  // table block
          default: size = {r.uniform(0.2, 0.6), r.uniform(0.2, 0.6), r.uniform(0.15, 0.6)}; break;  // floor box
        }
        Vector2d c, u;
        if (against_wall) {
          const std::size_t e = static_cast<std::size_t>(r.integer(0, static_cast<int>(poly.size()) - 1));
          if (edge_len(e) < size.x() + 0.1) continue;
          const double half = (size.x() / 2 + 0.05) / edge_len(e);
          u = edge_dir(e);
          c = edge_point(e, r.uniform(half, 1 - half)) + Vector2d(-u.y(), u.x()) * (size.y() / 2 + 0.02);
        } else {
          c = random_inside();
          const double yaw = r.chance(0.6) ? 0.0 : r.uniform(0, M_PI);
          u = Vector2d(std::cos(yaw), std::sin(yaw));
        }
        if (!fits(c, u, size.x(), size.y(), 0.01) || !free(c, 0.5 * std::hypot(size.x(), size.y()))) continue;
        add_box(c, u, size, z0, mat);
        break;
      }
    }
  }

  void lights(int n) {
    for (int k = 0; k < n; ++k) {
      Light l;
      const Vector2d p = random_inside();
      l.position = Vector3d(p.x(), p.y(), height - r.uniform(0.05, 0.3));
      l.intensity = r.uniform(0.2, 1.3);
      l.radius = r.uniform(1.5, 6.0);
      s.lights.push_back(l);
    }
    s.ambient = r.uniform(0.1, 0.6);
  }
};

}  // namespace

void RandomSceneOptions::check() const {
  for (double p : {ceiling_probability, floor_poster_probability, floor_pattern_probability, wall_poster_probability})
    if (!(p >= 0 && p <= 1)) throw Error("random scene probabilities must be in [0, 1]");
  if (max_boxes < 0 || max_doors < 0 || max_lights < 1) throw Error("random scene max_boxes, max_doors >= 0, max_lights >= 1");
  // A room, not a warehouse: rendering time grows with every box, door and light.
  if (max_boxes > 1000 || max_doors > 1000 || max_lights > 1000)
    throw Error("random scene max_boxes, max_doors and max_lights must be at most 1000");
}

double SceneRng::uniform() { return static_cast<double>(g_()) * (1.0 / 4294967296.0); }
double SceneRng::uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
double SceneRng::log_uniform(double lo, double hi) { return lo * std::exp(std::log(hi / lo) * uniform()); }
int SceneRng::integer(int lo, int hi) {
  return std::min(hi, lo + static_cast<int>(std::floor(uniform() * (static_cast<double>(hi) - lo + 1))));
}

std::uint32_t mix_seed(std::uint32_t seed, std::uint32_t index) {
  std::uint64_t z = (static_cast<std::uint64_t>(seed) << 32 | index) + 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return static_cast<std::uint32_t>(z ^ (z >> 31));
}

Scene random_scene(const RandomSceneOptions& opt, std::uint32_t seed) {
  opt.check();
  SceneRng r(seed);
  Builder b{opt, r, {}, {}, 2.5, {}};
  const double u = r.uniform();
  int boxes = r.integer(0, opt.max_boxes);
  if (u < 0.3) {
    b.s.name = "room";
    b.poly = rect(0, 0, r.uniform(2.5, 9), r.uniform(2.5, 9));
  } else if (u < 0.45) {
    b.s.name = "l-room";
    const double w = r.uniform(4, 9), d = r.uniform(4, 9);
    const double cw = w * r.uniform(0.35, 0.65), cd = d * r.uniform(0.35, 0.65);
    b.poly = {{0, 0}, {w, 0}, {w, d - cd}, {w - cw, d - cd}, {w - cw, d}, {0, d}};
  } else if (u < 0.8) {
    const double h = r.uniform(1.4, 3.0) / 2, l1 = r.uniform(6, 30);
    const double v = r.uniform();
    if (v < 0.5) {
      b.s.name = "corridor";
      b.poly = rect(0, -h, l1, h);
    } else {
      const bool t = v >= 0.75;
      b.s.name = t ? "corridor-t" : "corridor-turn";
      b.poly = corridor_polygon(l1, h, r.uniform(3, 12), r.uniform(0.3, 0.7) * l1, t);
      if (r.chance(0.5))  // turn right as often as left
        for (auto& p : b.poly) p.y() = -p.y();
    }
    boxes = std::min(boxes, r.integer(0, 3));  // corridors are mostly empty
  } else {
    b.s.name = "open-office";
    b.poly = rect(0, 0, r.uniform(6, 12), r.uniform(6, 12));
    boxes = std::max(boxes, std::min(opt.max_boxes, 6));
  }
  if (signed_area(b.poly) < 0) std::reverse(b.poly.begin(), b.poly.end());
  b.height = r.uniform(2.2, 3.5);
  b.s.ceiling.enabled = r.chance(opt.ceiling_probability);
  b.s.ceiling.height = b.height;
  b.materials();
  b.walls();
  b.doors();
  b.furniture(boxes);
  b.lights(r.integer(1, opt.max_lights));
  b.s.path.points = {b.poly[0], b.poly[1]};  // unused here; keeps the scene a valid scene file
  return b.s;
}

std::optional<Vector2d> random_floor_point(const Scene& scene, SceneRng& r,
                                           const std::function<bool(const Vector2d&)>& accept, int tries) {
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (const auto& f : scene.floor)
    for (const auto& p : f.points) {
      x0 = std::min(x0, p.x());
      y0 = std::min(y0, p.y());
      x1 = std::max(x1, p.x());
      y1 = std::max(y1, p.y());
    }
  for (int k = 0; k < tries; ++k) {
    const Vector2d p(r.uniform(x0, x1), r.uniform(y0, y1));
    bool in = false;
    for (const auto& f : scene.floor) in = in || point_in_polygon(f.points, p);
    if (in && accept(p)) return p;
  }
  return std::nullopt;
}

bool free_floor_point(const Scene& scene, const Vector2d& p, double wall_margin, double box_margin) {
  bool in = false;
  for (const auto& f : scene.floor) in = in || point_in_polygon(f.points, p);
  if (!in) return false;
  for (const auto& w : scene.walls) {
    const std::size_t n = w.points.size(), segs = w.closed ? n : n - 1;
    for (std::size_t i = 0; i < segs; ++i)
      if (segment_distance(p, w.points[i], w.points[(i + 1) % n]) < wall_margin) return false;
  }
  for (const auto& b : scene.boxes) {
    const double y = b.yaw_deg * M_PI / 180;
    const Vector2d d = p - b.center, u(std::cos(y), std::sin(y));
    const double a = std::abs(d.dot(u)), c = std::abs(d.x() * -u.y() + d.y() * u.x());
    if (a < b.size.x() / 2 + box_margin && c < b.size.y() / 2 + box_margin) return false;
  }
  return true;
}

}  // namespace popslam::synth
