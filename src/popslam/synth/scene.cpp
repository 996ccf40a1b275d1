#include "popslam/synth/scene.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "popslam/core/error.h"

namespace popslam::synth {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

// ---------------------------------------------------------------- parsing
struct Ctx {
  std::string file;
  int line(const YAML::Node& n) const { return n.Mark().line >= 0 ? n.Mark().line + 1 : 0; }
  [[noreturn]] void fail(const YAML::Node& n, const std::string& msg) const {
    std::ostringstream os;
    os << msg;
    if (n.Mark().column >= 0) os << " (column " << n.Mark().column + 1 << ")";
    throw InputError(file, line(n), os.str());
  }
};

void check_keys(const Ctx& c, const YAML::Node& n, const std::set<std::string>& allowed, const std::string& what) {
  if (!n.IsMap()) c.fail(n, what + " must be a map");
  for (auto it = n.begin(); it != n.end(); ++it) {
    // A list or map as a key ("{[0.5, 0.4]: ...}", a missing "color:") is no name.
    if (!it->first.IsScalar()) c.fail(it->first, "a key of " + what + " must be a name");
    const std::string key = it->first.as<std::string>();
    if (!allowed.count(key)) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      c.fail(it->first, "unknown key '" + key + "' in " + what + " (allowed: " + list + ")");
    }
  }
}

double as_double(const Ctx& c, const YAML::Node& n, const std::string& key) {
  try {
    const double v = n.as<double>();
    if (!std::isfinite(v)) c.fail(n, "'" + key + "' must be finite");
    return v;
  } catch (const YAML::Exception&) {
    c.fail(n, "'" + key + "' must be a number");
  }
}

void get(const Ctx& c, const YAML::Node& m, const char* key, double& v) {
  if (const YAML::Node n = m[key]) v = as_double(c, n, key);
}
void get(const Ctx& c, const YAML::Node& m, const char* key, std::string& v) {
  if (const YAML::Node n = m[key]) {
    if (!n.IsScalar()) c.fail(n, std::string("'") + key + "' must be a string");
    v = n.as<std::string>();
  }
}
template <int N>
Eigen::Matrix<double, N, 1> as_vec(const Ctx& c, const YAML::Node& n, const std::string& key) {
  if (!n.IsSequence() || n.size() != N) c.fail(n, "'" + key + "' must be a list of " + std::to_string(N) + " numbers");
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) v(i) = as_double(c, n[i], key);
  return v;
}

std::vector<Vector2d> as_points(const Ctx& c, const YAML::Node& n, const std::string& key) {
  if (!n || !n.IsSequence()) c.fail(n ? n : YAML::Node(), "'" + key + "' must be a list of [x, y] points");
  std::vector<Vector2d> pts;
  for (std::size_t i = 0; i < n.size(); ++i) pts.push_back(as_vec<2>(c, n[i], key));
  return pts;
}

bool segments_cross(const Vector2d& a, const Vector2d& b, const Vector2d& p, const Vector2d& q) {
  auto orient = [](const Vector2d& o, const Vector2d& x, const Vector2d& y) {
    const double v = (x - o).x() * (y - o).y() - (x - o).y() * (y - o).x();
    return (v > 1e-12) - (v < -1e-12);
  };
  const int o1 = orient(a, b, p), o2 = orient(a, b, q), o3 = orient(p, q, a), o4 = orient(p, q, b);
  return o1 != o2 && o3 != o4 && o1 != 0 && o2 != 0 && o3 != 0 && o4 != 0;
}

// A closed polygon in a file repeats its first vertex at the end.
std::vector<Vector2d> closed_polygon(const Ctx& c, const YAML::Node& n, const std::string& key) {
  std::vector<Vector2d> pts = as_points(c, n, key);
  if (pts.size() < 4) c.fail(n, "'" + key + "' needs at least 3 vertices plus the first repeated at the end");
  if ((pts.front() - pts.back()).norm() > 1e-9) {
    std::ostringstream os;
    os << "'" << key << "' is not closed: last vertex (" << pts.back().x() << ", " << pts.back().y()
       << ") must repeat the first (" << pts.front().x() << ", " << pts.front().y() << ")";
    c.fail(n[n.size() - 1], os.str());
  }
  pts.pop_back();
  const std::size_t m = pts.size();
  for (std::size_t i = 0; i < m; ++i)
    if ((pts[i] - pts[(i + 1) % m]).norm() < 1e-9) c.fail(n[i], "'" + key + "' has a repeated vertex");
  for (std::size_t i = 0; i < m; ++i)
    for (std::size_t j = i + 2; j < m; ++j) {
      if (i == 0 && j == m - 1) continue;
      if (segments_cross(pts[i], pts[(i + 1) % m], pts[j], pts[(j + 1) % m]))
        c.fail(n[j], "'" + key + "' intersects itself (edges " + std::to_string(i) + " and " + std::to_string(j) + ")");
    }
  double area = 0;
  for (std::size_t i = 0; i < m; ++i) area += pts[i].x() * pts[(i + 1) % m].y() - pts[(i + 1) % m].x() * pts[i].y();
  if (std::abs(area) < 1e-9) c.fail(n, "'" + key + "' has zero area");
  return pts;
}

