#include "popslam/io/keyframe_edges.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "popslam/core/error.h"

namespace popslam {

using nlohmann::json;

void write_keyframe_edges(const std::string& path, const KeyframeEdges& e) {
  json edges = json::array();
  for (const KeyframeEdge& k : e.edges)
    edges.push_back({{"p0", {k.p0.x(), k.p0.y()}}, {"p1", {k.p1.x(), k.p1.y()}}, {"plane", k.plane}});
  std::ofstream os(path);
  os << json{{"image", {e.width, e.height}}, {"edges", edges}}.dump() << "\n";
  if (!os) throw InputError(path, 0, "cannot write file");
}

KeyframeEdges read_keyframe_edges(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "cannot read file");
  std::stringstream ss;
  ss << in.rdbuf();
  json root;
  try {
    root = json::parse(ss.str());
  } catch (const json::parse_error& e) {
    throw InputError(path, 0, std::string("not valid JSON: ") + e.what());
  }
  const auto bad = [&](const std::string& what) { throw InputError(path, 0, what); };
  if (!root.is_object()) bad("not a JSON object");
  const json& size = root.contains("image") ? root["image"] : json();
  if (!size.is_array() || size.size() != 2 || !size[0].is_number_integer() || !size[1].is_number_integer() ||
      size[0].get<long long>() <= 0 || size[1].get<long long>() <= 0)
    bad("\"image\" is not [width, height] in positive integers");
  if (!root.contains("edges") || !root["edges"].is_array()) bad("no \"edges\" array");
  KeyframeEdges out;
  out.width = size[0].get<int>();
  out.height = size[1].get<int>();
  const auto point = [&](const json& p, const std::string& where) {
    if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number()) bad(where + " is not 2 numbers");
    const Eigen::Vector2d x(p[0].get<double>(), p[1].get<double>());
    if (!x.allFinite()) bad(where + " is not finite");
    return x;
  };
  for (std::size_t i = 0; i < root["edges"].size(); ++i) {
    const json& e = root["edges"][i];
    const std::string where = "edges[" + std::to_string(i) + "]";
    if (!e.is_object()) bad(where + " is not an object");
    KeyframeEdge k;
    k.p0 = point(e.value("p0", json()), where + ".p0");
    k.p1 = point(e.value("p1", json()), where + ".p1");
    if (!e.contains("plane") || !e["plane"].is_number_integer()) bad(where + ": no integer \"plane\"");
    k.plane = e["plane"].get<int>();
    out.edges.push_back(k);
  }
  return out;
}

}  // namespace popslam
