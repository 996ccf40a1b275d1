#include "popslam/report/ply_cloud.h"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "popslam/core/error.h"

namespace popslam {
namespace {

struct Property {
  std::string name;
  int bytes = 0;      // size in the binary encoding
  char kind = 'f';    // f float, i signed, u unsigned
};

// PLY scalar types (both spellings of the 1.0 spec).
bool scalar_type(const std::string& t, Property& p) {
  static const std::map<std::string, std::pair<int, char>> types = {
      {"char", {1, 'i'}},   {"int8", {1, 'i'}},    {"uchar", {1, 'u'}},   {"uint8", {1, 'u'}},
      {"short", {2, 'i'}},  {"int16", {2, 'i'}},   {"ushort", {2, 'u'}},  {"uint16", {2, 'u'}},
      {"int", {4, 'i'}},    {"int32", {4, 'i'}},   {"uint", {4, 'u'}},    {"uint32", {4, 'u'}},
      {"float", {4, 'f'}},  {"float32", {4, 'f'}}, {"double", {8, 'f'}},  {"float64", {8, 'f'}}};
  const auto it = types.find(t);
  if (it == types.end()) return false;
  p.bytes = it->second.first;
  p.kind = it->second.second;
  return true;
}

double binary_value(const char* b, const Property& p) {
  switch (p.kind == 'f' ? 10 * p.bytes : (p.kind == 'u' ? 100 : 200) + p.bytes) {
    case 40: { float v; std::memcpy(&v, b, 4); return v; }
    case 80: { double v; std::memcpy(&v, b, 8); return v; }
    case 101: return static_cast<std::uint8_t>(*b);
    case 102: { std::uint16_t v; std::memcpy(&v, b, 2); return v; }
    case 104: { std::uint32_t v; std::memcpy(&v, b, 4); return v; }
    case 201: return static_cast<std::int8_t>(*b);
    case 202: { std::int16_t v; std::memcpy(&v, b, 2); return v; }
    default: { std::int32_t v; std::memcpy(&v, b, 4); return v; }
  }
}

}  // namespace

PlyCloud read_ply_cloud(const std::string& path, std::size_t max_points) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "cannot read file");
  std::string line;
  int line_no = 0;
  const auto next = [&] {
    if (!std::getline(in, line)) throw InputError(path, line_no, "the PLY header ends before end_header");
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
  };
  next();
  if (line != "ply") throw InputError(path, 1, "not a PLY file (no 'ply' line)");
  std::string format;
  std::size_t vertices = 0;
  bool in_vertex = false, vertex_seen = false;
  std::vector<Property> props;
  for (next(); line != "end_header"; next()) {
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "format") {
      ls >> format;
      if (format != "ascii" && format != "binary_little_endian")
        throw InputError(path, line_no, "PLY format '" + format + "' is not read (ascii, binary_little_endian)");
    } else if (key == "element") {
      std::string name;
      long long n = -1;
      ls >> name >> n;
      if (!ls || n < 0) throw InputError(path, line_no, "bad element line");
      in_vertex = name == "vertex";
      if (in_vertex) {
        if (vertex_seen) throw InputError(path, line_no, "two vertex elements");
        if (!props.empty()) throw InputError(path, line_no, "the vertex element must come first");
        vertex_seen = true;
        vertices = static_cast<std::size_t>(n);
      } else if (!vertex_seen) {
        throw InputError(path, line_no, "the vertex element must come first");
      }
    } else if (key == "property" && in_vertex) {
      std::string type;
      Property p;
      ls >> type >> p.name;
      if (type == "list") throw InputError(path, line_no, "list properties on vertices are not read");
      if (!ls || !scalar_type(type, p)) throw InputError(path, line_no, "bad property line");
      props.push_back(p);
    }
  }
  if (format.empty()) throw InputError(path, 0, "the PLY header has no format line");
  const auto index = [&](const char* name) {
    for (std::size_t i = 0; i < props.size(); ++i)
      if (props[i].name == name) return static_cast<int>(i);
    return -1;
  };
  const int ix = index("x"), iy = index("y"), iz = index("z"), ir = index("red"), ig = index("green"), ib = index("blue");
  if (ix < 0 || iy < 0 || iz < 0) throw InputError(path, 0, "the vertices have no x, y, z");

  PlyCloud c;
  c.total = vertices;
  const std::size_t step = max_points == 0 ? vertices + 1 : std::max<std::size_t>(1, (vertices + max_points - 1) / max_points);
  std::size_t stride = 0;
  for (const Property& p : props) stride += static_cast<std::size_t>(p.bytes);
  std::vector<char> row(stride);
  std::vector<double> v(props.size());
  for (std::size_t i = 0; i < vertices; ++i) {
    if (format == "ascii") {
      next();
      std::istringstream ls(line);
      for (double& x : v) ls >> x;
      if (!ls) throw InputError(path, line_no, "vertex " + std::to_string(i) + ": expected " + std::to_string(props.size()) + " numbers");
    } else {
      if (!in.read(row.data(), static_cast<std::streamsize>(stride)))
        throw InputError(path, 0, "truncated: " + std::to_string(i) + " of " + std::to_string(vertices) + " vertices");
      if (i % step != 0) continue;
      std::size_t off = 0;
      for (std::size_t j = 0; j < props.size(); ++j) {
        v[j] = binary_value(row.data() + off, props[j]);
        off += static_cast<std::size_t>(props[j].bytes);
      }
    }
    if (i % step != 0) continue;
    for (const int j : {ix, iy, iz}) c.xyz.push_back(static_cast<float>(v[static_cast<std::size_t>(j)]));
    for (const int j : {ir, ig, ib})
      c.rgb.push_back(j < 0 ? 128 : static_cast<std::uint8_t>(std::clamp(v[static_cast<std::size_t>(j)], 0.0, 255.0)));
  }
  return c;
}

}  // namespace popslam