void positive(const Ctx& c, const YAML::Node& n, double v, const std::string& what) {
  if (!(v > 0)) c.fail(n, what + " must be > 0 (got " + std::to_string(v) + ")");
}

Material parse_material(const Ctx& c, const YAML::Node& n) {
  check_keys(c, n,
             {"color", "noise", "noise_scale", "posters", "poster_size", "grid_u", "grid_v", "grid_line", "grid_contrast",
              "grid_jitter", "grid_stagger"},
             "material");
  Material m;
  if (n["color"]) {
    m.color = as_vec<3>(c, n["color"], "color");
    if (m.color.minCoeff() < 0 || m.color.maxCoeff() > 1) c.fail(n["color"], "'color' components must be in [0, 1]");
  }
  get(c, n, "noise", m.noise);
  get(c, n, "noise_scale", m.noise_scale);
  get(c, n, "posters", m.posters);
  get(c, n, "poster_size", m.poster_size);
  for (const auto& [key, field] : {std::pair<const char*, double*>{"grid_u", &m.grid_u}, {"grid_v", &m.grid_v},
                                   {"grid_line", &m.grid_line}, {"grid_contrast", &m.grid_contrast},
                                   {"grid_jitter", &m.grid_jitter}, {"grid_stagger", &m.grid_stagger}})
    get(c, n, key, *field);
  if (m.grid_u < 0 || m.grid_v < 0) c.fail(n, "'grid_u' and 'grid_v' must be >= 0 (0 = no grid lines)");
  if (n["grid_line"]) positive(c, n["grid_line"], m.grid_line, "'grid_line'");
  if (m.grid_contrast < 0 || m.grid_contrast > 1) c.fail(n, "'grid_contrast' must be in [0, 1]");
  if (m.grid_jitter < 0 || m.grid_jitter > 0.5) c.fail(n, "'grid_jitter' must be in [0, 0.5]");
  if (m.grid_stagger < 0 || m.grid_stagger > 1) c.fail(n, "'grid_stagger' must be in [0, 1]");
  if (m.noise < 0 || m.noise > 0.5) c.fail(n, "'noise' must be in [0, 0.5]");
  if (n["noise_scale"]) positive(c, n["noise_scale"], m.noise_scale, "'noise_scale'");
  if (m.posters < 0) c.fail(n, "'posters' must be >= 0");
  if (n["poster_size"]) positive(c, n["poster_size"], m.poster_size, "'poster_size'");
  return m;
}

std::map<std::string, Material> default_materials() {
  std::map<std::string, Material> m;
  auto mk = [](double r, double g, double b, double noise) {
    Material x;
    x.color = Vector3d(r, g, b);
    x.noise = noise;
    return x;
  };
  m["floor"] = mk(0.42, 0.40, 0.37, 0.04);
  m["wall"] = mk(0.80, 0.80, 0.76, 0.02);
  m["ceiling"] = mk(0.88, 0.88, 0.88, 0.01);
  m["baseboard"] = mk(0.25, 0.25, 0.27, 0.02);
  m["box"] = mk(0.55, 0.50, 0.42, 0.03);
  m["frame"] = mk(0.62, 0.62, 0.64, 0.02);
  m["door"] = mk(0.50, 0.36, 0.24, 0.05);
  return m;
}

}  // namespace

