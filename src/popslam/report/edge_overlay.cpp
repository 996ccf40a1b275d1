#include "popslam/report/edge_overlay.h"

#include <cmath>
#include <filesystem>
#include <fmt/format.h>

#include "popslam/io/keyframe_edges.h"

namespace popslam {

nlohmann::json edge_overlays(const std::string& run_dir, const std::vector<std::string>& stems,
                             const std::vector<int>& keyframes, std::vector<std::string>& notes) {
  namespace fs = std::filesystem;
  nlohmann::json out = nlohmann::json::object();
  const fs::path dir = fs::path(run_dir) / "edges";
  std::error_code ec;
  if (keyframes.empty()) return out;
  if (!fs::is_directory(dir, ec)) {
    notes.push_back("missing edges/: no selected ground-wall edges over the keyframe images (a run of an older popslam?)");
    return out;
  }
  const auto tenth = [](double x) { return std::round(x * 10.0) / 10.0; };
  int absent = 0;
  for (const int k : keyframes) {
    const fs::path p = dir / (stems[static_cast<std::size_t>(k)] + ".json");
    if (!fs::exists(p, ec)) {
      ++absent;
      continue;
    }
    const KeyframeEdges e = read_keyframe_edges(p.string());
    nlohmann::json lines = nlohmann::json::array();
    for (const KeyframeEdge& x : e.edges)
      lines.push_back({tenth(x.p0.x()), tenth(x.p0.y()), tenth(x.p1.x()), tenth(x.p1.y()), x.plane});
    out[std::to_string(k)] = {{"size", {e.width, e.height}}, {"lines", lines}};
  }
  if (absent > 0)
    notes.push_back(fmt::format("edges/: no file for {} of the {} keyframes shown: no selected edges over their images",
                                absent, keyframes.size()));
  return out;
}

}  // namespace popslam