Scene parse_scene(const std::string& text, const std::string& source) {
  const Ctx c{source};
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw InputError(source, e.mark.line + 1, "YAML syntax error: " + e.msg);
  }
  if (!root.IsMap()) throw InputError(source, 1, "scene file must be a YAML map");
  check_keys(c, root, {"name", "materials", "floor", "walls", "ceiling", "boxes", "doors", "lights", "ambient", "path"},
             "scene");
  Scene s;
  s.materials = default_materials();
  get(c, root, "name", s.name);
  get(c, root, "ambient", s.ambient);
  if (s.ambient < 0) c.fail(root["ambient"], "'ambient' must be >= 0");
  std::vector<std::pair<std::string, YAML::Node>> material_refs;
  auto mat_ref = [&](const YAML::Node& m, const char* key, std::string& v) {
    get(c, m, key, v);
    if (m[key]) material_refs.emplace_back(v, m[key]);
  };
  if (const YAML::Node mats = root["materials"]) {
    if (!mats.IsMap()) c.fail(mats, "'materials' must be a map name -> material");
    for (auto it = mats.begin(); it != mats.end(); ++it) {
      if (!it->first.IsScalar()) c.fail(it->first, "a material's name must be a string");
      s.materials[it->first.as<std::string>()] = parse_material(c, it->second);
    }
  }
  auto seq = [&](const char* key) {
    const YAML::Node n = root[key];
    if (n && !n.IsSequence()) c.fail(n, std::string("'") + key + "' must be a list");
    return n;
  };
  if (const YAML::Node fl = seq("floor")) {
    for (const auto& f : fl) {
      check_keys(c, f, {"polygon", "material"}, "floor polygon");
      FloorPolygon p;
      if (!f["polygon"]) c.fail(f, "floor entry needs a 'polygon'");
      p.points = closed_polygon(c, f["polygon"], "polygon");
      mat_ref(f, "material", p.material);
      s.floor.push_back(p);
    }
  }
  if (s.floor.empty()) throw InputError(source, 1, "scene needs at least one 'floor' polygon");
  if (const YAML::Node ws = seq("walls")) {
    for (const auto& w : ws) {
      check_keys(c, w, {"points", "height", "material", "baseboard"}, "wall");
      Wall wall;
      if (!w["points"]) c.fail(w, "wall needs 'points'");
      wall.points = as_points(c, w["points"], "points");
      if (wall.points.size() < 2) c.fail(w["points"], "wall needs at least 2 points");
      if (wall.points.size() > 2 && (wall.points.front() - wall.points.back()).norm() < 1e-9) {
        wall.closed = true;
        wall.points.pop_back();
      }
      for (std::size_t i = 0; i + 1 < wall.points.size(); ++i)
        if ((wall.points[i] - wall.points[i + 1]).norm() < 1e-9) c.fail(w["points"][i + 1], "wall has a zero-length segment");
      get(c, w, "height", wall.height);
      if (!(wall.height > 0)) c.fail(w["height"] ? w["height"] : w, "wall height must be > 0 (got " + std::to_string(wall.height) + ")");
      mat_ref(w, "material", wall.material);
      if (const YAML::Node b = w["baseboard"]) {
        check_keys(c, b, {"height", "depth", "material"}, "baseboard");
        get(c, b, "height", wall.baseboard.height);
        get(c, b, "depth", wall.baseboard.depth);
        mat_ref(b, "material", wall.baseboard.material);
        if (wall.baseboard.height < 0 || wall.baseboard.height >= wall.height) c.fail(b, "baseboard height must be in [0, wall height)");
        positive(c, b, wall.baseboard.depth, "baseboard depth");
      }
      s.walls.push_back(wall);
    }
  }
  if (const YAML::Node ce = root["ceiling"]) {
    check_keys(c, ce, {"height", "material", "polygons"}, "ceiling");
    s.ceiling.enabled = true;
    get(c, ce, "height", s.ceiling.height);
    positive(c, ce, s.ceiling.height, "ceiling height");
    mat_ref(ce, "material", s.ceiling.material);
    if (const YAML::Node ps = ce["polygons"]) {
      if (!ps.IsSequence()) c.fail(ps, "'polygons' must be a list");
      for (const auto& p : ps) s.ceiling.polygons.push_back({closed_polygon(c, p, "polygons"), s.ceiling.material});
    }
  }
  if (const YAML::Node bs = seq("boxes")) {
    for (const auto& b : bs) {
      check_keys(c, b, {"center", "size", "yaw", "z0", "material"}, "box");
      Box box;
      if (!b["center"] || !b["size"]) c.fail(b, "box needs 'center' and 'size'");
      box.center = as_vec<2>(c, b["center"], "center");
      box.size = as_vec<3>(c, b["size"], "size");
      if (box.size.minCoeff() <= 0) c.fail(b["size"], "box size must be > 0 in every axis");
      get(c, b, "yaw", box.yaw_deg);
      get(c, b, "z0", box.z0);
      mat_ref(b, "material", box.material);
      s.boxes.push_back(box);
    }
  }
  if (const YAML::Node ds = seq("doors")) {
    for (const auto& d : ds) {
      check_keys(c, d, {"at", "yaw", "width", "height", "frame", "depth", "material", "panel_material"}, "door");
      Door door;
      if (!d["at"]) c.fail(d, "door needs 'at'");
      door.at = as_vec<2>(c, d["at"], "at");
      get(c, d, "yaw", door.yaw_deg);
      get(c, d, "width", door.width);
      get(c, d, "height", door.height);
      get(c, d, "frame", door.frame);
      get(c, d, "depth", door.depth);
      mat_ref(d, "material", door.material);
      mat_ref(d, "panel_material", door.panel_material);
      if (!(door.width > 0 && door.height > 0 && door.frame > 0 && door.depth > 0))
        c.fail(d, "door width, height, frame and depth must be > 0");
      s.doors.push_back(door);
    }
  }
  if (const YAML::Node ls = seq("lights")) {
    for (const auto& l : ls) {
      check_keys(c, l, {"position", "intensity", "radius"}, "light");
      Light light;
      if (!l["position"]) c.fail(l, "light needs 'position'");
      light.position = as_vec<3>(c, l["position"], "position");
      get(c, l, "intensity", light.intensity);
      get(c, l, "radius", light.radius);
      if (light.intensity < 0) c.fail(l, "light intensity must be >= 0");
      positive(c, l, light.radius, "light radius");
      s.lights.push_back(light);
    }
  }
  if (const YAML::Node p = root["path"]) {
    check_keys(c, p, {"points", "corner_radius", "yaw_offset"}, "path");
    s.path.points = as_points(c, p["points"], "points");
    if (s.path.points.size() > 2 && (s.path.points.front() - s.path.points.back()).norm() < 1e-9) {
      s.path.closed = true;
      s.path.points.pop_back();
    }
    if (s.path.points.size() < 2) c.fail(p, "path needs at least 2 points");
    for (std::size_t i = 0; i + 1 < s.path.points.size(); ++i)
      if ((s.path.points[i] - s.path.points[i + 1]).norm() < 1e-9) c.fail(p["points"][i + 1], "path has a zero-length segment");
    get(c, p, "corner_radius", s.path.corner_radius);
    get(c, p, "yaw_offset", s.path.yaw_offset_deg);
    if (s.path.corner_radius < 0) c.fail(p, "corner_radius must be >= 0");
  }
  for (const auto& [name, node] : material_refs)
    if (!s.materials.count(name)) c.fail(node, "unknown material '" + name + "'");
  return s;
}

Scene load_scene(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open scene file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_scene(ss.str(), path);
}

// ---------------------------------------------------------------- writing
namespace {
void emit_vec(YAML::Emitter& e, const Eigen::VectorXd& v) {
  e << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < v.size(); ++i) e << v(i);
  e << YAML::EndSeq;
}
void emit_points(YAML::Emitter& e, const std::vector<Vector2d>& pts, bool repeat_first) {
  e << YAML::Flow << YAML::BeginSeq;
  for (const auto& p : pts) emit_vec(e, p);
  if (repeat_first && !pts.empty()) emit_vec(e, pts.front());
  e << YAML::EndSeq;
}
}  // namespace

std::string scene_to_yaml(const Scene& s) {
  YAML::Emitter e;
  e.SetDoublePrecision(12);
  e << YAML::BeginMap;
  e << YAML::Key << "name" << YAML::Value << s.name;
  e << YAML::Key << "ambient" << YAML::Value << s.ambient;
  e << YAML::Key << "materials" << YAML::Value << YAML::BeginMap;
  for (const auto& [name, m] : s.materials) {
    e << YAML::Key << name << YAML::Value << YAML::Flow << YAML::BeginMap;
    e << YAML::Key << "color" << YAML::Value;
    emit_vec(e, m.color);
    e << YAML::Key << "noise" << YAML::Value << m.noise << YAML::Key << "noise_scale" << YAML::Value << m.noise_scale;
    e << YAML::Key << "posters" << YAML::Value << m.posters << YAML::Key << "poster_size" << YAML::Value << m.poster_size;
    if (m.grid_u > 0 || m.grid_v > 0) {  // only then: scene files without a grid stay as they were
      e << YAML::Key << "grid_u" << YAML::Value << m.grid_u << YAML::Key << "grid_v" << YAML::Value << m.grid_v;
      e << YAML::Key << "grid_line" << YAML::Value << m.grid_line << YAML::Key << "grid_contrast" << YAML::Value
        << m.grid_contrast << YAML::Key << "grid_jitter" << YAML::Value << m.grid_jitter << YAML::Key << "grid_stagger"
        << YAML::Value << m.grid_stagger;
    }
    e << YAML::EndMap;
  }
  e << YAML::EndMap;
  e << YAML::Key << "floor" << YAML::Value << YAML::BeginSeq;
  for (const auto& f : s.floor) {
    e << YAML::BeginMap << YAML::Key << "material" << YAML::Value << f.material << YAML::Key << "polygon" << YAML::Value;
    emit_points(e, f.points, true);
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;
  e << YAML::Key << "walls" << YAML::Value << YAML::BeginSeq;
  for (const auto& w : s.walls) {
    e << YAML::BeginMap << YAML::Key << "height" << YAML::Value << w.height << YAML::Key << "material" << YAML::Value
      << w.material;
    e << YAML::Key << "points" << YAML::Value;
    emit_points(e, w.points, w.closed);
    if (w.baseboard.height > 0) {
      e << YAML::Key << "baseboard" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "height"
        << YAML::Value << w.baseboard.height << YAML::Key << "depth" << YAML::Value << w.baseboard.depth << YAML::Key
        << "material" << YAML::Value << w.baseboard.material << YAML::EndMap;
    }
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;
  if (s.ceiling.enabled) {
    e << YAML::Key << "ceiling" << YAML::Value << YAML::BeginMap << YAML::Key << "height" << YAML::Value
      << s.ceiling.height << YAML::Key << "material" << YAML::Value << s.ceiling.material;
    if (!s.ceiling.polygons.empty()) {
      e << YAML::Key << "polygons" << YAML::Value << YAML::BeginSeq;
      for (const auto& p : s.ceiling.polygons) emit_points(e, p.points, true);
      e << YAML::EndSeq;
    }
    e << YAML::EndMap;
  }
  e << YAML::Key << "boxes" << YAML::Value << YAML::BeginSeq;
  for (const auto& b : s.boxes) {
    e << YAML::Flow << YAML::BeginMap << YAML::Key << "center" << YAML::Value;
    emit_vec(e, b.center);
    e << YAML::Key << "size" << YAML::Value;
    emit_vec(e, b.size);
    e << YAML::Key << "yaw" << YAML::Value << b.yaw_deg << YAML::Key << "z0" << YAML::Value << b.z0 << YAML::Key
      << "material" << YAML::Value << b.material << YAML::EndMap;
  }
  e << YAML::EndSeq;
  e << YAML::Key << "doors" << YAML::Value << YAML::BeginSeq;
  for (const auto& d : s.doors) {
    e << YAML::Flow << YAML::BeginMap << YAML::Key << "at" << YAML::Value;
    emit_vec(e, d.at);
    e << YAML::Key << "yaw" << YAML::Value << d.yaw_deg << YAML::Key << "width" << YAML::Value << d.width << YAML::Key
      << "height" << YAML::Value << d.height << YAML::Key << "frame" << YAML::Value << d.frame << YAML::Key << "depth"
      << YAML::Value << d.depth << YAML::Key << "material" << YAML::Value << d.material << YAML::Key
      << "panel_material" << YAML::Value << d.panel_material << YAML::EndMap;
  }
  e << YAML::EndSeq;
  e << YAML::Key << "lights" << YAML::Value << YAML::BeginSeq;
  for (const auto& l : s.lights) {
    e << YAML::Flow << YAML::BeginMap << YAML::Key << "position" << YAML::Value;
    emit_vec(e, l.position);
    e << YAML::Key << "intensity" << YAML::Value << l.intensity << YAML::Key << "radius" << YAML::Value << l.radius
      << YAML::EndMap;
  }
  e << YAML::EndSeq;
  if (!s.path.points.empty()) {
    e << YAML::Key << "path" << YAML::Value << YAML::BeginMap << YAML::Key << "corner_radius" << YAML::Value
      << s.path.corner_radius << YAML::Key << "yaw_offset" << YAML::Value << s.path.yaw_offset_deg << YAML::Key
      << "points" << YAML::Value;
    emit_points(e, s.path.points, s.path.closed);
    e << YAML::EndMap;
  }
  e << YAML::EndMap;
  return std::string("# popslam synthetic scene (docs/synth.md). World: z up, floor at z = 0, metres.\n") + e.c_str() +
         "\n";
}

void write_scene(const std::string& path, const Scene& scene) {
  std::ofstream out(path);
  if (!out) throw Error("cannot write scene file " + path);
  out << scene_to_yaml(scene);
}

// ---------------------------------------------------------------- presets
namespace {

std::vector<Vector2d> rect(double x0, double y0, double x1, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

Baseboard std_baseboard() {
  Baseboard b;
  b.height = 0.08;
  return b;
}

void ceiling_lights(Scene& s, const std::vector<Vector2d>& at, double z) {
  for (const auto& p : at) {
    Light l;
    l.position = Vector3d(p.x(), p.y(), z - 0.05);
    l.intensity = 0.9;
    l.radius = 3.0;
    s.lights.push_back(l);
  }
}

// Lights every `spacing` metres along a polyline.
std::vector<Vector2d> along(const std::vector<Vector2d>& pts, bool closed, double spacing) {
  std::vector<Vector2d> out;
  const std::size_t n = pts.size(), segs = closed ? n : n - 1;
  for (std::size_t i = 0; i < segs; ++i) {
    const Vector2d a = pts[i], b = pts[(i + 1) % n];
    const double len = (b - a).norm();
    const int k = std::max(1, static_cast<int>(std::floor(len / spacing)));
    for (int j = 0; j < k; ++j) out.push_back(a + (b - a) * ((j + 0.5) / k));
  }
  return out;
}

Scene room() {
  // TUM fr3/structure_notexture: folded white panels standing on a grey
  // floor, seen sideways from about 1.5 m while walking past.
  Scene s;
  s.name = "room";
  s.materials = default_materials();
  s.materials["panel"].color = Vector3d(0.93, 0.93, 0.91);
  s.materials["panel"].noise = 0.01;
  s.floor.push_back({rect(0, 0, 8, 6), "floor"});
  Wall outer;
  outer.points = rect(0, 0, 8, 6);
  outer.closed = true;
  outer.height = 2.6;
  outer.baseboard = std_baseboard();
  s.walls.push_back(outer);
  Wall panels;
  panels.points = {{1.8, 3.3}, {2.6, 3.9}, {3.4, 3.3}, {4.2, 3.9}, {5.0, 3.3}, {5.8, 3.9}, {6.6, 3.3}};
  panels.height = 1.0;
  panels.material = "panel";
  s.walls.push_back(panels);
  s.lights = {{{2.5, 2.0, 2.5}, 0.9, 3.0}, {{5.5, 2.0, 2.5}, 0.9, 3.0}, {{4.0, 4.5, 2.5}, 0.6, 3.0}};
  s.ambient = 0.35;
  s.path.points = {{1.6, 1.2}, {6.6, 1.2}};
  s.path.yaw_offset_deg = 65;  // look left, at the panels
  return s;
}

void corridor_common(Scene& s, double height) {
  s.materials = default_materials();
  s.materials["wall"].posters = 0.02;
  s.ceiling.enabled = true;
  s.ceiling.height = height;
  s.ambient = 0.3;
}

Scene corridor() {
  Scene s;
  s.name = "corridor";
  corridor_common(s, 2.6);
  s.floor.push_back({rect(0, -1, 20, 1), "floor"});
  Wall w;
  w.points = rect(0, -1, 20, 1);
  w.closed = true;
  w.height = 2.6;
  w.baseboard = std_baseboard();
  s.walls.push_back(w);
  for (double x : {4.0, 9.5, 15.0}) s.doors.push_back({{x, 1.0}, 0, 0.9, 2.05, 0.06, 0.03, "frame", "door"});
  for (double x : {6.5, 12.5, 17.5}) s.doors.push_back({{x, -1.0}, 0, 0.9, 2.05, 0.06, 0.03, "frame", "door"});
  ceiling_lights(s, along({{0, 0}, {20, 0}}, false, 3.5), 2.6);
  s.path.points = {{1.0, 0}, {19.0, 0}};
  return s;
}

Scene corridor_turns() {
  // A main corridor with a T branch at x = 8 and an L turn at its end.
  Scene s;
  s.name = "corridor-turns";
  corridor_common(s, 2.6);
  s.floor.push_back({rect(0, -1, 16, 1), "floor"});
  s.floor.push_back({rect(7, 1, 9, 9), "floor"});
  s.floor.push_back({rect(14, -9, 16, -1), "floor"});
  Wall w;
  w.points = {{0, 1}, {7, 1}, {7, 9}, {9, 9}, {9, 1}, {16, 1}, {16, -9}, {14, -9}, {14, -1}, {0, -1}};
  w.closed = true;
  w.height = 2.6;
  w.baseboard = std_baseboard();
  s.walls.push_back(w);
  s.doors.push_back({{3.5, 1.0}, 0, 0.9, 2.05, 0.06, 0.03, "frame", "door"});
  s.doors.push_back({{11.5, -1.0}, 0, 0.9, 2.05, 0.06, 0.03, "frame", "door"});
  s.doors.push_back({{7.0, 5.0}, 90, 0.9, 2.05, 0.06, 0.03, "frame", "door"});
  s.doors.push_back({{14.0, -5.5}, 90, 0.9, 2.05, 0.06, 0.03, "frame", "door"});
  ceiling_lights(s, along({{0, 0}, {15, 0}}, false, 3.5), 2.6);
  ceiling_lights(s, along({{8, 1}, {8, 9}}, false, 3.5), 2.6);
  ceiling_lights(s, along({{15, -1}, {15, -9}}, false, 3.5), 2.6);
  s.path.points = {{8, 8}, {8, 0}, {15, 0}, {15, -8}};
  return s;
}

Scene loop60() {
  // Closed square corridor loop, centre line 15 m x 15 m = 60 m, 2 m wide
  // (like Pop-up SLAM's Corridor dataset II).
  Scene s;
  s.name = "loop60";
  corridor_common(s, 2.6);
  s.floor.push_back({rect(-1, -1, 16, 1), "floor"});
  s.floor.push_back({rect(-1, 14, 16, 16), "floor"});
  s.floor.push_back({rect(-1, 1, 1, 14), "floor"});
  s.floor.push_back({rect(14, 1, 16, 14), "floor"});
  Wall outer, inner;
  outer.points = rect(-1, -1, 16, 16);
  inner.points = rect(1, 1, 14, 14);
  for (Wall* w : {&outer, &inner}) {
    w->closed = true;
    w->height = 2.6;
    w->baseboard = std_baseboard();
    s.walls.push_back(*w);
  }
  s.doors.push_back({{4.0, -1.0}, 0, 0.9, 2.05, 0.06, 0.03, "frame", "door"});
  s.doors.push_back({{10.0, 1.0}, 0, 0.9, 2.05, 0.06, 0.03, "frame", "door"});
  s.doors.push_back({{16.0, 6.0}, 90, 0.9, 2.05, 0.06, 0.03, "frame", "door"});
  s.doors.push_back({{7.0, 14.0}, 0, 0.9, 2.05, 0.06, 0.03, "frame", "door"});
  s.doors.push_back({{-1.0, 9.0}, 90, 0.9, 2.05, 0.06, 0.03, "frame", "door"});
  Box pillar;  // a cabinet in a corner niche so places differ
  pillar.center = Vector2d(15.55, 15.55);
  pillar.size = Vector3d(0.6, 0.6, 1.1);
  s.boxes.push_back(pillar);
  ceiling_lights(s, along({{0, 0}, {15, 0}, {15, 15}, {0, 15}}, true, 3.75), 2.6);
  s.path.points = {{7.5, 0}, {15, 0}, {15, 15}, {0, 15}, {0, 0}};
  s.path.closed = true;
  return s;
}

Scene office() {
  Scene s;
  s.name = "office";
  s.materials = default_materials();
  s.materials["wall"].posters = 0.08;
  s.materials["cabinet"].color = Vector3d(0.7, 0.68, 0.62);
  s.materials["cabinet"].noise = 0.02;
  s.materials["desk"].color = Vector3d(0.45, 0.32, 0.2);
  s.floor.push_back({rect(0, 0, 6, 5), "floor"});
  Wall w;
  w.points = rect(0, 0, 6, 5);
  w.closed = true;
  w.height = 2.7;
  w.baseboard = std_baseboard();
  s.walls.push_back(w);
  s.ceiling.enabled = true;
  s.ceiling.height = 2.7;
  s.boxes.push_back({{0.3, 2.5}, {0.5, 1.6, 1.9}, 0, 0, "cabinet"});
  s.boxes.push_back({{5.7, 1.0}, {0.5, 1.0, 1.1}, 0, 0, "cabinet"});
  s.boxes.push_back({{3.0, 4.55}, {1.6, 0.8, 0.75}, 0, 0, "desk"});
  s.boxes.push_back({{3.0, 2.5}, {0.4, 0.4, 2.7}, 0, 0, "wall"});  // pillar
  s.doors.push_back({{1.5, 0.0}, 0, 0.9, 2.05, 0.06, 0.03, "frame", "door"});
  s.lights = {{{1.5, 1.25, 2.65}, 0.7, 3.0}, {{4.5, 1.25, 2.65}, 0.7, 3.0},
              {{1.5, 3.75, 2.65}, 0.7, 3.0}, {{4.5, 3.75, 2.65}, 0.7, 3.0}};
  s.ambient = 0.3;
  s.path.points = {{3.0, 1.2}, {4.7, 1.2}, {4.7, 3.2}, {1.3, 3.2}, {1.3, 1.2}};
  s.path.closed = true;
  s.path.corner_radius = 0.6;
  return s;
}

}  // namespace

std::vector<std::string> preset_names() { return {"room", "corridor", "corridor-turns", "loop60", "office"}; }

Scene preset_scene(const std::string& name) {
  if (name == "room") return room();
  if (name == "corridor") return corridor();
  if (name == "corridor-turns") return corridor_turns();
  if (name == "loop60") return loop60();
  if (name == "office") return office();
  std::string list;
  for (const auto& n : preset_names()) list += " " + n;
  throw Error("unknown scene preset '" + name + "' (presets:" + list + ")");
}

Scene load_scene_or_preset(const std::string& p) {
  for (const auto& n : preset_names())
    if (n == p) return preset_scene(p);
  return load_scene(p);
}

bool point_in_polygon(const std::vector<Vector2d>& poly, const Vector2d& p) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    if ((poly[i].y() > p.y()) != (poly[j].y() > p.y()) &&
        p.x() < (poly[j].x() - poly[i].x()) * (p.y() - poly[i].y()) / (poly[j].y() - poly[i].y()) + poly[i].x())
      in = !in;
  }
  return in;
}

SurfaceClass surface_class(FaceLabel l) {
  switch (l) {
    case FaceLabel::kGround: return kClassFloor;
    case FaceLabel::kWall: return kClassWall;
    case FaceLabel::kCeiling: return kClassCeiling;
    default: return kClassOther;
  }
}

const char* label_name(FaceLabel l) {
  switch (l) {
    case FaceLabel::kGround: return "ground";
    case FaceLabel::kWall: return "wall";
    case FaceLabel::kCeiling: return "ceiling";
    case FaceLabel::kObject: return "object";
  }
  return "object";
}

// ---------------------------------------------------------------- compiling
namespace {

struct Builder {
  CompiledScene out;
  std::map<std::string, int> mat_index;

  int mat(const std::string& name) const {
    const auto it = mat_index.find(name);
    if (it == mat_index.end()) throw Error("scene uses unknown material '" + name + "'");
    return it->second;
  }

  void add(std::vector<Vector3d> poly, const Vector3d& normal, const Vector3d& u, bool two_sided, FaceLabel label,
           int material) {
    Face f;
    f.polygon = std::move(poly);
    f.normal = normal.normalized();
    f.offset = -f.normal.dot(f.polygon[0]);
    f.axis_u = u.normalized();
    f.axis_v = f.normal.cross(f.axis_u).normalized();
    f.two_sided = two_sided;
    f.label = label;
    f.segment_class = label;
    f.material = material;
    out.faces.push_back(std::move(f));
  }

  // Box with bottom-centre c, horizontal axis u (unit), extents (su along u,
  // sv across, sz up). Faces one-sided with outward normals.
  void box(const Vector3d& c, const Vector2d& u2, double su, double sv, double sz, bool bottom, int material) {
    const Vector3d u(u2.x(), u2.y(), 0), v(-u2.y(), u2.x(), 0), z(0, 0, 1);
    const Vector3d a = u * (su / 2), b = v * (sv / 2), h = z * sz;
    auto P = [&](int i, int j, int k) { return Vector3d(c + (i ? a : -a) + (j ? b : -b) + (k ? h : Vector3d::Zero())); };
    auto quad = [&](Vector3d p0, Vector3d p1, Vector3d p2, Vector3d p3, const Vector3d& n, const Vector3d& ax) {
      add({p0, p1, p2, p3}, n, ax, false, FaceLabel::kObject, material);
    };
    quad(P(0, 0, 1), P(1, 0, 1), P(1, 1, 1), P(0, 1, 1), z, u);  // top
    if (bottom) quad(P(0, 0, 0), P(0, 1, 0), P(1, 1, 0), P(1, 0, 0), -z, u);
    quad(P(0, 0, 0), P(1, 0, 0), P(1, 0, 1), P(0, 0, 1), -v, u);
    quad(P(1, 1, 0), P(0, 1, 0), P(0, 1, 1), P(1, 1, 1), v, -u);
    quad(P(1, 0, 0), P(1, 1, 0), P(1, 1, 1), P(1, 0, 1), u, v);
    quad(P(0, 1, 0), P(0, 0, 0), P(0, 0, 1), P(0, 1, 1), -u, -v);
  }

  // Doors and baseboards are part of the wall for segmentation labels.
  void segment_as_wall(std::size_t first_face) {
    for (std::size_t i = first_face; i < out.faces.size(); ++i) out.faces[i].segment_class = FaceLabel::kWall;
  }
};

}  // namespace

CompiledScene compile_scene(const Scene& s) {
  Builder b;
  for (const auto& [name, m] : s.materials) {
    b.mat_index[name] = static_cast<int>(b.out.materials.size());
    b.out.materials.push_back(m);
    b.out.material_names.push_back(name);
  }
  const Vector3d ez(0, 0, 1);
  auto lift = [](const std::vector<Vector2d>& pts, double z) {
    std::vector<Vector3d> out;
    for (const auto& p : pts) out.emplace_back(p.x(), p.y(), z);
    return out;
  };
  for (const auto& f : s.floor) b.add(lift(f.points, 0), ez, Vector3d::UnitX(), true, FaceLabel::kGround, b.mat(f.material));
  if (s.ceiling.enabled) {
    const auto& polys = s.ceiling.polygons.empty() ? s.floor : s.ceiling.polygons;
    for (const auto& f : polys)
      b.add(lift(f.points, s.ceiling.height), -ez, Vector3d::UnitX(), true, FaceLabel::kCeiling, b.mat(s.ceiling.material));
  }
  for (const auto& w : s.walls) {
    const std::size_t n = w.points.size(), segs = w.closed ? n : n - 1;
    for (std::size_t i = 0; i < segs; ++i) {
      const Vector2d p0 = w.points[i], p1 = w.points[(i + 1) % n];
      const Vector2d d = (p1 - p0).normalized();
      const Vector3d u(d.x(), d.y(), 0), nrm(-d.y(), d.x(), 0);  // normal to the left of the polyline
      b.add({{p0.x(), p0.y(), 0}, {p1.x(), p1.y(), 0}, {p1.x(), p1.y(), w.height}, {p0.x(), p0.y(), w.height}}, nrm, u,
            true, FaceLabel::kWall, b.mat(w.material));
      if (w.baseboard.height > 0) {
        // Extended by its depth at both ends so that corners close.
        const double len = (p1 - p0).norm() + 2 * w.baseboard.depth;
        const Vector2d mid = 0.5 * (p0 + p1);
        const std::size_t first = b.out.faces.size();
        b.box(Vector3d(mid.x(), mid.y(), 0), d, len, 2 * w.baseboard.depth, w.baseboard.height, false,
              b.mat(w.baseboard.material));
        b.segment_as_wall(first);
      }
    }
  }
  for (const auto& bx : s.boxes) {
    const double y = bx.yaw_deg * M_PI / 180;
    b.box(Vector3d(bx.center.x(), bx.center.y(), bx.z0), Vector2d(std::cos(y), std::sin(y)), bx.size.x(), bx.size.y(),
          bx.size.z(), bx.z0 > 0, b.mat(bx.material));
  }
  for (const auto& d : s.doors) {
    const double y = d.yaw_deg * M_PI / 180;
    const Vector2d u(std::cos(y), std::sin(y));
    const Vector3d u3(u.x(), u.y(), 0);
    const Vector3d c(d.at.x(), d.at.y(), 0);
    const std::size_t first = b.out.faces.size();
    // Panel proud of both wall faces by 1/3 of the frame depth.
    b.box(c, u, d.width, 2 * d.depth / 3, d.height, false, b.mat(d.panel_material));
    const double off = d.width / 2 + d.frame / 2;
    b.box(c + u3 * off, u, d.frame, 2 * d.depth, d.height + d.frame, false, b.mat(d.material));
    b.box(c - u3 * off, u, d.frame, 2 * d.depth, d.height + d.frame, false, b.mat(d.material));
    b.box(c + Vector3d(0, 0, d.height), u, d.width, 2 * d.depth, d.frame, true, b.mat(d.material));
    b.segment_as_wall(first);
  }
  b.out.lights = s.lights;
  b.out.ambient = s.ambient;

  // Plane ids: coplanar faces with the same label share one (either normal
  // sign counts as the same plane).
  for (auto& f : b.out.faces) {
    int id = 0;
    for (const auto& p : b.out.planes) {
      if (p.label != f.label) continue;
      const double dot = p.plane.normal().dot(f.normal);
      const double sgn = dot < 0 ? -1 : 1;
      if (std::abs(std::abs(dot) - 1) < 1e-9 && std::abs(p.plane.offset() - sgn * f.offset) < 1e-9) {
        id = p.id;
        break;
      }
    }
    if (id == 0) {
      PlaneInfo p;
      p.id = static_cast<int>(b.out.planes.size()) + 1;
      p.plane = Plane(f.normal, f.offset);
      p.label = f.label;
      b.out.planes.push_back(p);
      id = p.id;
    }
    if (id > 65535) throw Error("scene has more than 65535 planes");
    f.plane_id = id;
    b.out.planes[id - 1].polygons.push_back(f.polygon);
  }
  return b.out;
}

}  // namespace popslam::synth
